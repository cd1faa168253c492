#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::workspace {

/// How to sample the Cartesian plane.
struct CoverageOptions {
  double step = 0.001;   ///< grid step [m]; each point stands for step^2 of area
  unsigned threads = 0;  ///< 0: one per core
  ProgressCallback progress;
  void validate() const;  ///< throws std::invalid_argument
};

/// Which working modes reach each point of a Cartesian grid (for areas and pictures).
/// A mode reaches a point when its inverse kinematics is valid in the positive assembly mode,
/// the robot allows the mode, and the map cell of that joint solution is passable.
struct Coverage {
  Vec2 origin = Vec2::Zero();  ///< point (0, 0) of the grid [m]
  double step = 0.0;           ///< [m]
  int nx = 0;
  int ny = 0;
  std::vector<std::uint8_t> free_modes;        ///< bit m: mode m reaches the point in a free cell
  std::vector<std::uint8_t> restricted_modes;  ///< bit m: free or restricted cell
  std::size_t index(int ix, int iy) const { return std::size_t(iy) * nx + ix; }
  Vec2 point(int ix, int iy) const { return origin + step * Vec2(ix, iy); }
};

/// Samples the bounding box of the arms' reach.
Coverage cartesian_coverage(const FiveBar& five_bar, const JointMap& map,
                            const CoverageOptions& options = {});

/// Areas of one kind of coverage [m^2].
struct AreaFigures {
  std::array<double, 4> per_mode{};  ///< indexed by WorkingMode
  double total = 0.0;                ///< union over the modes (with mode changes)
  double single_mode_best = 0.0;     ///< the largest single mode (without mode changes)
  WorkingMode best_mode = WorkingMode::MinusPlus;
};

/// Areas with the full constraints (free cells only) and with the restricted band counted.
struct AreaReport {
  double step = 0.0;  ///< [m]
  AreaFigures full;
  AreaFigures with_restricted;
};

AreaReport workspace_area(const Coverage& coverage);

}  // namespace fivebar::workspace
