#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "fivebar/trajectory/profile.hpp"
#include "fivebar/trajectory/ramped_timing.hpp"

namespace fivebar::trajectory {
namespace {

constexpr double kLength = 3.0;                                     // [rad]
constexpr double kAcceleration = 500.0;                             // [rad/s^2]
constexpr double kJerk = 60000.0;                                   // [rad/s^3]
const double kBangBang = 2.0 * std::sqrt(kLength / kAcceleration);  // rest to rest [s]

/// Bang-bang from rest to rest over kLength: +A then -A.
RampedTiming bang_bang(double start_width, double width, double end_width) {
  return RampedTiming(ramped_steps({0.0, kBangBang / 2.0, kBangBang},
                                   {kAcceleration, -kAcceleration}, start_width, width, end_width),
                      kLength);
}

/// s of the bang-bang at t, and its integral from 0 to t.
double bang_bang_s(double t) {
  t = std::clamp(t, 0.0, kBangBang);
  const double half = kBangBang / 2.0;
  if (t <= half) return kAcceleration * t * t / 2.0;
  const double r = kBangBang - t;
  return kLength - kAcceleration * r * r / 2.0;
}

TEST(RampedTimingTest, EqualWidthsAreTheMovingAverageOfTheRawMotion) {
  const double w = 2.0 * kAcceleration / kJerk;
  const RampedTiming timing = bang_bang(w, w, w);
  EXPECT_NEAR(timing.duration(), kBangBang + w, 1e-12);
  // (1/w) * integral of the raw s over [t - w, t], by Simpson's rule on 2000 panels.
  for (double t = 0.0; t <= timing.duration(); t += timing.duration() / 37.0) {
    const int panels = 2000;
    const double h = w / panels;
    double sum = 0.0;
    for (int k = 0; k <= panels; ++k) {
      const double weight = k == 0 || k == panels ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
      sum += weight * bang_bang_s(t - w + k * h);
    }
    EXPECT_NEAR(timing.at(t).s, sum * h / 3.0 / w, 1e-9) << t;
  }
  EXPECT_DOUBLE_EQ(timing.at(timing.duration()).s, kLength);
}

TEST(RampedTimingTest, ABangBangRampedAtTheJerkLimitIsTheDoubleSProfile) {
  const double a_over_j = kAcceleration / kJerk;
  const RampedTiming timing = bang_bang(a_over_j, 2.0 * a_over_j, a_over_j);
  // The rest-to-rest double-S of the same length and limits, from its own closed form.
  const DoubleSProfile double_s({1e6, kAcceleration / kLength, kJerk / kLength});
  EXPECT_NEAR(timing.duration(), double_s.duration(), 2e-3 * double_s.duration());
  EXPECT_NEAR(timing.duration(), kBangBang + a_over_j, 1e-12);
  double peak_jerk = 0.0, peak_acceleration = 0.0;
  for (double t = 0.0; t < timing.duration(); t += 1e-5) {
    const PathState state = timing.at(t);
    peak_jerk = std::max(peak_jerk, std::abs(state.sddd));
    peak_acceleration = std::max(peak_acceleration, std::abs(state.sdd));
    EXPECT_GE(state.sd, 0.0) << t;
  }
  // Only the stretch onto the length (s ends short by A w^2 / 16) exceeds the limits.
  EXPECT_LT(peak_jerk, kJerk * 1.005);
  EXPECT_LT(peak_acceleration, kAcceleration * 1.005);
  const PathState end = timing.at(timing.duration());
  EXPECT_DOUBLE_EQ(end.s, kLength);
  EXPECT_EQ(end.sd, 0.0);
}

TEST(RampedTimingTest, DerivativesMatchFiniteDifferencesOnATimedPath) {
  // A TOPP-like profile: sd^2 = x_i at a uniform grid of s, x_0 = x_N = 0, u_i and t_i from it.
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> speed(5.0, 40.0), width(0.0, 0.02);
  const int n = 60;
  const double delta = kLength / n;
  std::vector<double> x(n + 1, 0.0), times(n + 1, 0.0), u(n);
  for (int i = 1; i < n; ++i) x[i] = std::pow(speed(random), 2);
  for (int i = 0; i < n; ++i) {
    u[i] = (x[i + 1] - x[i]) / (2.0 * delta);
    times[i + 1] = times[i] + 2.0 * delta / (std::sqrt(x[i]) + std::sqrt(x[i + 1]));
  }
  for (int trial = 0; trial < 20; ++trial) {
    const RampedTiming timing(ramped_steps(times, u, width(random), width(random), width(random)),
                              kLength);
    const double h = 1e-7;
    for (double t = 2e-4; t < timing.duration() - 2e-4; t += timing.duration() / 53.0) {
      const PathState before = timing.at(t - h), now = timing.at(t), after = timing.at(t + h);
      EXPECT_NEAR((after.s - before.s) / (2.0 * h), now.sd, 1e-5 * (1.0 + std::abs(now.sd)));
      EXPECT_NEAR((after.sd - before.sd) / (2.0 * h), now.sdd, 1e-3 * (1.0 + std::abs(now.sdd)));
      EXPECT_GE(now.s, 0.0);
      EXPECT_LE(now.s, kLength);
    }
    EXPECT_DOUBLE_EQ(timing.at(timing.duration()).s, kLength);
  }
}

TEST(RampedTimingTest, StepsThatDoNotEndAtRestOrNegativeWidthsAreRefused) {
  EXPECT_THROW(RampedTiming({{0.0, 1.0, 0.0}, {1.0, -0.5, 0.0}}, 1.0), std::invalid_argument);
  EXPECT_THROW(RampedTiming({{0.0, 1.0, 0.0}, {0.5, -2.0, 0.0}, {2.0, 1.0, 0.0}}, 1.0),
               std::invalid_argument);  // acceleration back to 0, velocity not
  EXPECT_THROW(bang_bang(-1e-3, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(bang_bang(std::nan(""), 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(ramped_steps({0.0, 1.0}, {}, 0.0, 0.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::trajectory
