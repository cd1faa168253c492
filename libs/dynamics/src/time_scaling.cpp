#include "fivebar/dynamics/time_scaling.hpp"

#include <algorithm>
#include <cmath>

namespace fivebar::dynamics {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

TimeInterval infeasible() {
  return {kInfinity, 0.0, false};
}

/// Durations T with low <= h / T^2 <= high (low < high): table 6 for one joint.
TimeInterval one_joint(double h, double low, double high) {
  if (!std::isfinite(h) || !std::isfinite(low) || !std::isfinite(high)) return infeasible();
  if (h == 0.0) return low <= 0.0 && 0.0 <= high ? TimeInterval{} : infeasible();
  // u = 1/T^2 > 0 must satisfy low <= h u <= high.
  const double u_bound_a = (h > 0.0 ? high : low) / h;  // u <= this
  const double u_bound_b = (h > 0.0 ? low : high) / h;  // u >= this
  if (u_bound_a <= 0.0) return infeasible();
  TimeInterval interval;
  interval.lower = 1.0 / std::sqrt(u_bound_a);
  if (u_bound_b > 0.0) interval.upper = 1.0 / std::sqrt(u_bound_b);
  interval.feasible = interval.lower <= interval.upper;
  return interval;
}

}  // namespace

TimeInterval TimeInterval::intersect(const TimeInterval& other) const {
  TimeInterval both{std::max(lower, other.lower), std::min(upper, other.upper),
                    feasible && other.feasible};
  both.feasible = both.feasible && both.lower <= both.upper;
  return both;
}

TimeInterval torque_time_interval(const Eigen::Vector2d& h, const Eigen::Vector2d& gravity) {
  TimeInterval interval;
  for (int j = 0; j < 2; ++j) {
    interval = interval.intersect(one_joint(h[j], -1.0 - gravity[j], 1.0 - gravity[j]));
  }
  return interval;
}

}  // namespace fivebar::dynamics
