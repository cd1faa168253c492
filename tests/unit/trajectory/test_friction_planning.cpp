// The planners of a robot whose description gives its motors' friction (issue 24): the torque
// limits hold for the rigid bodies' torque plus the friction the drives overcome.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "fivebar/trajectory/trajectory_planner.hpp"
#include "trajectory_checks.hpp"

namespace fivebar::trajectory {
namespace {

/// DexTAR with the friction of the control tests' plant (Table26).
model::RobotModel dextar_with_friction() {
  model::RobotModel robot = model::dextar();
  robot.friction.viscous = {0.05, 0.05};
  robot.friction.coulomb = {0.3, 0.3};
  return robot;
}

/// The largest |tau + friction(qd)| / max_torque over the samples, tau by DexTAR's own model and
/// the friction computed here from the coefficients, independently of the planners.
double peak_torque_ratio_with_friction(const Trajectory& trajectory) {
  const dynamics::DynamicModel rigid(model::dextar());
  const model::RobotModel robot = dextar_with_friction();
  double peak = 0.0;
  for (const TrajectoryPoint& p : trajectory.points) {
    const auto tau = rigid.inverse(p.position, p.velocity, p.acceleration);
    EXPECT_TRUE(tau.ok());
    for (int j = 0; j < 2; ++j) {
      const double friction = robot.friction.viscous[j] * p.velocity[j] +
                              robot.friction.coulomb[j] * std::tanh(p.velocity[j] / 0.01);
      peak = std::max(peak, std::abs(tau.value[j] + friction) / robot.planning.max_torque);
    }
  }
  return peak;
}

class FrictionPlanningTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rigid_ = std::make_unique<TrajectoryPlanner>(model::dextar(), workspace::MapOptions{});
    // The same map: friction changes no configuration.
    with_friction_ = std::make_unique<TrajectoryPlanner>(dextar_with_friction(), rigid_->map(),
                                                         workspace::ObstacleSet{});
  }
  static void TearDownTestSuite() {
    with_friction_.reset();
    rigid_.reset();
  }

  /// Thesis move 1, (-20, 40) to (280, -70) mm.
  static PlanQuery move_one(std::optional<Method> method) {
    PlanQuery query;
    query.start_tool = Vec2(-0.020, 0.040);
    query.goal = Vec2(0.280, -0.070);
    query.method = method;
    return query;
  }

  inline static std::unique_ptr<TrajectoryPlanner> rigid_;
  inline static std::unique_ptr<TrajectoryPlanner> with_friction_;
};

TEST_F(FrictionPlanningTest, TheDynamicModelCarriesTheRobotsFriction) {
  EXPECT_EQ(with_friction_->dynamics().friction().viscous, Vec2(0.05, 0.05));
  EXPECT_EQ(with_friction_->dynamics().friction().coulomb, Vec2(0.3, 0.3));
  EXPECT_EQ(rigid_->dynamics().friction().coulomb, Vec2::Zero());
}

TEST_F(FrictionPlanningTest, EveryMethodOnTorqueLimitsHoldsThemWithTheRobotsFriction) {
  for (const std::optional<Method> method :
       {std::optional<Method>{}, std::optional{Method::TimeOptimal},
        std::optional{Method::RandomSplines}}) {
    const std::string name = method ? std::string(to_string(*method)) : "auto";
    const PlanOutcome rigid = rigid_->plan(move_one(method));
    const PlanOutcome with = with_friction_->plan(move_one(method));
    expect_sound(with, *with_friction_, Vec2(0.280, -0.070));
    ASSERT_EQ(rigid.status, PlanStatus::Ok) << name << ": " << rigid.message;
    // Every sample within the limit for the model's torque plus the friction, which takes a share
    // of the torque: the motion is no faster than without friction.
    EXPECT_LE(peak_torque_ratio_with_friction(with.trajectory), 1.0 + 1e-6) << name;
    EXPECT_GE(with.trajectory.duration(), rigid.trajectory.duration()) << name;
    std::printf("%s: %.6f s without friction, %.6f s with it\n", name.c_str(),
                rigid.trajectory.duration(), with.trajectory.duration());
  }
}

TEST_F(FrictionPlanningTest, TheTimeOptimalMotionPlannedWithoutFrictionBreaksTheLimitWithIt) {
  // The time-optimal move 1 is torque-limited: planned without friction, its drives would need
  // more than the limit to overcome the friction as well, so with friction it takes longer (the
  // random splines' move 1 is not torque-limited).
  for (const std::optional<Method> method :
       {std::optional<Method>{}, std::optional{Method::TimeOptimal}}) {
    const PlanOutcome rigid = rigid_->plan(move_one(method));
    const PlanOutcome with = with_friction_->plan(move_one(method));
    ASSERT_EQ(rigid.status, PlanStatus::Ok) << rigid.message;
    ASSERT_EQ(with.status, PlanStatus::Ok) << with.message;
    EXPECT_GT(peak_torque_ratio_with_friction(rigid.trajectory), 1.0 + 1e-3);
    EXPECT_GT(with.trajectory.duration(), rigid.trajectory.duration());
    EXPECT_EQ(with.method, Method::TimeOptimal);
  }
}

TEST_F(FrictionPlanningTest, TheCartesianPathHoldsTheTorqueLimitWithTheRobotsFriction) {
  // The thesis's 150 mm circle in "-+" (CartesianCircleInOneMode), timed by TOPP-RA.
  const PlanOutcome rigid = rigid_->plan(circle_query());
  const PlanOutcome with = with_friction_->plan(circle_query());
  ASSERT_EQ(rigid.status, PlanStatus::Ok) << rigid.message;
  ASSERT_EQ(with.status, PlanStatus::Ok) << with.message;
  EXPECT_EQ(with.method, Method::CartesianPath);
  EXPECT_LE(peak_torque_ratio_with_friction(with.trajectory), 1.0 + 1e-6);
  // Torque-limited: planned without friction, the drives would need more than the limit. (The
  // durations are not compared: the jerk ramps' local slow-downs are not monotone in the limits.)
  EXPECT_GT(peak_torque_ratio_with_friction(rigid.trajectory), 1.0 + 1e-3);
  std::printf("circle: %.6f s without friction (peak with it %.4f of the limit), %.6f s with it\n",
              rigid.trajectory.duration(), peak_torque_ratio_with_friction(rigid.trajectory),
              with.trajectory.duration());
}

TEST_F(FrictionPlanningTest, TheValidatorOfARobotWithFrictionRefusesAMotionPlannedWithoutIt) {
  const PlanOutcome rigid = rigid_->plan(move_one(Method::TimeOptimal));
  ASSERT_EQ(rigid.status, PlanStatus::Ok) << rigid.message;
  ValidationOptions options;
  options.limits = model::dextar().planning;
  options.restricted = model::dextar().restricted;
  options.allow_restricted = rigid.validation.enters_restricted;
  options.start = rigid.trajectory.points.front().position;
  // The same samples: the stored effort is the rigid bodies' torque on both robots.
  EXPECT_TRUE(
      validate_trajectory(rigid.trajectory, rigid_->dynamics(), rigid_->paths().checker(), options)
          .ok());
  const ValidationReport report = validate_trajectory(rigid.trajectory, with_friction_->dynamics(),
                                                      with_friction_->paths().checker(), options);
  EXPECT_EQ(report.where.reason, Violation::Torque) << report.message;
  EXPECT_GT(report.where.value, report.where.limit);
}

}  // namespace
}  // namespace fivebar::trajectory
