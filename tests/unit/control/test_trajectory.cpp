#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

#include "fivebar/control/trajectory.hpp"
#include "fivebar/trajectory/straight_line.hpp"

namespace {

using fivebar::control::Joints;
using fivebar::control::sample_motion;
using fivebar::control::Trajectory;
using fivebar::trajectory::StraightLine;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Line {
  fivebar::dynamics::DynamicModel model{fivebar::model::dextar()};
  StraightLine motion{Joints(106.378 * kDeg, 73.622 * kDeg),
                      Joints(135.0 * kDeg, 102.0 * kDeg),
                      {52.0, 150.0, 60000.0},
                      StraightLine::Shape::Smoothed};
};

TEST(Trajectory, SamplesAtThePeriodAndTheEndWithInverseDynamicsEffort) {
  const Line line;
  const Trajectory t = sample_motion(line.motion, 1e-3, line.model);
  EXPECT_NEAR(t.duration(), line.motion.duration(), 1e-15);
  EXPECT_NEAR(t.samples[1].t, 1e-3, 1e-18);
  for (const auto& s : t.samples) {
    const auto expected = line.model.inverse(s.q, s.qd, s.qdd).value;
    ASSERT_LT((s.effort - expected).norm(), 1e-12);
  }
  EXPECT_THROW(sample_motion(line.motion, 0.0, line.model), std::invalid_argument);
}

TEST(Trajectory, InterpolatesBetweenSamplesCloseToTheMotion) {
  const Line line;
  const Trajectory t = sample_motion(line.motion, 1e-3, line.model);
  std::size_t hint = 0;
  double worst_position = 0.0, worst_velocity = 0.0;
  for (double time = 0.0; time <= t.duration(); time += 0.37e-3) {
    const auto s = t.at(time, hint);
    const auto exact = line.motion.at(time);
    worst_position = std::max(worst_position, (s.q - exact.position).cwiseAbs().maxCoeff());
    worst_velocity = std::max(worst_velocity, (s.qd - exact.velocity).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_position, 1e-6);  // jerk dt^3 = 6e-5 rad times a small Hermite constant
  EXPECT_LT(worst_velocity, 1e-3);
  // Going back in time with a stale hint, and clamping at both ends.
  EXPECT_EQ(t.at(0.01, hint).q, t.samples[10].q);
  EXPECT_EQ(t.at(-1.0, hint).q, t.samples.front().q);
  EXPECT_EQ(t.at(10.0, hint).q, t.samples.back().q);
}

}  // namespace
