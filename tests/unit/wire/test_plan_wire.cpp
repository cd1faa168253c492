#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/wire/environment.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::wire {
namespace {

// Issue 18 (obstacles per set): envd converts an ObstacleCommand with obstacles_from_wire, which
// refuses more than MAX_OBSTACLES before it converts one (each of these is a circle of radius -1
// m).
TEST(EnvironmentWire, AnObstacleSetOverTheCapIsRefusedBeforeItIsConverted) {
  dds::Sample<fivebar_ObstacleCommand> command;
  dds::resize(command->obstacles, 257);
  for (std::uint32_t i = 0; i < command->obstacles._length; ++i) {
    command->obstacles._buffer[i].shape = fivebar_SHAPE_CIRCLE;
    command->obstacles._buffer[i].radius = -1.0;
  }
  try {
    obstacles_from_wire(command->obstacles, 0.0, false);
    ADD_FAILURE() << "257 obstacles accepted";
  } catch (const workspace::ObstacleError& error) {
    EXPECT_STREQ(error.what(), "257 obstacles: above the cap of 256 obstacles (MAX_OBSTACLES)");
  }
}

TEST(PlanWire, TimeOptimalAndAutoMapBothWays) {
  EXPECT_EQ(method_to_wire(trajectory::Method::TimeOptimal), fivebar_METHOD_TIME_OPTIMAL);
  EXPECT_EQ(method_to_wire(std::nullopt), fivebar_METHOD_AUTO);
  EXPECT_EQ(method_name(fivebar_METHOD_TIME_OPTIMAL), "time-optimal");
  EXPECT_EQ(parse_method_name("time-optimal"), fivebar_METHOD_TIME_OPTIMAL);
  EXPECT_EQ(parse_method_name("auto"), fivebar_METHOD_AUTO);
}

// Issue 24: a request's search reaches the query, thorough when the client leaves it at 0.
TEST(PlanWire, TheSearchIsThoroughUnlessQuickIsAsked) {
  const model::RobotModel robot = model::dextar();
  dds::Sample<fivebar_PlanRequest> request;
  request->goal = {0.15, 0.225};
  EXPECT_EQ(query_from_request(*request, robot).query.search, trajectory::ShapeSearch::Thorough);
  request->search = fivebar_SEARCH_QUICK;
  EXPECT_EQ(query_from_request(*request, robot).query.search, trajectory::ShapeSearch::Quick);
  EXPECT_EQ(search_name(fivebar_SEARCH_QUICK), "quick");
  EXPECT_EQ(parse_search_name("thorough"), fivebar_SEARCH_THOROUGH);
  EXPECT_EQ(parse_search_name("fast"), std::nullopt);
}

// Found by the CI's UndefinedBehaviorSanitizer: a search of 7 was loaded as a PlanSearch, whose
// values are 0 and 1 (undefined behaviour), to be refused. Each enum field's number is refused,
// named, without being loaded as its enum.
TEST(PlanWire, EnumNumbersOutsideTheirTypesAreRefusedWithoutLoadingThem) {
  const model::RobotModel robot = model::dextar();
  const auto refusal = [&](auto fivebar_PlanRequest::*field, std::int32_t number) {
    dds::Sample<fivebar_PlanRequest> request;
    request->goal = {0.15, 0.225};
    std::memcpy(&(*request.*field), &number, sizeof number);  // as a foreign client's bytes decode
    const RequestCheck check = query_from_request(*request, robot);
    EXPECT_EQ(check.status, fivebar_PLAN_INVALID_REQUEST);
    return check.message;
  };
  EXPECT_EQ(refusal(&fivebar_PlanRequest::search, 7), "search 7 is unknown");
  EXPECT_EQ(refusal(&fivebar_PlanRequest::method, 1000), "method 1000 is unknown");
  EXPECT_EQ(refusal(&fivebar_PlanRequest::goal_mode, -1), "goal_mode -1 is unknown");
}

// Found by tests/fuzz/plan_request_cdr: a start this far out overflowed its grid cell index (a
// double to int64 conversion out of range, undefined behaviour) before it was refused.
TEST(PlanWire, StartPositionOf1e137RadIsRefusedWithoutOverflowingItsCellIndex) {
  dds::Sample<fivebar_PlanRequest> request;
  request->start_position[0] = 1.30413e137;
  request->start_position[1] = -1e300;
  request->goal = {0.15, 0.225};
  const model::RobotModel robot = model::dextar();
  const RequestCheck check = query_from_request(*request, robot);
  ASSERT_TRUE(check.ok()) << check.message;  // finite: wire maps it, the admission judges it
  const trajectory::Admission admission =
      trajectory::TrajectoryPlanner(robot, {}).admit(check.query);
  EXPECT_EQ(status_to_wire(admission.status), fivebar_PLAN_INVALID_REQUEST);
  EXPECT_NE(admission.message.find("outside the multi-turn range"), std::string::npos)
      << admission.message;
}

// Issue 24: MotionLimits per joint ([0] motor 1, [1] motor 2) reach the query joint by joint; a
// value that is not finite is refused naming its motor.
TEST(PlanWire, MotionLimitsArePerJointAndANanOneIsRefusedNamingItsMotor) {
  const model::RobotModel robot = model::dextar();
  dds::Sample<fivebar_PlanRequest> request;
  request->goal = {0.280, -0.070};
  request->goal_mode = fivebar_WM_ANY;
  request->limits.max_velocity[1] = 10.0;
  request->limits.max_acceleration[0] = 200.0;
  request->limits.max_jerk[0] = request->limits.max_jerk[1] = 5000.0;
  request->limits.max_torque[1] = 15.0;
  const RequestCheck check = query_from_request(*request, robot);
  ASSERT_TRUE(check.ok()) << check.message;
  EXPECT_EQ(check.query.limits.max_velocity, Eigen::Vector2d(0.0, 10.0));
  EXPECT_EQ(check.query.limits.max_acceleration, Eigen::Vector2d(200.0, 0.0));
  EXPECT_EQ(check.query.limits.max_jerk, Eigen::Vector2d(5000.0, 5000.0));
  EXPECT_EQ(check.query.limits.max_torque, Eigen::Vector2d(0.0, 15.0));
  request->limits.max_torque[1] = std::nan("");
  const RequestCheck refused = query_from_request(*request, robot);
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.message, "limits.max_torque of motor 2 is not finite");
}

