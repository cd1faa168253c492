#include "fivebar/workspace/area.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fivebar::workspace {
namespace {

AreaFigures figures(const std::vector<std::uint8_t>& masks, double cell_area) {
  AreaFigures result;
  std::array<std::size_t, 4> per_mode{};
  std::size_t total = 0;
  for (const std::uint8_t mask : masks) {
    if (mask != 0) ++total;
    for (int m = 0; m < 4; ++m) per_mode[m] += (mask >> m) & 1u;
  }
  result.total = static_cast<double>(total) * cell_area;
  for (int m = 0; m < 4; ++m) {
    result.per_mode[m] = static_cast<double>(per_mode[m]) * cell_area;
    if (result.per_mode[m] > result.single_mode_best) {
      result.single_mode_best = result.per_mode[m];
      result.best_mode = static_cast<WorkingMode>(m);
    }
  }
  return result;
}

}  // namespace

void CoverageOptions::validate() const {
  if (!std::isfinite(step) || step <= 0.0) {
    throw std::invalid_argument("coverage step must be a positive number of metres");
  }
}

Coverage cartesian_coverage(const FiveBar& five_bar, const JointMap& map,
                            const CoverageOptions& options) {
  options.validate();
  const model::RobotModel& robot = five_bar.robot();
  const double reach = std::max(robot.arm_reach(0), robot.arm_reach(1));
  const double half_base = robot.geometry.base_distance / 2.0;
  Coverage coverage;
  coverage.step = options.step;
  const auto first = [&](double low) { return std::floor(low / options.step); };
  const auto last = [&](double high) { return std::ceil(high / options.step); };
  const double x0 = first(-half_base - reach);
  const double y0 = first(-reach);
  coverage.origin = options.step * Vec2(x0, y0);
  coverage.nx = static_cast<int>(last(half_base + reach) - x0) + 1;
  coverage.ny = static_cast<int>(last(reach) - y0) + 1;
  const std::size_t points = std::size_t(coverage.nx) * coverage.ny;
  coverage.free_modes.assign(points, 0);
  coverage.restricted_modes.assign(points, 0);
  parallel_rows(
      coverage.ny, options.threads,
      [&](int iy) {
        for (int ix = 0; ix < coverage.nx; ++ix) {
          const std::size_t k = coverage.index(ix, iy);
          for (const auto& solution : five_bar.inverse_all(coverage.point(ix, iy))) {
            if (!solution.valid || !robot.allows(solution.mode)) continue;
            const auto bit = static_cast<std::uint8_t>(1u << static_cast<int>(solution.mode));
            const auto [i1, i3] = map.cell_of(solution.q);
            if (map.passable(i1, i3, false)) coverage.free_modes[k] |= bit;
            if (map.passable(i1, i3, true)) coverage.restricted_modes[k] |= bit;
          }
        }
      },
      options.progress);
  return coverage;
}

AreaReport workspace_area(const Coverage& coverage) {
  const double cell_area = coverage.step * coverage.step;
  return {coverage.step, figures(coverage.free_modes, cell_area),
          figures(coverage.restricted_modes, cell_area)};
}

}  // namespace fivebar::workspace
