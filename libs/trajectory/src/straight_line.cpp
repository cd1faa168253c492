#include "fivebar/trajectory/straight_line.hpp"

#include <cmath>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

/// The limits on s of the joint nearest its own: each joint's limits over its displacement.
PathLimits path_limits(const Joints& start, const Joints& goal, const Eigen::Vector2d& velocity,
                       const Eigen::Vector2d& acceleration, const Eigen::Vector2d& jerk) {
  if (!start.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument("straight line: start and goal must be finite");
  }
  for (const Eigen::Vector2d* limit : {&velocity, &acceleration, &jerk}) {
    if (!limit->allFinite() || (limit->array() <= 0.0).any()) {
      throw std::invalid_argument(
          "straight line: velocity, acceleration and jerk limits must be positive");
    }
  }
  // A motion of zero length still gets a well-formed (instant) profile.
  const Eigen::Vector2d scale = (goal - start).cwiseAbs().cwiseMax(1e-12);
  return {velocity.cwiseQuotient(scale).minCoeff(), acceleration.cwiseQuotient(scale).minCoeff(),
          jerk.cwiseQuotient(scale).minCoeff()};
}

}  // namespace

StraightLine::StraightLine(const Joints& start, const Joints& goal, const JointLimits& limits,
                           Shape shape)
    : StraightLine(start, goal, limits.velocity, limits.acceleration, limits.jerk, shape) {}

StraightLine::StraightLine(const Joints& start, const Joints& goal, const Eigen::Vector2d& velocity,
                           const Eigen::Vector2d& acceleration, const Eigen::Vector2d& jerk,
                           Shape shape)
    : start_(start),
      goal_(goal),
      shape_(shape),
      scale_((goal - start).cwiseAbs().maxCoeff()),
      trapezoid_(path_limits(start, goal, velocity, acceleration, jerk)),
      smoothed_(path_limits(start, goal, velocity, acceleration, jerk)) {}

double StraightLine::duration() const {
  if (scale_ == 0.0) return 0.0;
  return shape_ == Shape::Trapezoid ? trapezoid_.duration() : smoothed_.duration();
}

JointState StraightLine::at(double t) const {
  if (scale_ == 0.0) return JointState{start_, Joints::Zero(), Joints::Zero(), Joints::Zero()};
  const PathState s = shape_ == Shape::Trapezoid ? trapezoid_.at(t) : smoothed_.at(t);
  const Joints delta = goal_ - start_;
  return {start_ + s.s * delta, s.sd * delta, s.sdd * delta, s.sddd * delta};
}

}  // namespace fivebar::trajectory