// The CLI writes its limits with limits_to_wire: every field and motor reaches the query as given.
TEST(PlanWire, LimitsWrittenByLimitsToWireReadBackFieldByFieldAndMotorByMotor) {
  trajectory::LimitOverrides given;
  given.max_velocity = {1.0, 2.0};
  given.max_acceleration = {3.0, 4.0};
  given.max_jerk = {5.0, 6.0};
  given.max_torque = {7.0, 8.0};
  dds::Sample<fivebar_PlanRequest> request;
  request->goal = {0.280, -0.070};
  request->goal_mode = fivebar_WM_ANY;
  request->limits = limits_to_wire(given);
  EXPECT_EQ(request->limits.max_jerk[1], 6.0);
  const RequestCheck check = query_from_request(*request, model::dextar());
  ASSERT_TRUE(check.ok()) << check.message;
  for (const MotionLimitField& field : kMotionLimitFields) {
    EXPECT_EQ(check.query.limits.*field.overrides, given.*field.overrides) << field.name;
  }
}

TEST(PlanWire, TimeOptimalRequestIsPlannedAndAnswered) {
  // Thesis move 1 from "++" as a request on the wire, planned as fivebar-plannerd plans it.
  const model::RobotModel robot = model::dextar();
  const trajectory::TrajectoryPlanner planner(robot, {});
  dds::Sample<fivebar_PlanRequest> request;
  const auto start =
      planner.dynamics().kinematics().inverse({-0.020, 0.040}, model::WorkingMode::PlusPlus);
  ASSERT_TRUE(start);
  request->start_position[0] = (*start)[0];
  request->start_position[1] = (*start)[1];
  request->goal = {0.280, -0.070};
  request->goal_mode = fivebar_WM_ANY;
  request->method = fivebar_METHOD_TIME_OPTIMAL;
  const RequestCheck check = query_from_request(*request, robot);
  ASSERT_TRUE(check.ok()) << check.message;
  ASSERT_TRUE(check.query.method);
  EXPECT_EQ(*check.query.method, trajectory::Method::TimeOptimal);
  const trajectory::PlanOutcome outcome = planner.plan(check.query);
  ASSERT_EQ(outcome.status, trajectory::PlanStatus::Ok) << outcome.message;
  dds::Sample<fivebar_PlanResponse> response;
  outcome_to_response(outcome, *response);
  EXPECT_EQ(response->status, fivebar_PLAN_OK);
  EXPECT_EQ(response->method, fivebar_METHOD_TIME_OPTIMAL);
  EXPECT_EQ(response->duration, outcome.trajectory.duration());
  const auto points = points_from_response(*response);
  ASSERT_EQ(points.size(), outcome.trajectory.points.size());
  EXPECT_EQ(points.back().position, outcome.trajectory.points.back().position);
  // AUTO on the wire answers with the method that won.
  request->method = fivebar_METHOD_AUTO;
  const RequestCheck automatic = query_from_request(*request, robot);
  ASSERT_TRUE(automatic.ok());
  EXPECT_FALSE(automatic.query.method);
  outcome_to_response(planner.plan(automatic.query), *response);
  EXPECT_EQ(response->method, fivebar_METHOD_TIME_OPTIMAL);
}

}  // namespace
}  // namespace fivebar::wire
