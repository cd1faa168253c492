#pragma once

#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/trajectory/profile.hpp"

namespace fivebar::trajectory {

using kinematics::Joints;

/// Positions, velocities, accelerations and jerks of both actuated joints at one instant.
struct JointState {
  Joints position = Joints::Zero();      ///< [rad]
  Joints velocity = Joints::Zero();      ///< [rad/s]
  Joints acceleration = Joints::Zero();  ///< [rad/s^2]
  Joints jerk = Joints::Zero();          ///< [rad/s^3]
};

/// Per-joint limits of a kinematic timing law (the "without dynamics" set of the thesis).
struct JointLimits {
  double velocity = 0.0;      ///< [rad/s]
  double acceleration = 0.0;  ///< [rad/s^2]
  double jerk = 0.0;          ///< [rad/s^3]
};

/// Straight line in joint space, timed so that both joints start, cruise and stop together
/// (thesis 6.6.3): trapezoidal velocity, or the smoothed (jerk-limited) trapezoid.
class StraightLine {
 public:
  enum class Shape { Trapezoid, Smoothed };

  /// Throws std::invalid_argument for non-finite positions or non-positive limits.
  StraightLine(const Joints& start, const Joints& goal, const JointLimits& limits, Shape shape);

  double duration() const;
  JointState at(double t) const;
  const Joints& start() const { return start_; }
  const Joints& goal() const { return goal_; }

 private:
  Joints start_;
  Joints goal_;
  Shape shape_;
  double scale_;  ///< largest joint displacement [rad]; limits on s are the joint limits / scale
  TrapezoidProfile trapezoid_;
  DoubleSProfile smoothed_;
};

}  // namespace fivebar::trajectory
