// The joint-space map against FiveBar at every cell sample, periodicity, determinism, grids.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "fivebar/workspace/joint_map.hpp"

namespace {

using namespace fivebar::workspace;
using fivebar::kinematics::CellState;
using fivebar::kinematics::Reason;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

TEST(JointMap, EveryCellIsTheVerdictAtItsSample) {
  for (const auto& robot : {fivebar::model::dextar(), fivebar::model::rp5ah()}) {
    const FiveBar five_bar(robot);
    const JointMap map = JointMap::build(five_bar);
    ASSERT_EQ(map.size(), 360);
    for (int i1 = 0; i1 < map.size(); ++i1) {
      for (int i3 = 0; i3 < map.size(); ++i3) {
        const Joints q = map.centre(i1, i3);
        const auto verdict = five_bar.interference(q);
        const auto mode = five_bar.working_mode(q);
        const Cell cell = map.cell(i1, i3);
        ASSERT_EQ(cell.mode, mode) << i1 << "," << i3;
        if (verdict.state != CellState::Blocked && mode && !robot.allows(*mode)) {
          ASSERT_EQ(cell.state, CellState::Blocked);
          ASSERT_EQ(cell.reason, Reason::ModeNotAllowed);
        } else {
          ASSERT_EQ(cell.state, verdict.state) << robot.name << " " << i1 << "," << i3;
          ASSERT_EQ(cell.reason, verdict.reason);
        }
      }
    }
  }
}

TEST(JointMap, HoldsEveryStateAndReason) {
  const JointMap map = JointMap::build(FiveBar(fivebar::model::dextar()));
  EXPECT_GT(map.count(CellState::Free), 0u);
  EXPECT_GT(map.count(CellState::Restricted), 0u);
  EXPECT_GT(map.count(CellState::Blocked), 0u);
  EXPECT_EQ(
      map.count(CellState::Free) + map.count(CellState::Restricted) + map.count(CellState::Blocked),
      360u * 360u);
  bool seen[7] = {};
  for (int i1 = 0; i1 < 360; ++i1) {
    for (int i3 = 0; i3 < 360; ++i3) seen[static_cast<int>(map.reason(i1, i3))] = true;
  }
  EXPECT_TRUE(seen[static_cast<int>(Reason::Disassembled)]);
  EXPECT_TRUE(seen[static_cast<int>(Reason::DistalAngle)]);
  EXPECT_TRUE(seen[static_cast<int>(Reason::ProximalContact)]);
  EXPECT_TRUE(seen[static_cast<int>(Reason::RestrictedBand)]);
  EXPECT_FALSE(seen[static_cast<int>(Reason::ModeNotAllowed)]);  // DexTAR allows every mode
}

TEST(JointMap, IsPeriodicOverTurns) {
  const JointMap map = JointMap::build(FiveBar(fivebar::model::dextar()));
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (int i = 0; i < 2000; ++i) {
    const Joints q(angle(random), angle(random));
    const auto base = map.cell_of(q);
    for (int k1 = -2; k1 <= 2; ++k1) {
      for (int k3 = -2; k3 <= 2; ++k3) {
        ASSERT_EQ(map.cell_of(q + kTwoPi * Joints(k1, k3)), base);
      }
    }
  }
  // The tile boundaries are cell boundaries: -pi starts cell 0, just below it is cell n - 1.
  EXPECT_EQ(map.cell_of(Joints(-std::numbers::pi, -std::numbers::pi)), (std::array<int, 2>{0, 0}));
  EXPECT_EQ(map.cell_of(Joints(std::numbers::pi - 1e-9, 0.0))[0], 359);
}

TEST(JointMap, SameResultOnOneOrManyThreadsAndProgressReachesOne) {
  const FiveBar five_bar(fivebar::model::dextar());
  MapOptions one;
  one.grid = GridSpec{200};
  one.threads = 1;
  MapOptions many = one;
  many.threads = 3;
  std::vector<double> reported;
  many.progress = [&](double f) { reported.push_back(f); };
  EXPECT_EQ(JointMap::build(five_bar, one).states_string(),
            JointMap::build(five_bar, many).states_string());
  ASSERT_FALSE(reported.empty());
  EXPECT_DOUBLE_EQ(reported.back(), 1.0);
  for (std::size_t i = 1; i < reported.size(); ++i) EXPECT_GE(reported[i], reported[i - 1]);
}

/// Cells (j1, j3) of the search range and one beyond each side where cleared_unwrapped differs
/// from its definition, all nine cells passable_unwrapped; the count of cleared cells per
/// allow_restricted in `cleared`.
std::size_t cleared_mismatches(const JointMap& map, std::array<std::size_t, 2>& cleared) {
  const std::int64_t n = map.size();
  std::size_t mismatches = 0;
  cleared = {0, 0};
  for (std::int64_t j1 = -n - 1; j1 <= 2 * n; ++j1) {
    for (std::int64_t j3 = -n - 1; j3 <= 2 * n; ++j3) {
      for (const bool allow_restricted : {false, true}) {
        bool nine = true;
        for (int d1 = -1; d1 <= 1; ++d1) {
          for (int d3 = -1; d3 <= 1; ++d3) {
            nine = nine && map.passable_unwrapped(j1 + d1, j3 + d3, allow_restricted);
          }
        }
        const bool lookup = map.cleared_unwrapped(j1, j3, allow_restricted);
        if (lookup != nine) ++mismatches;
        if (lookup) ++cleared[allow_restricted];
      }
    }
  }
  return mismatches;
}

TEST(JointMap, ClearedUnwrappedIsItsNineCellsPassableAfterEveryChangeOfTheStates) {
  const FiveBar five_bar(fivebar::model::dextar());
  MapOptions options;
  options.grid = GridSpec{90};
  options.obstacles.obstacles.push_back({"post", Circle{Vec2(0.0, 0.30), 0.03}});
  JointMap map = JointMap::build(five_bar, options);
  std::array<std::size_t, 2> built{}, added{}, received{};
  EXPECT_EQ(cleared_mismatches(map, built), 0u);
  EXPECT_GT(built[0], 0u);
  EXPECT_GT(built[1], built[0]);  // the restricted band clears more cells

  ObstacleSet more;
  more.obstacles.push_back({"wall", Box{Vec2(0.1, 0.2), Vec2(0.05, 0.2), 0.3}});
  map.add_obstacles(five_bar, more);
  EXPECT_EQ(cleared_mismatches(map, added), 0u);
  EXPECT_LT(added[0], built[0]);
  EXPECT_LT(added[1], built[1]);

  std::vector<CellState> states(std::size_t(map.size()) * map.size());
  for (int i1 = 0; i1 < map.size(); ++i1) {
    for (int i3 = 0; i3 < map.size(); ++i3) states[map.index(i1, i3)] = map.state(i1, i3);
  }
  const JointMap from_states = JointMap::from_states(five_bar, map.grid(), states);
  EXPECT_EQ(cleared_mismatches(from_states, received), 0u);
  EXPECT_EQ(received, added);
}

TEST(GridSpec, ResolutionRoundsToADivisorOfATurnAndRejectsNonsense) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  EXPECT_EQ(GridSpec::from_resolution(1.0 * kDeg).cells_per_turn, 360);
  EXPECT_EQ(GridSpec::from_resolution(0.25 * kDeg).cells_per_turn, 1440);
  EXPECT_EQ(GridSpec::from_resolution(0.7 * kDeg).cells_per_turn, 514);
  EXPECT_THROW(GridSpec::from_resolution(0.0), std::invalid_argument);
  EXPECT_THROW(GridSpec::from_resolution(-1.0), std::invalid_argument);
  EXPECT_THROW(GridSpec::from_resolution(std::nan("")), std::invalid_argument);
  EXPECT_THROW(GridSpec::from_resolution(100.0 * kDeg), std::invalid_argument);
  EXPECT_THROW(GridSpec{2}.validate(), std::invalid_argument);
}

TEST(GridSpec, UnwrappedIndicesAndTurns) {
  const GridSpec grid{360};
  EXPECT_EQ(grid.turn(-1), -1);
  EXPECT_EQ(grid.turn(-360), -1);
  EXPECT_EQ(grid.turn(-361), -2);
  EXPECT_EQ(grid.turn(359), 0);
  EXPECT_EQ(grid.turn(360), 1);
  EXPECT_EQ(grid.wrap(-1), 359);
  EXPECT_TRUE(grid.in_search_range(Joints(-3.0 * std::numbers::pi, 3.0 * std::numbers::pi - 1e-9)));
  EXPECT_FALSE(grid.in_search_range(Joints(3.0 * std::numbers::pi, 0.0)));
  EXPECT_FALSE(grid.in_search_range(Joints(-3.0 * std::numbers::pi - 1e-9, 0.0)));
  EXPECT_NEAR(grid.centre(0), -std::numbers::pi + grid.resolution() / 2.0, 1e-15);
}

}  // namespace
