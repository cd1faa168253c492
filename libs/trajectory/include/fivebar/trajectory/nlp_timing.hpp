#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/trajectory/cubic_spline.hpp"
#include "fivebar/trajectory/joint_constraints.hpp"

namespace fivebar::trajectory {

/// Outcome of a timing law on a fixed path.
enum class TimingStatus {
  Ok,              ///< a motion within the limits
  InvalidRequest,  ///< bad waypoints, limits or options
  Unreachable,     ///< a point of a Cartesian path cannot be reached in the requested mode
};

/// "ok", "invalid_request" or "unreachable" (the wire names).
std::string_view to_string(TimingStatus status);

/// The "without dynamics" limits of a constraint set: velocity, kinematic acceleration, jerk.
JointLimits kinematic_limits(const JointConstraints& constraints);

/// Nonlinear programme used to optimize the interval durations.
enum class NlpAlgorithm {
  Slsqp,   ///< sequential quadratic programming, central-difference gradients (default)
  Cobyla,  ///< derivative-free linear approximations
};

/// Settings of time_fixed_path.
struct NlpOptions {
  NlpAlgorithm algorithm = NlpAlgorithm::Slsqp;
  int max_evaluations = 2000;         ///< objective evaluations, all rounds together
  double relative_tolerance = 1e-10;  ///< stop when the durations change by less than this

  /// Throws std::invalid_argument on a non-positive count or tolerance.
  void validate() const;
};

/// A timed spline through fixed waypoints.
struct TimingResult {
  TimingStatus status = TimingStatus::InvalidRequest;
  std::string message;
  std::optional<CubicSplineMotion> motion;  ///< set when status is Ok
  int iterations = 0;                       ///< objective evaluations, all rounds together
  double equal_steps_duration = 0.0;        ///< the equal time-step spline, the baseline [s]
};

/// Smallest factor k for which the spline re-timed with durations k h stays within the limits:
/// its velocity, acceleration and jerk scale as 1/k, 1/k^2 and 1/k^3. 0 for a motion at rest.
double feasible_time_scale(const JointPeaks& peaks, const JointLimits& limits);

/// Equal time steps between the waypoints (thesis 7.2.6), as short as the limits allow: the
/// closed-form scale of a unit step. Never throws; bad input gives InvalidRequest.
TimingResult time_equal_steps(const std::vector<Joints>& waypoints, const JointLimits& limits);

/// Minimum-time durations of the spline through the waypoints under per-joint velocity,
/// acceleration and jerk limits (Lin, Chang and Luh; thesis 6.6.4, fmincon there, NLopt here).
/// Constraints are exact per piece (velocity at the knots and where the acceleration vanishes,
/// acceleration at the knots, constant jerk), normalized by the limits; SLSQP gets their
/// central-difference gradients. Runs from each of three feasible timings (equal steps, steps
/// proportional to the largest joint step, the straight line's jerk-limited profile along the
/// path length), each scaled onto the limits, restarting SLSQP from the point reached while a
/// round gains time, and keeps the fastest. Every optimizer point is scaled onto the limits
/// again, so the result is always feasible and never slower than equal steps. Deterministic.
/// Never throws; bad input gives InvalidRequest.
TimingResult time_fixed_path(const std::vector<Joints>& waypoints, const JointLimits& limits,
                             const NlpOptions& options = {});

}  // namespace fivebar::trajectory
