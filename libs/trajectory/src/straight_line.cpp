#include "fivebar/trajectory/straight_line.hpp"

#include <cmath>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

PathLimits path_limits(const Joints& start, const Joints& goal, const JointLimits& limits) {
  if (!start.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument("straight line: start and goal must be finite");
  }
  for (const double limit : {limits.velocity, limits.acceleration, limits.jerk}) {
    if (!std::isfinite(limit) || limit <= 0.0) {
      throw std::invalid_argument(
          "straight line: velocity, acceleration and jerk limits must be positive");
    }
  }
  // A motion of zero length still gets a well-formed (instant) profile.
  const double scale = std::max((goal - start).cwiseAbs().maxCoeff(), 1e-12);
  return {limits.velocity / scale, limits.acceleration / scale, limits.jerk / scale};
}

}  // namespace

StraightLine::StraightLine(const Joints& start, const Joints& goal, const JointLimits& limits,
                           Shape shape)
    : start_(start),
      goal_(goal),
      shape_(shape),
      scale_((goal - start).cwiseAbs().maxCoeff()),
      trapezoid_(path_limits(start, goal, limits)),
      smoothed_(path_limits(start, goal, limits)) {}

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
