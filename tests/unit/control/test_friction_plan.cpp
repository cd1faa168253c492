// Time-optimal motions planned with the friction of the motors (issue 24): the supervisor counts
// the friction it compensates in the torque limits, as the drives feel it.
#include <gtest/gtest.h>

#include <cstdio>

#include "control_support.hpp"
#include "fivebar/trajectory/topp.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;
using fivebar::trajectory::JointPath;

namespace {

/// The mismatch test's plant friction (Table26), here known to the controller.
fivebar::dynamics::Friction plant_friction() {
  fivebar::dynamics::Friction friction;
  friction.viscous = Vec2(0.05, 0.05);
  friction.coulomb = Vec2(0.3, 0.3);
  return friction;
}

/// Thesis move 1 along the path the time-optimal planner finds (tests/unit/trajectory), timed
/// at the robot's limits with `friction` in the path dynamics, sampled at the loop period.
Trajectory move_one(const DynamicModel& model, const fivebar::dynamics::Friction& friction) {
  const JointPath path({Joints(-0.9695, 1.6831), Joints(-0.5737, 1.1599), Joints(-0.1913, -0.2413),
                        Joints(0.0384, -1.0192), Joints(0.2359, -1.6750)});
  fivebar::trajectory::ToppOptions options;
  options.friction = friction;
  const auto timed = fivebar::trajectory::parameterize(
      path, model, fivebar::trajectory::topp_limits(model.robot().robot), options);
  EXPECT_TRUE(timed.ok()) << timed.message;
  const auto sampled = fivebar::trajectory::sample(
      *timed.motion, fivebar::trajectory::Method::TimeOptimal, kPeriod, model);
  EXPECT_TRUE(sampled.ok) << sampled.message;
  return sampled.trajectory;
}

TEST(FrictionPlan, AMotionPlannedWithoutFrictionExceedsTheTorqueLimitOnceFrictionCounts) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions compensating;
  compensating.friction = plant_friction();
  const PlantOptions plant_options;
  const Supervisor supervisor(model, compensating, SupervisorConfig{}, encoders_of(plant_options));
  const Trajectory trajectory = move_one(model, {});
  PreparedTrajectory prepared;
  const CheckResult checked =
      supervisor.prepare(trajectory, trajectory.points.front().position, false, prepared);
  EXPECT_EQ(checked.reason, Violation::Torque) << checked.message();
}

TEST(FrictionPlan, AMotionPlannedWithFrictionIsAcceptedAndTrackedOnTheSimulatedRobot) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions compensating;
  compensating.friction = plant_friction();
  PlantOptions plant_options;
  plant_options.friction = plant_friction();
  const Trajectory trajectory = move_one(model, plant_friction());
  Plant plant(fivebar::model::dextar(), plant_options, trajectory.points.front().position);
  Supervisor supervisor(model, compensating, SupervisorConfig{}, encoders_of(plant_options));
  run(plant, supervisor, kPeriod);
  PreparedTrajectory prepared;
  const CheckResult checked =
      supervisor.prepare(trajectory, supervisor.position(), false, prepared);
  ASSERT_TRUE(checked.ok()) << checked.message();
  ASSERT_TRUE(supervisor.execute(prepared, plant.time()).ok());
  const auto result = run(plant, supervisor, trajectory.duration() + 0.1);
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_EQ(result.last.fault, Fault::None);
  std::printf("move 1 with friction: %.4f s, max tracking error %.4f %.4f deg\n",
              trajectory.duration(), result.max_error[0] / kDeg, result.max_error[1] / kDeg);
  EXPECT_LT(result.max_error.maxCoeff(), 0.7 * kDeg);  // the thesis figure (Table26 tests)
}

}  // namespace
