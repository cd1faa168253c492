// The torque interval in T of a time-scaled path (thesis table 6), against brute force over T.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fivebar/dynamics/time_scaling.hpp"

namespace fivebar::dynamics {
namespace {

using Eigen::Vector2d;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

TEST(TorqueTimeInterval, WithoutGravityTheLowerBoundIsTheRootOfTheLargestH) {
  const TimeInterval interval = torque_time_interval(Vector2d(4.0, -9.0), Vector2d::Zero());
  EXPECT_TRUE(interval.feasible);
  EXPECT_DOUBLE_EQ(interval.lower, 3.0);
  EXPECT_EQ(interval.upper, kInfinity);
  const TimeInterval at_rest = torque_time_interval(Vector2d::Zero(), Vector2d::Zero());
  EXPECT_TRUE(at_rest.feasible);
  EXPECT_EQ(at_rest.lower, 0.0);
}

TEST(TorqueTimeInterval, GravityCanBoundTheDurationOrForbidEveryDuration) {
  // Joint 1: H = 1, Gbar = -1.5, so 0.5 <= 1/T^2 <= 2.5; joint 2 at rest with no load.
  const TimeInterval bounded = torque_time_interval(Vector2d(1.0, 0.0), Vector2d(-1.5, 0.0));
  EXPECT_TRUE(bounded.feasible);
  EXPECT_DOUBLE_EQ(bounded.lower, 1.0 / std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(bounded.upper, std::sqrt(2.0));
  // H = -1, Gbar = 0.5: -1.5 <= -1/T^2 <= 0.5.
  const TimeInterval pulled = torque_time_interval(Vector2d(-1.0, 0.0), Vector2d(0.5, 0.0));
  EXPECT_DOUBLE_EQ(pulled.lower, 1.0 / std::sqrt(1.5));
  EXPECT_EQ(pulled.upper, kInfinity);
  // |Gbar| > 1 exceeds the limit however slowly the path is run.
  EXPECT_FALSE(torque_time_interval(Vector2d(1.0, 0.0), Vector2d(2.0, 0.0)).feasible);
  EXPECT_FALSE(torque_time_interval(Vector2d(0.0, 0.0), Vector2d(0.0, -1.2)).feasible);
  EXPECT_FALSE(torque_time_interval(Vector2d(NAN, 0.0), Vector2d::Zero()).feasible);
  // Two samples whose intervals do not overlap.
  const TimeInterval slow{2.0, 3.0, true};
  const TimeInterval fast{0.5, 1.0, true};
  EXPECT_FALSE(slow.intersect(fast).feasible);
  const TimeInterval both = slow.intersect(TimeInterval{2.5, kInfinity, true});
  EXPECT_TRUE(both.feasible);
  EXPECT_EQ(both.lower, 2.5);
  EXPECT_EQ(both.upper, 3.0);
}

TEST(TorqueTimeInterval, AgreesWithBruteForceOverDurations) {
  std::mt19937_64 random(31);
  std::normal_distribution<double> h(0.0, 1.0);
  std::uniform_real_distribution<double> gravity(-1.6, 1.6);
  std::uniform_real_distribution<double> log_duration(-3.0, 2.0);
  for (int n = 0; n < 2000; ++n) {
    const Vector2d hs(h(random), h(random));
    const Vector2d gs(gravity(random), gravity(random));
    const TimeInterval interval = torque_time_interval(hs, gs);
    for (int k = 0; k < 50; ++k) {
      const double t = std::exp(log_duration(random));
      const Vector2d psi = hs / (t * t) + gs;
      const double margin = 1.0 - psi.cwiseAbs().maxCoeff();
      if (std::abs(margin) < 1e-9) continue;  // on a boundary
      const bool inside = interval.feasible && interval.lower <= t && t <= interval.upper;
      EXPECT_EQ(inside, margin > 0.0)
          << "H = " << hs.transpose() << " G = " << gs.transpose() << " T = " << t;
    }
  }
}

}  // namespace
}  // namespace fivebar::dynamics
