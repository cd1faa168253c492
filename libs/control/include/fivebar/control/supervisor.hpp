#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "fivebar/control/controller.hpp"
#include "fivebar/control/encoder.hpp"
#include "fivebar/trajectory/motion_checker.hpp"

namespace fivebar::control {

/// State of the executor.
enum class SupervisorState {
  Idle,       ///< drives off, no trajectory
  Executing,  ///< following a trajectory (or decelerating to rest after stop())
  Holding,    ///< drives on, holding the last position
  Fault,      ///< drives off after a fault; reset() returns to Idle
  Estop,      ///< drives off after an emergency stop; reset() returns to Idle
};

/// Why a trajectory is refused, and where: the motion checker's vocabulary.
using trajectory::CheckResult;
using trajectory::Violation;

/// Why the drives were cut.
enum class Fault {
  None,
  TrackingError,   ///< |q_d - q| above the cutoff
  ControlFailure,  ///< the controller could not compute a command (model undefined, NaN)
  ClockError,      ///< the loop time did not increase
};

/// Why a motion is being brought to rest.
enum class StopCause { None, Command, Watchdog };

std::string_view to_string(SupervisorState state);
std::string_view to_string(Fault fault);
std::string_view to_string(StopCause cause);

/// A trajectory that passed the checks, shifted by the multi-turn offset, ready to execute.
struct PreparedTrajectory {
  fivebar::trajectory::Trajectory trajectory;  ///< times from 0 at the first point, as checked
  bool loop = false;                           ///< repeat until stop()
  Vec2 offset = Vec2::Zero();                  ///< 2 pi k added to every sample [rad]
  Vec2 loop_shift = Vec2::Zero();  ///< end - start, a multiple of 2 pi, added per repetition [rad]
};

/// Settings of the supervisor; limits come from the robot's constraint sets.
struct SupervisorConfig {
  double period = 1e-3;                ///< nominal loop period [s]
  double max_tracking_error = 0.0873;  ///< cutoff on |q_d - q| of either joint (5 deg) [rad]
  double watchdog_timeout = 0.5;      ///< executing without heartbeat() this long stops [s]; 0: off
  double start_tolerance = 0.0175;    ///< start vs robot position, modulo 2 pi (1 deg) [rad]
  double rest_velocity = 0.05;        ///< first and last sample speeds below this [rad/s]
  double interference_step = 0.0087;  ///< step of the motion checker along the path [rad]
  double limit_tolerance = 1e-3;      ///< relative slack on every limit [-]
  double stop_acceleration = 0.0;     ///< path deceleration of stop() [rad/s^2]; 0: the robot
                                      ///< set's kinematic acceleration (the restricted set's
                                      ///< inside the restricted band)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Everything the loop reports after one step.
struct StepOutput {
  Vec2 torque = Vec2::Zero();   ///< command for the drives [N m]; zero when disabled
  bool drives_enabled = false;  ///< enable output of the drives
  SupervisorState state = SupervisorState::Idle;
  Fault fault = Fault::None;             ///< set in the Fault state
  StopCause stopping = StopCause::None;  ///< set while decelerating to rest
  Joints q = Joints::Zero();             ///< measured positions [rad], unwrapped
  Vec2 qd = Vec2::Zero();          ///< estimated rates [rad/s]: backward difference, corrected
                                   ///< by the setpoint's own difference lag while controlling
  trajectory::JointState desired;  ///< setpoint of this step (hold position; q when drives are
                                   ///< off); jerk unused
  Vec2 error = Vec2::Zero();       ///< tracking error q_d - q [rad]
  Vec2 max_error = Vec2::Zero();   ///< max |error| since the trajectory started [rad]
  double progress = 0.0;           ///< trajectory time / duration, in [0, 1], while executing
  std::int64_t repetitions = 0;    ///< completed passes in loop mode
  std::int64_t saturations = 0;    ///< steps with a clamped torque since the trajectory started
};

/// Safety supervisor and executor of one robot (thesis 5.2.3): checks trajectories before they
/// run, then a cyclic step() decodes the encoders, follows the trajectory with the computed-torque
/// PID and watches the tracking error, the watchdog and the torque saturation.
///
/// Threads: prepare() is const and allocates (run it on a service thread); step(), execute() and
/// the commands do not allocate or block and belong to the loop thread. execute() swaps the
/// trajectory in, so the previous one goes back to the caller to be freed off the loop.
class Supervisor {
 public:
  /// Throws std::invalid_argument / model::ModelError on bad settings.
  Supervisor(dynamics::DynamicModel model, const ControllerOptions& controller,
             const SupervisorConfig& config, const std::array<EncoderConfig, 2>& encoders);

