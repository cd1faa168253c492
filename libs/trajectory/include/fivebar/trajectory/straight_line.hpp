#pragma once

#include "fivebar/trajectory/motion.hpp"
#include "fivebar/trajectory/profile.hpp"

namespace fivebar::trajectory {

/// Straight line in joint space, timed so that both joints start, cruise and stop together
/// (thesis 6.6.3): trapezoidal velocity, or the smoothed (jerk-limited) trapezoid.
class StraightLine : public Motion {
 public:
  enum class Shape { Trapezoid, Smoothed };

  /// Throws std::invalid_argument for non-finite positions or non-positive limits.
  StraightLine(const Joints& start, const Joints& goal, const JointLimits& limits, Shape shape);
  /// Limits per joint (index 0: q1, 1: q3) [rad/s, rad/s^2, rad/s^3]: the line goes as fast as
  /// the joint nearest its own limits allows.
  StraightLine(const Joints& start, const Joints& goal, const Eigen::Vector2d& velocity,
               const Eigen::Vector2d& acceleration, const Eigen::Vector2d& jerk, Shape shape);

  double duration() const override;
  JointState at(double t) const override;
  const Joints& start() const { return start_; }
  const Joints& goal() const { return goal_; }

 private:
  Joints start_;
  Joints goal_;
  Shape shape_;
  double scale_;  ///< largest joint displacement [rad]; 0: no motion
  TrapezoidProfile trapezoid_;
  DoubleSProfile smoothed_;
};

}  // namespace fivebar::trajectory
