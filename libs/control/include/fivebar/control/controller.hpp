#pragma once

#include <Eigen/Core>
#include <array>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/dynamics/friction.hpp"
#include "fivebar/trajectory/motion.hpp"

namespace fivebar::control {

using kinematics::Joints;
using Vec2 = Eigen::Vector2d;

/// Diagonal PID gains, the same on both joints.
struct Gains {
  double kp = 0.0;  ///< [1/s^2]
  double ki = 0.0;  ///< [1/s^3]
  double kd = 0.0;  ///< [1/s]

  /// One triple pole lambda of the error dynamics (thesis eq. 5.5-5.7): kd = 3 lambda,
  /// kp = 3 lambda^2, ki = lambda^3. Throws std::invalid_argument unless lambda > 0.
  static Gains from_pole(double lambda);
};

/// Settings of the computed-torque PID.
struct ControllerOptions {
  double pole = 60.0;                        ///< triple pole lambda of eq. 5.5-5.7 [1/s]
  dynamics::Friction friction;               ///< estimated friction, compensated at qd_d
  double torque_limit = 0.0;                 ///< command clamp [N m]; 0: the robot's peak_torque
  double max_integral_acceleration = 200.0;  ///< anti-windup: |ki int(e)| <= this [rad/s^2]
  bool mid_period_model = true;  ///< M and c at the state predicted half a period ahead (the
                                 ///< command is held over the period)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Why a command could not be computed.
enum class ControlStatus {
  Ok,
  InvalidInput,  ///< a measured or desired value is not finite
  ModelFailure,  ///< the identified model is undefined at the measured state (type-2 singular)
};

/// Output of one control period.
struct ControlOutput {
  ControlStatus status = ControlStatus::Ok;
  Vec2 torque = Vec2::Zero();                   ///< command after saturation [N m]; zero unless ok
  Vec2 error = Vec2::Zero();                    ///< tracking error q_d - q [rad]
  std::array<bool, 2> saturated{false, false};  ///< the command was clamped on this joint
};

/// Computed-torque PID with friction compensation (thesis 5.2.3, eq. 5.1-5.7):
/// tau = M(q) u + c(q, qd) + f(qd_d), u = qdd_d + kd e_dot + kp e + ki int(e), on the identified
/// model given at construction. Anti-windup: the integral stops growing on a saturated joint in
/// the direction that saturates it, and ki int(e) is bounded. No allocation, no blocking.
class ComputedTorque {
 public:
  /// Throws std::invalid_argument on bad options.
  ComputedTorque(dynamics::DynamicModel model, const ControllerOptions& options);

  /// One period: desired state (jerk unused), measured q and qd, period dt [s] (> 0) for the
  /// integral.
  ControlOutput compute(const trajectory::JointState& desired, const Joints& q, const Vec2& qd,
                        double dt);
  /// Clears the integral of the error.
  void reset() { integral_.setZero(); }

  const Gains& gains() const { return gains_; }
  const ControllerOptions& options() const { return options_; }
  double torque_limit() const { return torque_limit_; }
  const Vec2& integral() const { return integral_; }  ///< int(e) dt [rad s]
  /// The identified model the controller uses.
  const dynamics::DynamicModel& model() const { return model_; }

 private:
  dynamics::DynamicModel model_;
  ControllerOptions options_;
  Gains gains_;
  double torque_limit_;
  Vec2 integral_ = Vec2::Zero();
};

}  // namespace fivebar::control