  /// Checks `candidate` against the limits and the path, with `current` the robot's position,
  /// then adds the multi-turn offset and starts the times at 0; `out` is filled only when the
  /// result is ok.
  CheckResult prepare(trajectory::Trajectory candidate, const Joints& current, bool loop,
                      PreparedTrajectory& out) const;

  /// Starts a prepared trajectory at the next step (swapped with `prepared`). Refused unless
  /// Idle or Holding and unless the robot is still at the trajectory's start.
  CheckResult execute(PreparedTrajectory& prepared, double now);

  /// One loop period: encoder counters read at time `now` [s].
  StepOutput step(double now, const std::array<std::uint32_t, 2>& counts);

  /// Decelerate along the path to rest, then hold. False when not executing.
  bool stop();
  /// Loop mode ends: the pass under way runs to its end, then the robot holds there. False
  /// unless executing in loop mode and not being brought to rest.
  bool end_loop();
  /// Idle: hold the current position (drives on). Executing: like stop(). False otherwise.
  bool hold();
  /// Drives off at once, whatever the state.
  void estop();
  /// Fault, Estop or Holding to Idle (drives off). False otherwise.
  bool reset();
  /// Any command or heartbeat from the client, at time now [s]: feeds the watchdog.
  void heartbeat(double now) { last_heartbeat_ = now; }

  SupervisorState state() const { return state_; }
  /// Last measured position [rad].
  const Joints& position() const { return q_; }
  const ComputedTorque& controller() const { return controller_; }
  const SupervisorConfig& config() const { return config_; }

 private:
  /// Setpoint of the running trajectory at the current trajectory time, with stop scaling.
  trajectory::JointState trajectory_setpoint(double dt);
  /// Cuts the drives with a fault.
  void trip(Fault fault);
  /// Holds `position` from now.
  void begin_hold(const Joints& position);

  ComputedTorque controller_;
  SupervisorConfig config_;
  trajectory::MotionChecker checker_;  ///< exact kinematics, no map, no obstacles
  double stop_acceleration_;
  std::array<EncoderDecoder, 2> decoders_;

  SupervisorState state_ = SupervisorState::Idle;
  Fault fault_ = Fault::None;
  StopCause stopping_ = StopCause::None;
  PreparedTrajectory active_;
  std::size_t hint_ = 0;
  double time_ = 0.0;      ///< trajectory time [s]
  double rate_ = 1.0;      ///< d(trajectory time)/dt, 1 until stop() [-]
  bool starting_ = false;  ///< execute() was called, the first step is pending
  Vec2 loop_offset_ = Vec2::Zero();
  std::int64_t repetitions_ = 0;
  std::int64_t saturations_ = 0;
  Vec2 max_error_ = Vec2::Zero();
  Joints hold_position_ = Joints::Zero();
  double last_heartbeat_ = 0.0;

  Joints q_ = Joints::Zero();
  Vec2 qd_ = Vec2::Zero();
  Vec2 feedforward_acceleration_ = Vec2::Zero();  ///< mean setpoint acceleration over the period
  Joints last_desired_ = Joints::Zero();  ///< setpoint of the previous controlled step [rad]
  bool controlling_ = false;              ///< the previous step ran the controller
  double last_time_ = 0.0;
  bool measured_ = false;
};

}  // namespace fivebar::control
