#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/workspace/grid.hpp"
#include "fivebar/workspace/obstacles.hpp"
#include "fivebar/workspace/parallel.hpp"

namespace fivebar::workspace {

using kinematics::CellState;
using kinematics::FiveBar;
using kinematics::Reason;
using model::WorkingMode;

/// What one cell of the map holds.
struct Cell {
  CellState state = CellState::Blocked;
  Reason reason = Reason::Disassembled;
  std::optional<WorkingMode> mode;  ///< working mode at the cell's sample; none when disassembled
};

/// How to build a joint-space map.
struct MapOptions {
  GridSpec grid;          ///< default 1 deg, 360 x 360
  ObstacleSet obstacles;  ///< merged into the map with reason obstacle
  unsigned threads = 0;   ///< 0: one per core
  ProgressCallback progress;
};

/// Joint-space map of one robot (thesis 6.4.1) on the torus of (q1, q3), periodic in both.
///
/// Each cell is judged at its centre sample, as the thesis does: the verdict of
/// FiveBar::interference there, then blocked (mode not allowed) when the robot does not allow the
/// sample's working mode, then blocked (obstacle) when the tool disc (or a link, if asked) touches
/// an obstacle. The map is therefore exact at its samples and says nothing finer than a cell;
/// everything built on it (paving, graph, path checks) is exact with respect to these cells.
class JointMap {
 public:
  /// Builds the map in parallel; the result does not depend on the thread count.
  /// Throws std::invalid_argument (grid) or ObstacleError (obstacles).
  static JointMap build(const FiveBar& five_bar, const MapOptions& options = {});

  /// The map of a robot whose cell states were computed elsewhere (received from fivebar-envd):
  /// modes and reasons are recomputed from the kinematics, and a cell blocked in `states` but not
  /// by the robot itself is blocked by an obstacle. Throws std::invalid_argument when the size is
  /// wrong or a cell the robot blocks is not blocked in `states` (a map of another robot).
  static JointMap from_states(const FiveBar& five_bar, const GridSpec& grid,
                              const std::vector<CellState>& states);

  const GridSpec& grid() const { return grid_; }
  int size() const { return grid_.cells_per_turn; }  ///< cells per axis
  std::size_t index(int i1, int i3) const { return std::size_t(i1) * size() + i3; }

  CellState state(int i1, int i3) const { return states_[index(i1, i3)]; }
  Reason reason(int i1, int i3) const { return reasons_[index(i1, i3)]; }
  std::optional<WorkingMode> mode(int i1, int i3) const;
  Cell cell(int i1, int i3) const { return {state(i1, i3), reason(i1, i3), mode(i1, i3)}; }
  /// Sample of a cell on the principal turn [rad].
  Joints centre(int i1, int i3) const { return {grid_.centre(i1), grid_.centre(i3)}; }

  /// The cell (on the principal turn) of any unwrapped configuration.
  std::array<int, 2> cell_of(const Joints& q) const;
  /// Cell of an unwrapped configuration.
  Cell cell_at(const Joints& q) const;

  /// Free, or restricted when the restricted band may be used.
  bool passable(int i1, int i3, bool allow_restricted) const {
    const CellState s = state(i1, i3);
    return s == CellState::Free || (allow_restricted && s == CellState::Restricted);
  }
  /// passable() for an unwrapped cell; false outside the multi-turn search range.
  bool passable_unwrapped(std::int64_t j1, std::int64_t j3, bool allow_restricted) const {
    return grid_.in_search_range(j1) && grid_.in_search_range(j3) &&
           passable(grid_.wrap(j1), grid_.wrap(j3), allow_restricted);
  }
  /// True when unwrapped cell (j1, j3) and its eight neighbours are passable_unwrapped(): one
  /// lookup of what every change of the states recomputes.
  bool cleared_unwrapped(std::int64_t j1, std::int64_t j3, bool allow_restricted) const {
    return grid_.in_search_range(j1 - 1) && grid_.in_search_range(j1 + 1) &&
           grid_.in_search_range(j3 - 1) && grid_.in_search_range(j3 + 1) &&
           (cleared_[index(grid_.wrap(j1), grid_.wrap(j3))] & cleared_bit(allow_restricted)) != 0;
  }

  /// Number of cells in a state.
  std::size_t count(CellState state) const;
  /// 'F', 'R', 'B' per cell, character i1 * n + i3.
  std::string states_string() const;

  /// Marks the free and restricted cells where the obstacles are hit (reason obstacle).
  void add_obstacles(const FiveBar& five_bar, const ObstacleSet& obstacles, unsigned threads = 0,
                     const ProgressCallback& progress = {});

 private:
  static std::uint8_t cleared_bit(bool allow_restricted) { return allow_restricted ? 2 : 1; }
  /// Recomputes cleared_ from states_: called by every function that changes the states.
  void update_cleared(unsigned threads);

  GridSpec grid_;
  std::vector<CellState> states_;
  std::vector<Reason> reasons_;
  std::vector<std::int8_t> modes_;  ///< WorkingMode as an integer, -1 when disassembled
  /// Per cell, cleared_bit(allow_restricted) set when the cell and its eight neighbours on the
  /// torus are passable.
  std::vector<std::uint8_t> cleared_;
};

}  // namespace fivebar::workspace
