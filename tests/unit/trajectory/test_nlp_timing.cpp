#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "fivebar/trajectory/nlp_timing.hpp"

namespace fivebar::trajectory {
namespace {

const JointLimits kLimits = kinematic_limits(model::dextar().planning);

/// n + 1 seeded waypoints, a few tenths of a radian to a radian and a half apart (A*-like steps).
std::vector<Joints> random_waypoints(std::mt19937_64& random, int n) {
  std::uniform_real_distribution<double> step(-1.5, 1.5);
  std::vector<Joints> waypoints{Joints(step(random), step(random))};
  for (int i = 0; i < n; ++i) {
    waypoints.push_back(waypoints.back() + Joints(step(random), step(random)));
  }
  return waypoints;
}

/// Largest |v|/v_max, |a|/a_max, |j|/j_max over dense samples of a motion.
double sampled_limit_ratio(const Motion& motion, const JointLimits& limits) {
  double ratio = 0.0;
  const int samples = 50000;
  for (int i = 0; i <= samples; ++i) {
    const JointState s = motion.at(motion.duration() * i / samples);
    ratio = std::max({ratio, s.velocity.cwiseAbs().cwiseQuotient(limits.velocity).maxCoeff(),
                      s.acceleration.cwiseAbs().cwiseQuotient(limits.acceleration).maxCoeff(),
                      s.jerk.cwiseAbs().cwiseQuotient(limits.jerk).maxCoeff()});
  }
  return ratio;
}

TEST(NlpTiming, UsesTheLimitsWithoutDynamics) {
  EXPECT_EQ(kLimits.velocity, Joints::Constant(52.0));
  EXPECT_EQ(kLimits.acceleration, Joints::Constant(220.0));
  EXPECT_EQ(kLimits.jerk, Joints::Constant(60000.0));
}

TEST(NlpTiming, FeasibleAndNeverSlowerThanEqualSteps) {
  std::mt19937_64 random(21);
  for (int trial = 0; trial < 12; ++trial) {
    const auto waypoints = random_waypoints(random, 3 + trial % 8);
    const TimingResult equal = time_equal_steps(waypoints, kLimits);
    const TimingResult nlp = time_fixed_path(waypoints, kLimits);
    ASSERT_EQ(nlp.status, TimingStatus::Ok) << nlp.message;
    ASSERT_EQ(equal.status, TimingStatus::Ok) << equal.message;
    ASSERT_TRUE(nlp.motion.has_value());
    EXPECT_NEAR(nlp.equal_steps_duration, equal.motion->duration(), 1e-12);
    EXPECT_LE(nlp.motion->duration(), equal.motion->duration() * (1 + 1e-12)) << nlp.message;
    EXPECT_LE(sampled_limit_ratio(*nlp.motion, kLimits), 1.0 + 1e-6) << nlp.message;
    EXPECT_LE(sampled_limit_ratio(*equal.motion, kLimits), 1.0 + 1e-6);
    // Minimum time: some limit is reached exactly.
    EXPECT_NEAR(feasible_time_scale(nlp.motion->peaks(), kLimits), 1.0, 1e-9);
    EXPECT_GT(nlp.iterations, 0);
    // The spline still goes through the path.
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      EXPECT_LT((nlp.motion->at(nlp.motion->waypoint_time(i)).position - waypoints[i]).norm(),
                1e-9);
    }
  }
}

TEST(NlpTiming, NoPerturbedTimingIsFaster) {
  // Brute force around the optimum: perturb the durations, scale them onto the limits (which
  // makes any timing feasible), and none may beat the optimizer by more than its tolerance.
  std::mt19937_64 random(22);
  const auto waypoints = random_waypoints(random, 6);
  const TimingResult nlp = time_fixed_path(waypoints, kLimits);
  ASSERT_EQ(nlp.status, TimingStatus::Ok) << nlp.message;
  const double optimum = nlp.motion->duration();
  std::uniform_real_distribution<double> factor(0.97, 1.03);
  CubicSplineMotion spline = *nlp.motion;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<double> durations = nlp.motion->durations();
    for (double& h : durations) h *= factor(random);
    spline.set_durations(durations);
    const double scaled = spline.duration() * feasible_time_scale(spline.peaks(), kLimits);
    EXPECT_GE(scaled, optimum * (1 - 1e-6)) << "trial " << trial;
  }
}

TEST(NlpTiming, IsReproducible) {
  std::mt19937_64 random(23);
  const auto waypoints = random_waypoints(random, 9);
  for (const NlpAlgorithm algorithm : {NlpAlgorithm::Slsqp, NlpAlgorithm::Cobyla}) {
    NlpOptions options;
    options.algorithm = algorithm;
    const TimingResult first = time_fixed_path(waypoints, kLimits, options);
    const TimingResult second = time_fixed_path(waypoints, kLimits, options);
    ASSERT_EQ(first.status, TimingStatus::Ok);
    EXPECT_EQ(first.motion->durations(), second.motion->durations());
    EXPECT_EQ(first.iterations, second.iterations);
    EXPECT_EQ(first.message, second.message);
  }
}

