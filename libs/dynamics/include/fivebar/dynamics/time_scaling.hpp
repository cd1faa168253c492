#pragma once

#include <Eigen/Core>
#include <limits>

namespace fivebar::dynamics {

/// Durations T of a time-scaled path that keep a torque constraint, [lower, upper] [s].
struct TimeInterval {
  double lower = 0.0;                                      ///< [s]
  double upper = std::numeric_limits<double>::infinity();  ///< [s], infinite when unbounded
  bool feasible = true;  ///< false when no duration works (e.g. |Gbar| > 1)

  /// The durations that both intervals allow.
  TimeInterval intersect(const TimeInterval& other) const;
};

/// Durations T for which -1 <= H_j / T^2 + Gbar_j <= 1 on every joint j (thesis table 6, after
/// Dombre and Khalil): h = H [s^2] and gravity = Gbar [-] from NormalizedTerms at one path sample.
/// Intersect over the samples of a path to get the interval of eq. 6.25.
TimeInterval torque_time_interval(const Eigen::Vector2d& h, const Eigen::Vector2d& gravity);

}  // namespace fivebar::dynamics
