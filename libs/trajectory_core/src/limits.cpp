#include "fivebar/trajectory/limits.hpp"

#include <cmath>
#include <cstdio>

namespace fivebar::trajectory {

std::size_t sample_count(double duration, double period) {
  return static_cast<std::size_t>(std::ceil(duration / period - 1e-9)) + 1;
}

std::string size_problem(double duration, double period, const std::string& subject) {
  char text[128];
  if (!(duration <= kMaxPlanDuration)) {
    std::snprintf(text, sizeof text, " %.6g s: above the cap of %.6g s (MAX_PLAN_DURATION)",
                  duration, kMaxPlanDuration);
    return subject + text;
  }
  const std::size_t count = sample_count(duration, period);
  if (count <= kMaxTrajectoryPoints) return {};
  std::snprintf(text, sizeof text, " %.6g s, sampled every %.6g s, in ", duration, period);
  return subject + text + count_problem(count);
}

std::string count_problem(std::size_t count) {
  if (count <= kMaxTrajectoryPoints) return {};
  return std::to_string(count) + " points: above the cap of " +
         std::to_string(kMaxTrajectoryPoints) + " points (MAX_TRAJECTORY_POINTS)";
}

}  // namespace fivebar::trajectory
