#pragma once
// Helpers of the control tests: sampled trajectories, the table-26 move, a simulated 1 kHz loop.

#include <array>
#include <functional>
#include <numbers>
#include <string>

#include "fivebar/control/supervisor.hpp"
#include "fivebar/sim/plant.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::control::testing {

// Every control test speaks of the same types.
using dynamics::DynamicModel;
using sim::Plant;
using sim::PlantOptions;
using trajectory::Trajectory;
using trajectory::TrajectoryPoint;

constexpr double kPeriod = 1e-3;  ///< loop period [s]
constexpr double kDeg = std::numbers::pi / 180.0;
inline const Joints kHome(106.378 * kDeg, 73.622 * kDeg);  ///< (0, 330) mm in the -+ mode

/// A smoothed straight line (robot constraint set, kinematic acceleration `acceleration`) sampled;
/// throws std::runtime_error (failing the test) unless the model is defined everywhere on it.
trajectory::Trajectory straight(const Joints& start, const Joints& goal, double acceleration,
                                const dynamics::DynamicModel& model);
/// Rest at q for `seconds`.
trajectory::Trajectory pause(const Joints& q, double seconds);
/// Appends `segment` after `into` (its first sample, equal to the last of `into`, dropped).
void append(trajectory::Trajectory& into, const trajectory::Trajectory& segment);

/// The thesis table-26 move read from tests/data/table26_move.csv: straight segments between
/// the IK configurations, each as fast as `checker` accepts it alone (acceleration lowered from
/// the robot set's until the torque and restricted-band limits hold), pauses as hold segments.
trajectory::Trajectory table26(const Supervisor& checker);

/// Encoder settings matching a plant.
std::array<EncoderConfig, 2> encoders_of(const sim::PlantOptions& options);

/// What a closed-loop run saw.
struct RunResult {
  Vec2 max_error = Vec2::Zero();  ///< max |q_d - q| while executing or holding [rad]
  control::StepOutput last;       ///< output of the last step
  std::int64_t torque_steps = 0;  ///< steps with the drives enabled
};

/// Runs the supervisor on the plant at 1 kHz for at most `seconds` of simulated time, feeding the
/// watchdog every step unless `heartbeat` is false; `each(output)` returns false to stop early.
RunResult run(sim::Plant& plant, Supervisor& supervisor, double seconds, bool heartbeat = true,
              const std::function<bool(const StepOutput&)>& each = {});

}  // namespace fivebar::control::testing
