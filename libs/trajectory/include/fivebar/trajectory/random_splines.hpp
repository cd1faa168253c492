#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/dynamics/time_scaling.hpp"
#include "fivebar/trajectory/cubic_spline.hpp"
#include "fivebar/trajectory/joint_constraints.hpp"
#include "fivebar/trajectory/motion_checker.hpp"
#include "fivebar/trajectory/termination.hpp"

namespace fivebar::trajectory {

/// Settings of the random cubic splines method (Chettibi and Lehtihet; thesis 6.6.1, 6.7).
struct RandomSplineOptions {
  double mu = 1.0;           ///< weight of time against effort in (0, 1]; 1: minimum time [-]
  std::uint64_t seed = 1;    ///< of the stochastic search
  int max_free_points = 7;   ///< outer loop stops above this many via points (1, 3, 7, ...)
  int max_failures = 60;     ///< inner loop: trials in a row without improvement
  int max_trials = 4000;     ///< all trials together (keeps a run bounded and deterministic)
  double expansion = 1.5;    ///< half-size of a new point's region / half its neighbours' gap [-]
  double contraction = 0.3;  ///< an optimized point's region, relative to a new point's [-]
  double failure_shrink = 0.9;  ///< every failure in a row shrinks all regions by this [-]
  double relative_gain = 0.0;   ///< outer loop stops when a level gains less; 0: every level [-]
  int torque_samples = 100;     ///< samples of x in [0, 1] for [T_L, T_R] during the search
  int final_torque_samples = 4000;  ///< samples of x for the final interval of the best spline
  double safety_factor = 1e-4;  ///< final T is raised by this fraction over the sampled bound [-]
  double sample_period = 1e-3;  ///< period of the final validation by validate_trajectory [s]

  /// Throws std::invalid_argument on a value out of range.
  void validate() const;
};

/// Outcome of plan_random_splines.
enum class RandomSplineStatus {
  Ok,       ///< a motion within the limits and the map
  NoPath,   ///< no trial met the constraints
  Timeout,  ///< the termination came before any trial met them
  Invalid,  ///< bad input
};

/// "ok", "no_path", "timeout", "invalid".
std::string_view to_string(RandomSplineStatus status);

/// The best spline found and how the search went.
struct RandomSplineResult {
  RandomSplineStatus status = RandomSplineStatus::Invalid;
  std::string message;
  std::optional<CubicSplineMotion> motion;  ///< set when status is Ok
  double duration = 0.0;                    ///< T [s], when Ok
  double objective = 0.0;                   ///< mu T + (1 - mu) integral of |psi|^2 dt, when Ok
  int trials = 0;                           ///< random trajectories generated
  int free_points = 0;                      ///< via points of the best spline
};

/// Coefficients of the objective in the normalized time x = t / T (thesis eq. 6.13-6.16):
/// F(T) = s3 T + s2 / T + s1 / T^3.
struct ObjectiveCoefficients {
  double s1 = 0.0;  ///< (1 - mu) integral of sum H_j^2 dx [s^4]
  double s2 = 0.0;  ///< 2 (1 - mu) integral of sum H_j Gbar_j dx [s^2]
  double s3 = 0.0;  ///< mu + (1 - mu) integral of sum Gbar_j^2 dx [-]

  /// F(T) for T > 0 [s].
  double objective(double duration) const {
    return s3 * duration + s2 / duration + s1 / (duration * duration * duration);
  }
  /// The minimum of F over T > 0, eq. 6.17 (the form that does not cancel for the sign of s2);
  /// 0 when s1 = 0 (minimum time); infinite when s3 = 0 [s].
  double optimal_duration() const;
};

/// A path in the normalized time x in [0, 1]: the spline with durations summing to 1.
/// T_v, T_a of eq. 6.21 and 6.23 and their maximum T* (eq. 6.19) from its exact peaks, each
/// joint against its own limits [s].
double velocity_acceleration_bound(const CubicSplineMotion& normalized,
                                   const Eigen::Vector2d& max_velocity,
                                   const Eigen::Vector2d& max_acceleration);

/// The S coefficients (trapezoid rule on `samples` + 1 points of x) and the torque interval
/// [T_L, T_R] (table 6, intersected over the same samples) of a normalized spline. Status not ok
/// when the dynamics are undefined at a sample.
struct NormalizedDynamics {
  dynamics::Status status = dynamics::Status::Ok;
  ObjectiveCoefficients coefficients;
  dynamics::TimeInterval torque_interval;
};
NormalizedDynamics normalized_dynamics(const CubicSplineMotion& normalized,
                                       const dynamics::DynamicModel& model,
                                       const Eigen::Vector2d& tau_max, double mu, int samples);

/// Random cubic splines from `start` to `goal` (unwrapped joints [rad]) at rest at both ends.
/// Outer loop: 1 via point, then one inserted between each pair (1, 3, 7, ...) up to
/// max_free_points, or until a level gains less than relative_gain (never by default: the inner
/// loop is random, a level that gains little may be followed by one that gains more).
/// Inner loop (ASRT, 6.7): every via point drawn uniformly in a square (an interval of arc length
/// on a fixed path) around its base point, of half-side expansion * half the distance between its
/// neighbours, times `contraction` for a point already optimized; trials until max_failures in a
/// row do not improve. Our addition: each failure in a row also shrinks every region by
/// failure_shrink (an improvement resets them), so the search refines around its best.
/// Each trial's spline has uniform knots in the normalized time (n + 1 equal intervals summing to
/// 1); a level's new points start on the best spline halfway in time between its points (halfway
/// in arc length on a fixed path), so the old points keep their times and a level starts from the
/// previous level's curve. T = max(T_opt (6.17), T*, T_L); a trial is rejected when T > T_R, when
/// the dynamics are undefined, or when the spline, sampled the checker's step apart, meets a
/// configuration the checker does not find free (restricted ones are not). When a level finds
/// nothing, `stall_points` (A* interior waypoints) become the via points. The best spline is then
/// timed on final_torque_samples, raised by safety_factor, sampled every sample_period and must
/// pass validate_trajectory (dynamic acceleration, restricted band not allowed); a torque excess
/// there raises T by 0.1 % at a time (a few times at most), any other rejection falls back to the
/// previous improvement of the search. `fixed_path` (the A* waypoints, start first and goal last)
/// set: via points are drawn on that polyline by arc length, kept in order. The search stops,
/// with its best so far, once `termination` is reached. Deterministic for a seed unless that stops
/// it. Never throws; bad input gives Invalid.
RandomSplineResult plan_random_splines(const dynamics::DynamicModel& model,
                                       const MotionChecker& checker, const Joints& start,
                                       const Joints& goal, const JointConstraints& limits,
                                       const std::vector<Joints>* fixed_path,
                                       const std::vector<Joints>& stall_points,
                                       const Termination& termination,
                                       const RandomSplineOptions& options = {});

}  // namespace fivebar::trajectory
