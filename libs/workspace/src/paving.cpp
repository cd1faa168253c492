#include "fivebar/workspace/paving.hpp"

#include <algorithm>
#include <numbers>

namespace fivebar::workspace {
namespace {

/// Summed-area table of the cells that are not passable: blocked cells in any box in O(1).
class BlockedCount {
 public:
  BlockedCount(const JointMap& map, bool allow_restricted)
      : n_(map.size()), sums_(std::size_t(n_ + 1) * (n_ + 1), 0) {
    for (int i1 = 0; i1 < n_; ++i1) {
      for (int i3 = 0; i3 < n_; ++i3) {
        at(i1 + 1, i3 + 1) = at(i1, i3 + 1) + at(i1 + 1, i3) - at(i1, i3) +
                             (map.passable(i1, i3, allow_restricted) ? 0 : 1);
      }
    }
  }
  std::uint32_t in(const CellBox& b) const {
    return get(b.hi[0], b.hi[1]) - get(b.lo[0], b.hi[1]) - get(b.hi[0], b.lo[1]) +
           get(b.lo[0], b.lo[1]);
  }

 private:
  std::uint32_t& at(int i, int j) { return sums_[std::size_t(i) * (n_ + 1) + j]; }
  std::uint32_t get(int i, int j) const { return sums_[std::size_t(i) * (n_ + 1) + j]; }
  int n_;
  std::vector<std::uint32_t> sums_;
};

}  // namespace

Joints Paving::centre(std::size_t b) const {
  const CellBox& box = boxes_[b];
  const double r = grid_.resolution();
  return {-std::numbers::pi + 0.5 * (box.lo[0] + box.hi[0]) * r,
          -std::numbers::pi + 0.5 * (box.lo[1] + box.hi[1]) * r};
}

Paving Paving::build(const JointMap& map, bool allow_restricted) {
  Paving paving;
  paving.grid_ = map.grid();
  paving.allow_restricted_ = allow_restricted;
  const int n = map.size();
  const BlockedCount blocked(map, allow_restricted);

  std::vector<CellBox> pending{CellBox{{0, 0}, {n, n}}};
  while (!pending.empty()) {
    const CellBox box = pending.back();
    pending.pop_back();
    const std::uint32_t bad = blocked.in(box);
    if (bad == 0) {
      paving.boxes_.push_back(box);
      continue;
    }
    if (box.cells() == 1) continue;
    const int axis = (box.hi[0] - box.lo[0]) >= (box.hi[1] - box.lo[1]) ? 0 : 1;
    const int middle = (box.lo[axis] + box.hi[axis]) / 2;
    CellBox upper = box;
    CellBox lower = box;
    lower.hi[axis] = middle;
    upper.lo[axis] = middle;
    pending.push_back(upper);
    pending.push_back(lower);
  }

  paving.labels_.assign(std::size_t(n) * n, -1);
  for (std::size_t b = 0; b < paving.boxes_.size(); ++b) {
    const CellBox& box = paving.boxes_[b];
    for (int i1 = box.lo[0]; i1 < box.hi[0]; ++i1) {
      std::fill_n(paving.labels_.begin() + std::ptrdiff_t(std::size_t(i1) * n + box.lo[1]),
                  box.hi[1] - box.lo[1], static_cast<std::int32_t>(b));
    }
  }

  // Walk the far side of every box along each axis (q1 = hi, then q3 = hi): runs of one
  // neighbouring box are shared sides; each gives an edge both ways.
  struct Directed {
    std::uint32_t source;
    BoxEdge edge;
  };
  std::vector<Directed> directed;
  const double r = map.grid().resolution();
  const double two_pi = 2.0 * std::numbers::pi;
  for (std::size_t b = 0; b < paving.boxes_.size(); ++b) {
    const CellBox& box = paving.boxes_[b];
    const Joints from = paving.centre(b);
    for (int axis = 0; axis < 2; ++axis) {
      const int other = 1 - axis;
      const int across = box.hi[axis] % n;
      const std::int8_t turn = box.hi[axis] == n ? 1 : 0;
      int start = box.lo[other];
      while (start < box.hi[other]) {
        const auto label_at = [&](int along) {
          return axis == 0 ? paving.box_at(across, along) : paving.box_at(along, across);
        };
        const std::int32_t neighbour = label_at(start);
        int end = start + 1;
        while (end < box.hi[other] && label_at(end) == neighbour) ++end;
        if (neighbour >= 0) {
          Joints portal;
          portal[axis] = -std::numbers::pi + box.hi[axis] * r;
          portal[other] = -std::numbers::pi + 0.5 * (start + end) * r;
          BoxEdge edge;
          edge.target = static_cast<std::uint32_t>(neighbour);
          edge.turn[axis] = turn;
          edge.portal = portal;
          Joints to = paving.centre(std::size_t(neighbour));
          to[axis] += turn * two_pi;
          edge.length = (portal - from).norm() + (to - portal).norm();
          directed.push_back({static_cast<std::uint32_t>(b), edge});
          BoxEdge back = edge;
          back.target = static_cast<std::uint32_t>(b);
          back.turn[axis] = static_cast<std::int8_t>(-turn);
          back.portal[axis] -= turn * two_pi;
          directed.push_back({static_cast<std::uint32_t>(neighbour), back});
        }
        start = end;
      }
    }
  }
  std::stable_sort(directed.begin(), directed.end(),
                   [](const Directed& a, const Directed& b) { return a.source < b.source; });
  paving.offsets_.assign(paving.boxes_.size() + 1, 0);
  paving.edges_.reserve(directed.size());
  for (const Directed& d : directed) {
    ++paving.offsets_[d.source + 1];
    paving.edges_.push_back(d.edge);
  }
  for (std::size_t b = 0; b < paving.boxes_.size(); ++b) {
    paving.offsets_[b + 1] += paving.offsets_[b];
  }
  return paving;
}

}  // namespace fivebar::workspace
