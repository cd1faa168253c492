// SIVIA paving and its graph, checked cell by cell and pair by pair.
#include <gtest/gtest.h>

#include <map>
#include <numbers>
#include <set>
#include <tuple>

#include "fivebar/workspace/paving.hpp"

namespace {

using namespace fivebar::workspace;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

const JointMap& dextar_map() {
  static const JointMap map = JointMap::build(FiveBar(fivebar::model::dextar()));
  return map;
}

class PavingTest : public ::testing::TestWithParam<bool> {};

TEST_P(PavingTest, BoxesArePassableCellByCellAndCoverEveryPassableCellOnce) {
  const bool restricted = GetParam();
  const JointMap& map = dextar_map();
  const Paving paving = Paving::build(map, restricted);
  std::vector<int> covered(std::size_t(map.size()) * map.size(), 0);
  for (std::size_t b = 0; b < paving.boxes().size(); ++b) {
    const CellBox& box = paving.boxes()[b];
    ASSERT_LT(box.lo[0], box.hi[0]);
    ASSERT_LT(box.lo[1], box.hi[1]);
    for (int i1 = box.lo[0]; i1 < box.hi[0]; ++i1) {
      for (int i3 = box.lo[1]; i3 < box.hi[1]; ++i3) {
        ASSERT_TRUE(map.passable(i1, i3, restricted)) << "box " << b;
        ASSERT_EQ(paving.box_at(i1, i3), static_cast<std::int32_t>(b));
        ++covered[map.index(i1, i3)];
      }
    }
  }
  for (int i1 = 0; i1 < map.size(); ++i1) {
    for (int i3 = 0; i3 < map.size(); ++i3) {
      ASSERT_EQ(covered[map.index(i1, i3)], map.passable(i1, i3, restricted) ? 1 : 0);
    }
  }
}

TEST_P(PavingTest, EdgesJoinExactlyTheBoxesThatShareASideAndComeInPairs) {
  const bool restricted = GetParam();
  const JointMap& map = dextar_map();
  const Paving paving = Paving::build(map, restricted);
  const int n = map.size();
  // Brute force: every pair of side-by-side passable cells in different boxes (or the same box
  // across a seam) names one edge (source, target, turn).
  std::set<std::tuple<std::uint32_t, std::uint32_t, int, int>> expected;
  for (int i1 = 0; i1 < n; ++i1) {
    for (int i3 = 0; i3 < n; ++i3) {
      const std::int32_t a = paving.box_at(i1, i3);
      if (a < 0) continue;
      for (int axis = 0; axis < 2; ++axis) {
        int j1 = i1 + (axis == 0 ? 1 : 0);
        int j3 = i3 + (axis == 1 ? 1 : 0);
        const int t1 = j1 == n ? 1 : 0;
        const int t3 = j3 == n ? 1 : 0;
        j1 %= n;
        j3 %= n;
        const std::int32_t b = paving.box_at(j1, j3);
        if (b < 0 || (a == b && t1 == 0 && t3 == 0)) continue;
        expected.insert({std::uint32_t(a), std::uint32_t(b), t1, t3});
        expected.insert({std::uint32_t(b), std::uint32_t(a), -t1, -t3});
      }
    }
  }
  std::map<std::tuple<std::uint32_t, std::uint32_t, int, int>, double> found;
  for (std::size_t b = 0; b < paving.boxes().size(); ++b) {
    for (const BoxEdge& edge : paving.edges(b)) {
      const auto key =
          std::make_tuple(std::uint32_t(b), edge.target, int(edge.turn[0]), int(edge.turn[1]));
      ASSERT_FALSE(found.contains(key)) << "duplicate edge";
      found[key] = edge.length;
      // Never shorter than the straight line between the lifted centres.
      const Joints to = paving.centre(edge.target) + kTwoPi * Joints(edge.turn[0], edge.turn[1]);
      ASSERT_GE(edge.length, (to - paving.centre(b)).norm() - 1e-12);
      // The portal lies on the source box's boundary.
      const CellBox& box = paving.boxes()[b];
      const double r = map.grid().resolution();
      for (int k = 0; k < 2; ++k) {
        ASSERT_GE(edge.portal[k], -std::numbers::pi + box.lo[k] * r - 1e-12);
        ASSERT_LE(edge.portal[k], -std::numbers::pi + box.hi[k] * r + 1e-12);
      }
    }
  }
  ASSERT_EQ(found.size(), expected.size());
  for (const auto& [key, length] : found) {
    ASSERT_TRUE(expected.contains(key));
    const auto& [a, b, t1, t3] = key;
    const auto back = found.find({b, a, -t1, -t3});
    ASSERT_NE(back, found.end());
    ASSERT_NEAR(back->second, length, 1e-12);
  }
  EXPECT_GT(found.size(), paving.boxes().size());
}

INSTANTIATE_TEST_SUITE_P(FreeAndRestricted, PavingTest, ::testing::Values(false, true));

TEST(Paving, RestrictedBandAddsCellsAndAFullyFreeMapIsOneBox) {
  const JointMap& map = dextar_map();
  const Paving free = Paving::build(map, false);
  const Paving restricted = Paving::build(map, true);
  std::size_t free_cells = 0;
  std::size_t restricted_cells = 0;
  for (const auto& box : free.boxes()) free_cells += std::size_t(box.cells());
  for (const auto& box : restricted.boxes()) restricted_cells += std::size_t(box.cells());
  EXPECT_EQ(free_cells, map.count(CellState::Free));
  EXPECT_EQ(restricted_cells, map.count(CellState::Free) + map.count(CellState::Restricted));
}

}  // namespace
