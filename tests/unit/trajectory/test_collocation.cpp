// The independent optimum of `fivebar bench limit` (libs/collocation) on problems
// with a closed-form answer.
#include <gtest/gtest.h>

#include <cmath>

#include "fivebar/collocation/collocation.hpp"
#include "fivebar/trajectory/topp.hpp"

namespace fivebar::collocation {
namespace {

/// DexTAR in "-+" with the tool at (-150, 350) mm, free 0.3 rad along q1 (as in test_topp.cpp).
const Joints kCentre(2.311892, 2.083063);

Problem problem_without_torque(const dynamics::DynamicModel& model) {
  Problem problem;
  problem.model = &model;
  problem.limits = model.robot().planning;
  problem.limits.max_torque = 1e6;  // velocity and acceleration limits alone
  problem.start = kCentre;
  problem.goal = kCentre + Joints(0.3, 0.1);
  return problem;
}

/// Velocities of a slow rest-to-rest guess (half sine) over `duration` at N + 1 times.
std::vector<Eigen::VectorXd> guess(const Eigen::VectorXd& distance, double duration,
                                   int intervals) {
  std::vector<Eigen::VectorXd> velocities;
  for (int k = 0; k <= intervals; ++k) {
    velocities.push_back(distance * (M_PI / (2.0 * duration)) * std::sin(M_PI * k / intervals));
  }
  return velocities;
}

TEST(Collocation, FreePathFindsTheBangBangOfTheLongestJoint) {
  const dynamics::DynamicModel model(model::dextar());
  const Problem problem = problem_without_torque(model);
  const Result result = solve(problem, 20, 0.1, guess(problem.goal - problem.start, 0.1, 20));
  ASSERT_TRUE(result.converged) << result.message;
  // Joint 1 moves 0.3 rad at 500 rad/s^2 without reaching 52 rad/s: T = 2 sqrt(0.3 / 500).
  EXPECT_NEAR(result.duration, 2.0 * std::sqrt(0.3 / 500.0), 1e-6);
  EXPECT_LE(result.violation, 1e-6);
}

TEST(Collocation, FixedPathAgreesWithTheTimeOptimalParameterization) {
  // Two independent solutions of the same problem: time along a bent path (thesis move 1 from
  // "++" to "-+") under velocity, acceleration and torque limits, by reachability analysis and by
  // collocation on 40 intervals of constant s_ddot.
  const dynamics::DynamicModel model(model::dextar());
  const trajectory::JointPath path({Joints(-0.9695, 1.6831), Joints(-0.5737, 1.1599),
                                    Joints(-0.1913, -0.2413), Joints(0.0384, -1.0192),
                                    Joints(0.2359, -1.6750)});
  const trajectory::ToppResult topp =
      trajectory::parameterize(path, model, trajectory::topp_limits(model.robot().planning));
  ASSERT_TRUE(topp.ok());
  Problem problem;
  problem.model = &model;
  problem.limits = model.robot().planning;
  problem.start = path.points().front();
  problem.goal = path.points().back();
  problem.path = &path;
  // From TOPP's s_dot profile slowed down by 20 %: the collocation must come back to it.
  const double slow = 1.2 * topp.duration;
  std::vector<Eigen::VectorXd> profile;
  for (int k = 0; k <= 40; ++k) {
    profile.push_back(
        Eigen::VectorXd::Constant(1, topp.motion->path_state(topp.duration * k / 40).sd / 1.2));
  }
  const Result result = solve(problem, 40, slow, profile);
  ASSERT_TRUE(result.converged) << result.message;
  // Constant s_ddot over each of 40 time steps restricts the motion: a little slower than TOPP.
  EXPECT_GT(result.duration, topp.duration);
  EXPECT_LT(result.duration, 1.01 * topp.duration);
  EXPECT_LT(result.torque_between, 1.01);
}

}  // namespace
}  // namespace fivebar::collocation
