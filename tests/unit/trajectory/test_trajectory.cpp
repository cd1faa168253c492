#include "fivebar/trajectory/trajectory.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "fivebar/trajectory/straight_line.hpp"

namespace {

using fivebar::trajectory::hermite_position;
using fivebar::trajectory::interpolate;
using fivebar::trajectory::Joints;
using fivebar::trajectory::Method;
using fivebar::trajectory::sample;
using fivebar::trajectory::StraightLine;
using fivebar::trajectory::Trajectory;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Line {
  fivebar::dynamics::DynamicModel model{fivebar::model::dextar()};
  StraightLine motion{Joints(106.378 * kDeg, 73.622 * kDeg),
                      Joints(135.0 * kDeg, 102.0 * kDeg),
                      {52.0, 150.0, 60000.0},
                      StraightLine::Shape::Smoothed};

  Trajectory sampled() const {
    auto result = sample(motion, Method::StraightLineSmooth, 1e-3, model);
    EXPECT_TRUE(result.ok) << result.message;
    return result.trajectory;
  }
};

TEST(Trajectory, SamplesAtThePeriodAndTheEndWithInverseDynamicsEffort) {
  const Line line;
  const Trajectory t = line.sampled();
  EXPECT_EQ(t.method, Method::StraightLineSmooth);
  EXPECT_NEAR(t.duration(), line.motion.duration(), 1e-15);
  EXPECT_NEAR(t.points[1].time, 1e-3, 1e-18);
  for (const auto& p : t.points) {
    const auto expected = line.model.inverse(p.position, p.velocity, p.acceleration).value;
    ASSERT_LT((p.effort - expected).norm(), 1e-12);
  }
  const auto rejected = sample(line.motion, Method::StraightLineSmooth, 0.0, line.model);
  EXPECT_FALSE(rejected.ok);
  EXPECT_FALSE(rejected.message.empty());
  EXPECT_TRUE(rejected.trajectory.points.empty());
}

// Issue 18: a straight line at 1e-4 rad/s was sampled into 8,285,946 points. Beyond the caps of
// limits.hpp (120 s, 120,001 points) a motion is refused before a single sample is made.
TEST(Trajectory, AMotionBeyondTheCapsIsRefusedBeforeItIsSampled) {
  const Line line;
  const auto slower = [&](double velocity) {
    return StraightLine(line.motion.at(0.0).position,
                        line.motion.at(line.motion.duration()).position,
                        {velocity, velocity, 60000.0}, StraightLine::Shape::Trapezoid);
  };
  const StraightLine eight_minutes = slower(1e-3);  // 0.5 rad at 1 mrad/s
  ASSERT_GT(eight_minutes.duration(), 400.0);
  const auto too_long = sample(eight_minutes, Method::StraightLine, 1e-3, line.model);
  EXPECT_FALSE(too_long.ok);
  EXPECT_TRUE(too_long.over_cap);
  EXPECT_NE(too_long.message.find("the motion lasts 50"), std::string::npos) << too_long.message;
  EXPECT_NE(too_long.message.find("above the cap of 120 s (MAX_PLAN_DURATION)"), std::string::npos)
      << too_long.message;
  EXPECT_TRUE(too_long.trajectory.points.empty());

  const StraightLine seventeen_seconds = slower(0.03);
  ASSERT_GT(seventeen_seconds.duration(), 13.0);
  ASSERT_LT(seventeen_seconds.duration(), 120.0);
  const auto too_many = sample(seventeen_seconds, Method::StraightLine, 1e-4, line.model);
  EXPECT_FALSE(too_many.ok);
  EXPECT_TRUE(too_many.over_cap);
  EXPECT_NE(too_many.message.find("points: above the cap of 120001 points (MAX_TRAJECTORY_POINTS)"),
            std::string::npos)
      << too_many.message;
  const auto within = sample(seventeen_seconds, Method::StraightLine, 1e-3, line.model);
  EXPECT_TRUE(within.ok) << within.message;
  EXPECT_FALSE(within.over_cap);
}

TEST(Trajectory, InterpolatesBetweenSamplesCloseToTheMotion) {
  const Line line;
  const Trajectory t = line.sampled();
  std::size_t hint = 0;
  double worst_position = 0.0, worst_velocity = 0.0;
  for (double time = 0.0; time <= t.duration(); time += 0.37e-3) {
    const auto s = interpolate(t, time, hint);
    const auto exact = line.motion.at(time);
    worst_position = std::max(worst_position, (s.position - exact.position).cwiseAbs().maxCoeff());
    worst_velocity = std::max(worst_velocity, (s.velocity - exact.velocity).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_position, 1e-6);  // jerk dt^3 = 6e-5 rad times a small Hermite constant
  EXPECT_LT(worst_velocity, 1e-3);
  // Going back in time with a stale hint, and clamping at both ends.
  EXPECT_EQ(interpolate(t, 0.01, hint).position, t.points[10].position);
  EXPECT_EQ(interpolate(t, -1.0, hint).position, t.points.front().position);
  EXPECT_EQ(interpolate(t, 10.0, hint).position, t.points.back().position);
}

TEST(Trajectory, InterpolationDerivativesMatchFiniteDifferences) {
  const Line line;
  const Trajectory t = line.sampled();
  std::size_t hint = 0;
  constexpr double h = 1e-7;
  for (double time = 0.0123; time < t.duration() - 0.01; time += 0.0417) {
    const auto before = interpolate(t, time - h, hint);
    const auto here = interpolate(t, time, hint);
    const auto after = interpolate(t, time + h, hint);
    const Joints velocity = (after.position - before.position) / (2 * h);
    const Joints acceleration = (after.acceleration - before.acceleration) / (2 * h);
    EXPECT_LT((here.velocity - velocity).cwiseAbs().maxCoeff(), 1e-6) << "t = " << time;
    EXPECT_LT((here.jerk - acceleration).cwiseAbs().maxCoeff(), 1e-3) << "t = " << time;
  }
}

TEST(Trajectory, HermitePositionJoinsTheSamplesWithTheirVelocities) {
  const Line line;
  const Trajectory t = line.sampled();
  const auto& a = t.points[40];
  const auto& b = t.points[41];
  EXPECT_LT((hermite_position(a, b, 0.0) - a.position).norm(), 1e-15);
  EXPECT_LT((hermite_position(a, b, 1.0) - b.position).norm(), 1e-15);
  constexpr double du = 1e-6;
  const double dt = b.time - a.time;
  const Joints start_velocity = (hermite_position(a, b, du) - a.position) / (du * dt);
  EXPECT_LT((start_velocity - a.velocity).cwiseAbs().maxCoeff(), 1e-3);
  std::size_t hint = 0;
  const double u = 0.3;
  EXPECT_LT((hermite_position(a, b, u) - interpolate(t, a.time + u * dt, hint).position).norm(),
            1e-12);
}

}  // namespace
