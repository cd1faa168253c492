#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/trajectory/motion.hpp"

namespace fivebar::trajectory {

/// The planning methods (plan.idl PlanMethod, without AUTO).
enum class Method {
  TimeOptimal,
  RandomSplines,       ///< Chettibi and Lehtihet, free path (thesis 6.6.1)
  RandomSplinesFixed,  ///< on the A* path (6.6.2)
  NlpFixed,            ///< Lin, Chang and Luh cubic splines on the A* path (6.6.4)
  StraightLine,        ///< trapezoidal velocity, straight line in joint space (6.6.3)
  StraightLineSmooth,  ///< the smoothed (jerk-limited) trapezoid
  CartesianPath,       ///< a Cartesian path followed in one working mode (7.2.6)
};

/// CLI name: time-optimal, splines, splines-fixed, nlp, straight, straight-smooth, cartesian.
std::string_view to_string(Method method);
std::optional<Method> parse_method(std::string_view name);

/// True for the methods timed with the dynamic model, which the "with dynamics" acceleration
/// limit applies to (thesis table 7); the others use the "without dynamics" one.
constexpr bool uses_dynamic_model(Method method) {
  return method == Method::TimeOptimal || method == Method::RandomSplines ||
         method == Method::RandomSplinesFixed || method == Method::CartesianPath;
}

/// One sample at the controller period (plan.idl TrajectoryPoint).
struct TrajectoryPoint {
  double time = 0.0;                     ///< from the start [s]
  Joints position = Joints::Zero();      ///< [rad], unwrapped
  Joints velocity = Joints::Zero();      ///< [rad/s]
  Joints acceleration = Joints::Zero();  ///< [rad/s^2]
  Joints effort = Joints::Zero();        ///< [N m], from the dynamic model
};

/// A sampled trajectory, what planners return and executors run.
struct Trajectory {
  Method method = Method::StraightLine;
  std::vector<TrajectoryPoint> points;

  double duration() const { return points.empty() ? 0.0 : points.back().time; }
};

/// Position [rad] on the cubic Hermite curve of the positions and velocities of `a` and `b`, at
/// fraction u in [0, 1] of the time from a to b.
Joints hermite_position(const TrajectoryPoint& a, const TrajectoryPoint& b, double u);

/// State at time t [s] (clamped to the first and last points): positions on the Hermite curve of
/// the two points around t, velocity its derivative, acceleration linear between the points, jerk
/// the slope of that line. `hint` is the segment used last (updated): a forward sweep costs O(1)
/// per call. No allocation.
JointState interpolate(const Trajectory& trajectory, double t, std::size_t& hint);

/// Result of sampling: the trajectory, or the reason the dynamics are undefined somewhere or the
/// motion is too long to sample.
struct SampleResult {
  bool ok = false;
  bool over_cap = false;  ///< refused unsampled: longer than the caps of limits.hpp
  std::string message;
  Trajectory trajectory;
};

/// Samples a motion every `period` [s] from 0 to its duration (the last sample exactly at the end)
/// with the torque of the dynamic model at each sample; a motion beyond the caps of limits.hpp is
/// refused before any sample is made.
SampleResult sample(const Motion& motion, Method method, double period,
                    const dynamics::DynamicModel& dynamics);

/// The torque a motion asks of the drives at one state, the one rule of the torque limits for the
/// planners, the validator and the supervisor: per joint the larger of |tau| and |tau + friction
/// at qd| [N m] (the drives overcome the motors' friction, which never brakes for the plan); tau
/// is the rigid bodies' torque, DynamicModel::inverse (what a sample stores as its effort).
Joints drive_torque(const Joints& tau, const Joints& velocity, const dynamics::Friction& friction);

}  // namespace fivebar::trajectory
