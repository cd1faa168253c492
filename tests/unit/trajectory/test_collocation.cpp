// The independent optimum of `fivebar bench limit` (libs/collocation) on problems
// with a closed-form answer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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

/// Thesis move 1 from "++" to "-+" along the path the time-optimal planner finds [rad].
trajectory::JointPath move_one_path() {
  return trajectory::JointPath({Joints(-0.9695, 1.6831), Joints(-0.5737, 1.1599),
                                Joints(-0.1913, -0.2413), Joints(0.0384, -1.0192),
                                Joints(0.2359, -1.6750)});
}

/// The collocation on `intervals` along `path` with the model's limits and friction, started from
/// `topp`'s s_dot profile slowed down by 20 %: it must come back to it.
Result collocation_on_topp_path(const dynamics::DynamicModel& model,
                                const trajectory::JointPath& path,
                                const trajectory::ToppResult& topp, int intervals) {
  Problem problem;
  problem.model = &model;
  problem.limits = model.robot().planning;
  problem.start = path.points().front();
  problem.goal = path.points().back();
  problem.path = &path;
  const double slow = 1.2 * topp.duration;
  std::vector<Eigen::VectorXd> profile;
  for (int k = 0; k <= intervals; ++k) {
    profile.push_back(Eigen::VectorXd::Constant(
        1, topp.motion->path_state(topp.duration * k / intervals).sd / 1.2));
  }
  return solve(problem, intervals, slow, profile);
}

/// TOPP along `path` with the model's friction in the torque limits.
trajectory::ToppResult topp_on(const dynamics::DynamicModel& model,
                               const trajectory::JointPath& path) {
  trajectory::ToppOptions options;
  options.friction = model.friction();
  return trajectory::parameterize(path, model, trajectory::topp_limits(model.robot().planning),
                                  options);
}

TEST(Collocation, FixedPathAgreesWithTheTimeOptimalParameterization) {
  // Two independent solutions of the same problem: time along a bent path under velocity,
  // acceleration and torque limits, by reachability analysis and by collocation on 40 intervals
  // of constant s_ddot.
  const dynamics::DynamicModel model(model::dextar());
  const trajectory::JointPath path = move_one_path();
  const trajectory::ToppResult topp = topp_on(model, path);
  ASSERT_TRUE(topp.ok());
  const Result result = collocation_on_topp_path(model, path, topp, 40);
  ASSERT_TRUE(result.converged) << result.message;
  // Constant s_ddot over each of 40 time steps restricts the motion: a little slower than TOPP.
  EXPECT_GT(result.duration, topp.duration);
  EXPECT_LT(result.duration, 1.01 * topp.duration);
  EXPECT_LT(result.torque_between, 1.01);
}

// Issue 24: the path dynamics have the motors' viscous and Coulomb friction, as the execd plant
// has them. Checked against an independent method on a robot with strong friction (Coulomb a
// tenth of the torque limit): the collocation with the same friction in its torque rows agrees
// with TOPP's friction-aware parameterization on the same path, and so does what the friction
// costs against the rigid robot (about 3 %).
TEST(Collocation, FixedPathWithFrictionAgreesWithTheTimeOptimalParameterization) {
  model::RobotModel robot = model::dextar();
  robot.friction.viscous = {0.1, 0.1};  // N m s/rad
  robot.friction.coulomb = {2.0, 2.0};  // N m, of 20
  const dynamics::DynamicModel model(robot), rigid(model::dextar());
  const trajectory::JointPath path = move_one_path();
  const trajectory::ToppResult topp = topp_on(model, path), topp_rigid = topp_on(rigid, path);
  ASSERT_TRUE(topp.ok() && topp_rigid.ok()) << topp.message;
  // 80 intervals: closer to TOPP's 1000 than 40, and the friction's cost stands out of the gap.
  const Result result = collocation_on_topp_path(model, path, topp, 80);
  const Result result_rigid = collocation_on_topp_path(rigid, path, topp_rigid, 80);
  ASSERT_TRUE(result.converged) << result.message;
  ASSERT_TRUE(result_rigid.converged) << result_rigid.message;
  std::printf("with friction: TOPP %.6f s, collocation %.6f s; rigid: %.6f and %.6f s\n",
              topp.duration, result.duration, topp_rigid.duration, result_rigid.duration);
  EXPECT_GT(result.duration, topp.duration);
  EXPECT_LT(result.duration, 1.01 * topp.duration);
  EXPECT_LT(result.torque_between, 1.01);
  const double topp_cost = topp.duration / topp_rigid.duration;
  const double collocation_cost = result.duration / result_rigid.duration;
  EXPECT_GT(topp_cost, 1.02);
  EXPECT_NEAR(collocation_cost, topp_cost, 0.005);
}

}  // namespace
}  // namespace fivebar::collocation
