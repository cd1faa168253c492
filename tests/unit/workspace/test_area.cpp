// Cartesian workspace areas: coverage against brute force, and figures within sane ranges.
#include <gtest/gtest.h>

#include <random>

#include "fivebar/workspace/area.hpp"

namespace {

using namespace fivebar::workspace;

struct Figures {
  AreaReport dextar;
  AreaReport rp5ah;
};

/// Areas at the 1 mm step of the CLI (about a second for both robots).
const Figures& figures() {
  static const Figures instance = [] {
    const FiveBar dextar(fivebar::model::dextar());
    const FiveBar rp5ah(fivebar::model::rp5ah());
    return Figures{workspace_area(cartesian_coverage(dextar, JointMap::build(dextar))),
                   workspace_area(cartesian_coverage(rp5ah, JointMap::build(rp5ah)))};
  }();
  return instance;
}

void expect_consistent(const AreaFigures& f) {
  double sum = 0.0;
  double best = 0.0;
  for (const double a : f.per_mode) {
    sum += a;
    best = std::max(best, a);
  }
  EXPECT_GE(sum, f.total);
  EXPECT_GE(f.total, f.single_mode_best);
  EXPECT_DOUBLE_EQ(f.single_mode_best, best);
  EXPECT_DOUBLE_EQ(f.per_mode[static_cast<int>(f.best_mode)], best);
}

TEST(Area, FiguresAreConsistentAndInRange) {
  const Figures& f = figures();
  for (const AreaReport* report : {&f.dextar, &f.rp5ah}) {
    expect_consistent(report->full);
    expect_consistent(report->with_restricted);
    EXPECT_GE(report->with_restricted.total, report->full.total);
  }
  // Thesis 7.3.2: DexTAR 0.292 m^2 with mode changes; ours must be of that order.
  EXPECT_GT(f.dextar.full.total, 0.25);
  EXPECT_LT(f.dextar.full.total, 0.35);
  // Mode changes enlarge DexTAR's workspace well beyond its best single mode.
  EXPECT_GT(f.dextar.full.total, 1.4 * f.dextar.full.single_mode_best);
  EXPECT_EQ(f.dextar.full.best_mode, WorkingMode::MinusPlus);
  // Symmetric robot: "--" and "++" are mirror images.
  EXPECT_NEAR(f.dextar.full.per_mode[0], f.dextar.full.per_mode[3], 2e-4);
  // RP-5AH: elbows out only, smaller than DexTAR.
  EXPECT_LT(f.rp5ah.full.total, f.dextar.full.total);
  EXPECT_DOUBLE_EQ(f.rp5ah.full.total,
                   f.rp5ah.full.per_mode[static_cast<int>(WorkingMode::MinusPlus)]);
  EXPECT_GT(f.rp5ah.full.total, 0.15);
}

TEST(Area, CoverageBitsAgreeWithInverseKinematicsAndTheMap) {
  const FiveBar five_bar(fivebar::model::dextar());
  const JointMap map = JointMap::build(five_bar, {GridSpec{180}, {}, 0, {}});
  CoverageOptions options;
  options.step = 0.01;
  const Coverage coverage = cartesian_coverage(five_bar, map, options);
  std::mt19937_64 random(5);
  std::uniform_int_distribution<int> ix(0, coverage.nx - 1);
  std::uniform_int_distribution<int> iy(0, coverage.ny - 1);
  int reached = 0;
  for (int i = 0; i < 3000; ++i) {
    const int x = ix(random);
    const int y = iy(random);
    const Vec2 c = coverage.point(x, y);
    for (const WorkingMode mode : fivebar::model::kAllWorkingModes) {
      const auto q = five_bar.inverse(c, mode);
      const auto back = q ? five_bar.direct(*q) : std::nullopt;
      const bool valid = back && (*back - c).norm() < 1e-6;
      const auto [i1, i3] = valid ? map.cell_of(*q) : std::array<int, 2>{0, 0};
      const bool free = valid && map.state(i1, i3) == CellState::Free;
      const bool bit = (coverage.free_modes[coverage.index(x, y)] >> static_cast<int>(mode)) & 1u;
      ASSERT_EQ(bit, free) << c.transpose() << " " << fivebar::model::to_string(mode);
      reached += free ? 1 : 0;
    }
  }
  EXPECT_GT(reached, 100);
  options.step = 0.0;
  EXPECT_THROW(cartesian_coverage(five_bar, map, options), std::invalid_argument);
}

}  // namespace
