#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::workspace {

using kinematics::Joints;
using kinematics::Vec2;

/// Turns searched on each side of the principal tile: q1, q3 in [-3 pi, 3 pi) (3 x 3 tiles).
inline constexpr int kSearchTurns = 1;

/// Square grid over the torus of the actuated joints. Cell i of an axis covers
/// [-pi + i r, -pi + (i + 1) r) and is represented by its centre sample -pi + (i + 1/2) r, so the
/// tiles of the multi-turn search start exactly at -540, -180 and 180 degrees. Unwrapped indices
/// j (any integer) name the same cells on other turns: cell j mod n, turn floor(j / n).
struct GridSpec {
  int cells_per_turn = 360;  ///< n, cells per axis and per turn

  /// Grid whose resolution is the nearest that divides a turn; throws std::invalid_argument when
  /// the resolution is not finite, not positive, coarser than 90 deg or finer than 0.01 deg.
  static GridSpec from_resolution(double resolution);

  /// Throws std::invalid_argument when cells_per_turn is outside [4, 36000].
  void validate() const;

  double resolution() const { return 2.0 * std::numbers::pi / cells_per_turn; }  ///< [rad]
  /// Centre of cell 0, the first sample [rad].
  double origin() const { return -std::numbers::pi + resolution() / 2.0; }
  /// Centre of unwrapped cell j [rad].
  double centre(std::int64_t j) const { return origin() + static_cast<double>(j) * resolution(); }
  /// Unwrapped cell that holds angle q [rad].
  std::int64_t unwrapped_index(double q) const {
    return static_cast<std::int64_t>(std::floor((q + std::numbers::pi) / resolution()));
  }
  /// Cell j on the principal turn, in [0, n).
  int wrap(std::int64_t j) const {
    const std::int64_t r = j % cells_per_turn;
    return static_cast<int>(r < 0 ? r + cells_per_turn : r);
  }
  /// Turn of unwrapped cell j: 0 for the principal tile [-pi, pi).
  int turn(std::int64_t j) const {
    const std::int64_t n = cells_per_turn;
    return static_cast<int>(j >= 0 ? j / n : -((-j + n - 1) / n));
  }
  /// True when unwrapped cell j lies in the multi-turn search range.
  bool in_search_range(std::int64_t j) const {
    return j >= -kSearchTurns * std::int64_t{cells_per_turn} &&
           j < (kSearchTurns + 1) * std::int64_t{cells_per_turn};
  }
  /// True when q lies in the multi-turn search range [-3 pi, 3 pi) on both axes. Angles a turn
  /// beyond it are refused before their cell index is computed (it would not fit an int64).
  bool in_search_range(const Joints& q) const {
    constexpr double kBeyond = 2.0 * std::numbers::pi * (kSearchTurns + 1);  // [rad]
    return std::abs(q[0]) < kBeyond && std::abs(q[1]) < kBeyond &&
           in_search_range(unwrapped_index(q[0])) && in_search_range(unwrapped_index(q[1]));
  }
};

}  // namespace fivebar::workspace
