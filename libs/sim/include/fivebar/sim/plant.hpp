#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <string_view>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/dynamics/friction.hpp"

namespace fivebar::sim {

using kinematics::Joints;
using Vec2 = Eigen::Vector2d;

/// What the simulated drives differ by from the nominal robot, and how they are sensed.
/// Every random draw comes from `seed`.
struct PlantOptions {
  double step = 1e-4;           ///< internal RK4 step [s]
  double mass_scale = 1.0;      ///< applied to every link mass of the plant [-]
  double inertia_scale = 1.0;   ///< applied to every link inertia and the rotor inertia [-]
  dynamics::Friction friction;  ///< friction of the plant's motors
  std::int64_t counts_per_turn = 1 << 17;  ///< encoder resolution [counts/turn]
  int counter_bits = 32;  ///< width of the encoder counter, wraps modulo 2^bits [2, 32]
  std::array<std::uint32_t, 2> counter_offset{0, 0};  ///< counter value at joint angle 0 [counts]
  double encoder_noise = 0.0;  ///< standard deviation of the reading noise [counts]
  double torque_limit = 0.0;   ///< drive saturation [N m]; 0: the robot's peak_torque
  std::uint64_t seed = 1;      ///< seed of the sensor noise

  /// Throws model::ModelError naming the first bad field.
  void validate() const;
};

/// Raw encoder counters of both motors, sampled at one instant.
struct EncoderReading {
  std::array<std::uint32_t, 2> counts{0, 0};  ///< counter values, modulo 2^counter_bits
  double time = 0.0;                          ///< plant time of the sample [s]
};

/// Outcome of advancing the plant.
enum class PlantStatus {
  Ok,
  InvalidCommand,  ///< a torque or duration was not finite (or negative): ignored
  ModelFailure,    ///< forward dynamics undefined (type-2 singular, disassembled): not advanced
};

std::string_view to_string(PlantStatus status);

/// Simulated DexTAR behind the interface real drives have: enable, torque command, encoder
/// counters, a clock. Closed-chain forward dynamics (DynamicModel::forward) on a copy of the robot
/// scaled by the mismatch factors, friction, drive saturation; RK4 at a fine fixed step with the
/// torque command held over each call to advance(). Cyclic calls do not allocate.
class Plant {
 public:
  /// Starts at rest at q0 (or with velocity qd0), time 0, drives disabled. Throws
  /// model::ModelError on bad options or robot, or when q0 is not a valid configuration.
  Plant(const model::RobotModel& robot, const PlantOptions& options, const Joints& q0,
        const Vec2& qd0 = Vec2::Zero());

  /// Drives on: torque commands apply from now.
  void enable() { enabled_ = true; }
  /// Drives off: zero torque whatever the command.
  void disable() { enabled_ = false; }
  bool enabled() const { return enabled_; }

  /// Torque command of both motors [N m], held until the next one; clamped to the drive
  /// saturation. A non-finite command is ignored (the drives apply zero) and reported.
  PlantStatus write_torque(const Vec2& tau);
  /// External torque on the motor shafts (a hand, a collision) [N m], added to the drives'.
  void set_disturbance(const Vec2& tau) { disturbance_ = tau; }

  /// Integrates `duration` [s] of motion in steps of options().step (the last one shorter).
  PlantStatus advance(double duration);

  /// Encoder counters now, with quantization, noise and wrap.
  EncoderReading read_encoders();
  /// Plant time [s].
  double time() const { return time_; }

  /// True joint angles [rad], unwrapped (for tests and logs, not for a controller).
  const Joints& position() const { return q_; }
  /// True joint rates [rad/s].
  const Vec2& velocity() const { return qd_; }
  /// Torque the drives apply now, after enable and saturation [N m].
  Vec2 applied_torque() const;
  /// Number of torque commands clamped by the saturation, per motor.
  const std::array<std::int64_t, 2>& saturation_count() const { return saturations_; }
  /// Kinetic energy of the plant [J].
  double kinetic_energy() const;
  /// The plant's own dynamic model (the robot scaled by the mismatch factors).
  const dynamics::DynamicModel& model() const { return model_; }
  const PlantOptions& options() const { return options_; }
  /// Drive saturation in use [N m].
  double torque_limit() const { return torque_limit_; }

 private:
  /// Joint accelerations at (q, qd) under the held torque; false when the model is undefined.
  bool acceleration(const Joints& q, const Vec2& qd, Vec2& qdd) const;
  /// One RK4 step of length h; false (state unchanged) when the model is undefined.
  bool rk4_step(double h);

  PlantOptions options_;
  dynamics::DynamicModel model_;
  double torque_limit_;
  Joints q_;
  Vec2 qd_;
  Vec2 command_ = Vec2::Zero();
  Vec2 disturbance_ = Vec2::Zero();
  double time_ = 0.0;
  bool enabled_ = false;
  std::array<std::int64_t, 2> saturations_{0, 0};
  std::mt19937_64 random_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

/// The robot with link masses scaled by mass_scale and inertias (links and rotor) by inertia_scale.
model::RobotModel scaled_robot(const model::RobotModel& robot, double mass_scale,
                               double inertia_scale);

}  // namespace fivebar::sim
