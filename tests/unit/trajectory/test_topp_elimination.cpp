#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fivebar/trajectory/topp_elimination.hpp"

namespace fivebar::trajectory {
namespace {

/// Parameters of a grid point's rows that drift along a backward pass: per joint the path
/// slopes (qa, qb), the path torques (ta, tb) and the limits, with now and then a jump, a zero
/// slope, a row repeated within a few ulp or a limit eaten by friction.
class DriftingRows {
 public:
  explicit DriftingRows(std::uint64_t seed) : random_(seed) {
    for (double& value : state_) value = normal_(random_);
  }

  /// The rows of the next grid point, at the start of an interval (offset 0) or at its end.
  void next(double offset, StationRows& rows) {
    for (double& value : state_) {
      value += 0.05 * normal_(random_);
      if (uniform_(random_) < 0.01) value = normal_(random_);
    }
    rows = {};
    for (int j = 0; j < 2; ++j) {
      double qa = state_[4 * j], qb = state_[4 * j + 1];
      const double ta = state_[4 * j + 2], tb = state_[4 * j + 3];
      if (uniform_(random_) < 0.02) qa = 0.0;
      if (uniform_(random_) < 0.02) qb = 0.0;
      const double torque = uniform_(random_) < 0.03 ? -0.1 : 2.0 + j;
      for (const double sign : {1.0, -1.0}) {
        rows.add(sign * (qa + offset * qb), sign * qb, 10.0 + j);
        rows.add(sign * (ta + offset * tb), sign * tb, torque);
        if (uniform_(random_) < 0.05) {
          const double nudge = 1.0 + std::ldexp(std::floor(5.0 * uniform_(random_)) - 2.0, -52);
          rows.add(sign * (ta + offset * tb) * nudge, sign * tb, torque * nudge);
        }
      }
    }
  }

  double uniform() { return uniform_(random_); }

 private:
  std::mt19937_64 random_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::array<double, 8> state_{};
};

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Backward passes over drifting rows: the warm start gives eliminate()'s lo and hi bit for bit,
// and it is taken most of the time (each path is exercised).
TEST(ToppElimination, WarmStartIsBitIdenticalToTheFullElimination) {
  int warm = 0, full = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    DriftingRows drift(seed);
    StationRows start, end;
    drift.next(0.02, end);
    ToppBinding binding;
    double next_lo = 0.0, next_hi = 0.0;
    for (int i = 0; i < 500; ++i) {
      drift.next(0.0, start);
      const double max_x = drift.uniform() < 0.3 ? 2.0 + drift.uniform() : 1e12;
      double lo = 0.0, hi = max_x;
      eliminate(start, end, 0.02, next_lo, next_hi, lo, hi);
      double warm_lo = 0.0, warm_hi = max_x;
      (eliminate_warm(start, end, 0.02, next_lo, next_hi, warm_lo, warm_hi, binding) ? warm
                                                                                     : full)++;
      ASSERT_TRUE(same_bits(lo, warm_lo) && same_bits(hi, warm_hi))
          << "seed " << seed << " interval " << i << ": lo " << lo << " vs " << warm_lo << ", hi "
          << hi << " vs " << warm_hi;
      if (lo <= hi) {
        next_lo = drift.uniform() < 0.05 ? 0.5 * hi : lo;
        next_hi = hi;
      } else {
        next_lo = next_hi = 0.0;
      }
      drift.next(0.02, end);
    }
  }
  EXPECT_GT(warm, 2000);
  EXPECT_GT(full, 2000);
}

// Whatever binding it is handed, the warm start gives eliminate()'s lo and hi bit for bit.
TEST(ToppElimination, AnyBindingGivesTheFullElimination) {
  DriftingRows drift(99);
  int warm = 0;
  for (int set = 0; set < 2000; ++set) {
    StationRows start, end;
    drift.next(0.0, start);
    drift.next(0.02, end);
    const double next_lo = set % 7 == 0 ? 0.3 : 0.0, next_hi = 4.0 * drift.uniform();
    const double max_x = set % 3 == 0 ? 3.0 : 1e12;
    double lo = 0.0, hi = max_x;
    eliminate(start, end, 0.02, next_lo, next_hi, lo, hi);
    std::vector<ToppBinding> bindings{{ToppBinding::Kind::Unknown, 0, 0},
                                      {ToppBinding::Kind::Bounds, 0, 0}};
    for (std::size_t upper = 0; upper < start.uppers + end.uppers + 2; ++upper) {
      for (std::size_t lower = 0; lower < start.lowers + end.lowers + 2; ++lower) {
        bindings.push_back({ToppBinding::Kind::Pair, upper, lower});
      }
    }
    for (ToppBinding binding : bindings) {
      double warm_lo = 0.0, warm_hi = max_x;
      warm += eliminate_warm(start, end, 0.02, next_lo, next_hi, warm_lo, warm_hi, binding);
      ASSERT_TRUE(same_bits(lo, warm_lo) && same_bits(hi, warm_hi))
          << "set " << set << ": lo " << lo << " vs " << warm_lo << ", hi " << hi << " vs "
          << warm_hi;
    }
  }
  EXPECT_GT(warm, 1000);
}

}  // namespace
}  // namespace fivebar::trajectory
