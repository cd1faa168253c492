#include "fivebar/workspace/grid.hpp"

#include <stdexcept>
#include <string>

namespace fivebar::workspace {

GridSpec GridSpec::from_resolution(double resolution) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw std::invalid_argument("map resolution must be a positive number");
  }
  if (resolution > 90.0 * kDeg || resolution < 0.01 * kDeg) {
    throw std::invalid_argument("map resolution must lie in [0.01, 90] deg, not " +
                                std::to_string(resolution / kDeg) + " deg");
  }
  GridSpec grid;
  grid.cells_per_turn = static_cast<int>(std::lround(2.0 * std::numbers::pi / resolution));
  grid.validate();
  return grid;
}

void GridSpec::validate() const {
  if (cells_per_turn < 4 || cells_per_turn > 36000) {
    throw std::invalid_argument("map cells per turn must lie in [4, 36000], not " +
                                std::to_string(cells_per_turn));
  }
}

}  // namespace fivebar::workspace
