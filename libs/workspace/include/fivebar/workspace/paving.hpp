#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::workspace {

/// An axis-aligned box of whole cells on the principal turn: cells [lo, hi) on each axis.
struct CellBox {
  std::array<int, 2> lo{};  ///< first cell on q1, q3
  std::array<int, 2> hi{};  ///< one past the last cell on q1, q3
  int cells() const { return (hi[0] - lo[0]) * (hi[1] - lo[1]); }
};

/// A connection from one box to an adjacent one (they share a stretch of a side).
struct BoxEdge {
  std::uint32_t target = 0;           ///< box index
  std::array<std::int8_t, 2> turn{};  ///< turns added to reach the target across a seam (-1, 0, 1)
  double length = 0.0;                ///< centre -> portal -> target centre [rad]
  Joints portal;                      ///< middle of the shared side, in the source box's turn [rad]
};

/// SIVIA paving of a joint-space map (thesis 6.4.2) and its connectivity graph.
///
/// Boxes are bisected, longer side first, until they hold only passable cells (kept) or only
/// impassable ones (dropped; a single cell is one or the other), so every kept box is passable cell
/// by cell and the boxes cover exactly the passable cells. Boxes are adjacent when they share part
/// of a side, including across the seams of the torus (the edge then carries a turn offset). Edge
/// lengths go through the middle of the shared side: the straight line between two centres can
/// leave the two boxes when they differ in size, the broken line through the portal cannot. The
/// graph is stored in compressed sparse rows (the thesis's dense matrix ran out of memory at 1
/// deg).
class Paving {
 public:
  /// Paves the passable cells (free, and restricted when allow_restricted).
  static Paving build(const JointMap& map, bool allow_restricted);

  bool allow_restricted() const { return allow_restricted_; }
  const GridSpec& grid() const { return grid_; }
  const std::vector<CellBox>& boxes() const { return boxes_; }
  /// Centre of box b on the principal turn [rad].
  Joints centre(std::size_t b) const;
  /// Edges out of box b.
  std::span<const BoxEdge> edges(std::size_t b) const {
    return {edges_.data() + offsets_[b], edges_.data() + offsets_[b + 1]};
  }
  std::size_t edge_count() const { return edges_.size(); }
  /// Box that holds a cell of the principal turn, or -1 when the cell is not passable.
  std::int32_t box_at(int i1, int i3) const {
    return labels_[std::size_t(i1) * grid_.cells_per_turn + i3];
  }

 private:
  GridSpec grid_;
  bool allow_restricted_ = false;
  std::vector<CellBox> boxes_;
  std::vector<std::int32_t> labels_;    ///< cell -> box, -1 outside every box
  std::vector<std::uint32_t> offsets_;  ///< CSR row starts, boxes + 1 entries
  std::vector<BoxEdge> edges_;
};

}  // namespace fivebar::workspace