TEST(NlpTiming, CobylaIsFeasibleToo) {
  std::mt19937_64 random(24);
  NlpOptions options;
  options.algorithm = NlpAlgorithm::Cobyla;
  for (int trial = 0; trial < 4; ++trial) {
    const auto waypoints = random_waypoints(random, 4 + trial);
    const TimingResult cobyla = time_fixed_path(waypoints, kLimits, options);
    ASSERT_EQ(cobyla.status, TimingStatus::Ok) << cobyla.message;
    EXPECT_LE(sampled_limit_ratio(*cobyla.motion, kLimits), 1.0 + 1e-6);
    EXPECT_LE(cobyla.motion->duration(), cobyla.equal_steps_duration * (1 + 1e-12));
  }
}

TEST(NlpTiming, TwoWaypointsGiveTheClosedFormMinimum) {
  // One interval T: peaks 2.25 D/T, 9 D/T^2 and 54 D/T^3 (see the spline tests).
  const Joints start(0.3, -0.2);
  for (const Joints& delta : {Joints(2.0, -1.0), Joints(0.01, 0.002), Joints(40.0, 0.0)}) {
    const TimingResult result = time_fixed_path({start, start + delta}, kLimits);
    ASSERT_EQ(result.status, TimingStatus::Ok) << result.message;
    const double d = delta.cwiseAbs().maxCoeff();
    const double expected =
        std::max({2.25 * d / kLimits.velocity[0], std::sqrt(9.0 * d / kLimits.acceleration[0]),
                  std::cbrt(54.0 * d / kLimits.jerk[0])});
    EXPECT_NEAR(result.motion->duration(), expected, 1e-9 * expected) << delta.transpose();
    EXPECT_NEAR(result.equal_steps_duration, expected, 1e-9 * expected);
  }
}

TEST(NlpTiming, EqualStepsAreEqualAndBinding) {
  std::mt19937_64 random(25);
  const TimingResult result = time_equal_steps(random_waypoints(random, 8), kLimits);
  ASSERT_EQ(result.status, TimingStatus::Ok) << result.message;
  const auto& durations = result.motion->durations();
  for (const double h : durations) EXPECT_NEAR(h, durations.front(), 1e-15);
  EXPECT_NEAR(feasible_time_scale(result.motion->peaks(), kLimits), 1.0, 1e-9);
  EXPECT_NEAR(result.equal_steps_duration, result.motion->duration(), 1e-15);
}

TEST(NlpTiming, RejectsBadRequestsWithClearMessages) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Joints> path{Joints(0, 0), Joints(1, 0.5), Joints(2, 0)};
  const auto expect_invalid = [](const TimingResult& result, const std::string& words) {
    EXPECT_EQ(result.status, TimingStatus::InvalidRequest);
    EXPECT_FALSE(result.motion.has_value());
    EXPECT_NE(result.message.find(words), std::string::npos) << result.message;
  };
  expect_invalid(time_fixed_path({Joints(0, 0)}, kLimits),
                 "at least 2 waypoints are needed, got 1");
  expect_invalid(time_fixed_path({Joints(0, 0), Joints(nan, 0)}, kLimits),
                 "waypoint 1 is not finite");
  expect_invalid(time_equal_steps({Joints(0, 0), Joints(0, nan)}, kLimits),
                 "waypoint 1 is not finite");
  for (const JointLimits& bad :
       {JointLimits{0.0, 220, 6e4}, JointLimits{52, -1, 6e4}, JointLimits{52, 220, nan}}) {
    expect_invalid(time_fixed_path(path, bad), "limits must be positive");
    expect_invalid(time_equal_steps(path, bad), "limits must be positive");
  }
  expect_invalid(time_fixed_path({Joints(1, 1), Joints(1, 1)}, kLimits), "no motion to time");
  NlpOptions options;
  options.max_evaluations = 0;
  expect_invalid(time_fixed_path(path, kLimits, options), "max_evaluations must be positive");
  options = {};
  options.relative_tolerance = -1.0;
  expect_invalid(time_fixed_path(path, kLimits, options), "relative_tolerance must be positive");
  EXPECT_EQ(to_string(TimingStatus::InvalidRequest), "invalid_request");
}

TEST(NlpTiming, AnExhaustedBudgetStillGivesAFeasibleMotion) {
  std::mt19937_64 random(26);
  const auto waypoints = random_waypoints(random, 10);
  NlpOptions options;
  options.max_evaluations = 3;
  const TimingResult result = time_fixed_path(waypoints, kLimits, options);
  ASSERT_EQ(result.status, TimingStatus::Ok) << result.message;
  EXPECT_LE(result.iterations, 3);
  EXPECT_LE(sampled_limit_ratio(*result.motion, kLimits), 1.0 + 1e-6);
  EXPECT_LE(result.motion->duration(), result.equal_steps_duration * (1 + 1e-12));
}

}  // namespace
}  // namespace fivebar::trajectory
