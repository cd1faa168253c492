#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"
#include "trajectory_checks.hpp"

namespace fivebar::trajectory {
namespace {

Vec2 mm(double x, double y) {
  return {x / 1000.0, y / 1000.0};
}

class TrajectoryPlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { planner_ = new TrajectoryPlanner(model::dextar(), {}); }
  static void TearDownTestSuite() { delete planner_; }

  static PlanQuery move(Vec2 from, Vec2 to, std::optional<Method> method) {
    PlanQuery query;
    query.start_tool = from;
    query.goal = to;
    query.method = method;
    return query;
  }

  static TrajectoryPlanner* planner_;
};

TrajectoryPlanner* TrajectoryPlannerTest::planner_ = nullptr;

TEST_F(TrajectoryPlannerTest, ThesisMovesOneAndTwoByStraightLine) {
  for (const auto& [from, to] :
       {std::pair{mm(-20, 40), mm(280, -70)}, std::pair{mm(-150, 225), mm(150, 225)}}) {
    for (const Method method : {Method::StraightLine, Method::StraightLineSmooth}) {
      const PlanOutcome outcome = planner_->plan(move(from, to, method));
      expect_sound(outcome, *planner_, to);
      EXPECT_EQ(outcome.method, method);
      EXPECT_GT(outcome.trajectory.duration(), 0.1);
      EXPECT_LT(outcome.trajectory.duration(), 1.0);
    }
  }
}

TEST_F(TrajectoryPlannerTest, NlpOnThePathPlansMoveThreeWhereNoStraightLineExists) {
  const PlanOutcome outcome = planner_->plan(move(mm(-308, -55), mm(308, -55), Method::NlpFixed));
  expect_sound(outcome, *planner_, mm(308, -55));
  EXPECT_EQ(outcome.method, Method::NlpFixed);
  // Jerk-limited: the sampled acceleration changes by at most j_max per period.
  const auto& points = outcome.trajectory.points;
  for (std::size_t i = 1; i < points.size(); ++i) {
    EXPECT_LE((points[i].acceleration - points[i - 1].acceleration).cwiseAbs().maxCoeff(),
              60000.0 * (points[i].time - points[i - 1].time) * (1.0 + 1e-6));
  }
}

TEST_F(TrajectoryPlannerTest, CartesianCircleInOneMode) {
  // A 150 mm diameter circle that "-+" holds (nlp helper: centre (-0.23, -0.07) m).
  PlanQuery query = circle_query();
  const Vec2 centre(-0.23, -0.07);
  const PlanOutcome outcome = planner_->plan(query);
  ASSERT_EQ(outcome.status, PlanStatus::Ok) << outcome.message;
  EXPECT_EQ(outcome.method, Method::CartesianPath);
  EXPECT_EQ(outcome.start_mode, WorkingMode::MinusPlus);
  for (const auto& p : outcome.trajectory.points) {
    ASSERT_EQ(*planner_->dynamics().kinematics().working_mode(p.position), WorkingMode::MinusPlus);
    const Vec2 tool = *planner_->dynamics().kinematics().direct(p.position);
    EXPECT_NEAR((tool - centre).norm(), 0.075, 0.003);  // within 3 mm of the circle
  }
  // The same circle in "+-" is out of reach.
  query.start_mode = WorkingMode::PlusMinus;
  EXPECT_NE(planner_->plan(query).status, PlanStatus::Ok);
}

TEST_F(TrajectoryPlannerTest, AutoKeepsTheFastestCandidate) {
  const PlanOutcome outcome = planner_->plan(move(mm(-20, 40), mm(280, -70), std::nullopt));
  expect_sound(outcome, *planner_, mm(280, -70));
  for (const auto& candidate : outcome.candidates) {
    if (candidate.valid) {
      EXPECT_GE(candidate.duration, outcome.trajectory.duration() - 1e-12);
    }
  }
  // AUTO is at least as fast as each method alone (the random splines, which it does not run once
  // the time-optimal method found a trajectory, included), and the time-optimal method beats them.
  for (const Method method :
       {Method::StraightLine, Method::StraightLineSmooth, Method::NlpFixed, Method::RandomSplines,
        Method::RandomSplinesFixed, Method::TimeOptimal}) {
    const PlanOutcome alone = planner_->plan(move(mm(-20, 40), mm(280, -70), method));
    ASSERT_EQ(alone.status, PlanStatus::Ok)
        << trajectory::to_string(method) << ": " << alone.message;
    EXPECT_LE(outcome.trajectory.duration(), alone.trajectory.duration() + 1e-12);
  }
  EXPECT_EQ(outcome.method, Method::TimeOptimal);
}

TEST_F(TrajectoryPlannerTest, ReproducibleForTheSameQuery) {
  const PlanQuery query = move(mm(-150, 225), mm(150, 225), std::nullopt);
  const PlanOutcome a = planner_->plan(query);
  const PlanOutcome b = planner_->plan(query);
  ASSERT_EQ(a.status, PlanStatus::Ok);
  EXPECT_EQ(a.trajectory.duration(), b.trajectory.duration());
  EXPECT_EQ(a.goal_mode, b.goal_mode);
}

TEST_F(TrajectoryPlannerTest, StartModeAndGoalModeAreHonoured) {
  PlanQuery query = move(mm(-150, 225), mm(150, 225), Method::StraightLine);
  query.start_mode = WorkingMode::MinusPlus;
  const PlanOutcome any_goal = planner_->plan(query);
  ASSERT_EQ(any_goal.status, PlanStatus::Ok) << any_goal.message;
  EXPECT_EQ(any_goal.start_mode, WorkingMode::MinusPlus);
  // Thesis move 2: the straight line needs a mode change; keeping "-+" has none.
  EXPECT_NE(any_goal.goal_mode, WorkingMode::MinusPlus);
  query.goal_mode = any_goal.goal_mode;
  EXPECT_EQ(planner_->plan(query).trajectory.duration(), any_goal.trajectory.duration());
  query.goal_mode = WorkingMode::MinusPlus;
  EXPECT_EQ(planner_->plan(query).status, PlanStatus::NoPath);
}

TEST_F(TrajectoryPlannerTest, RefusalsCarryTheirStatus) {
  struct Case {
    const char* name;
    PlanStatus expected;
    PlanQuery query;
  };
  PlanQuery nan_goal = move(mm(-150, 225), mm(150, 225), std::nullopt);
  nan_goal.goal.x() = std::nan("");
  PlanQuery no_start = nan_goal;
  no_start.start_tool.reset();
  no_start.goal = mm(150, 225);
  PlanQuery far_goal = move(mm(-150, 225), mm(0, 900), std::nullopt);
  PlanQuery blocked_start;
  blocked_start.start_joints = Joints(M_PI, 0.0);  // disassembled
  blocked_start.goal = mm(150, 225);
  PlanQuery too_fast = move(mm(-150, 225), mm(150, 225), std::nullopt);
  too_fast.limits.max_velocity.setConstant(100.0);  // above the robot's 52 rad/s
  PlanQuery negative = too_fast;
  negative.limits.max_velocity.setConstant(-1.0);
  PlanQuery bad_period = move(mm(-150, 225), mm(150, 225), std::nullopt);
  bad_period.sample_period = 0.0;
  PlanQuery long_path = move(mm(-150, 225), mm(150, 225), std::nullopt);
  long_path.cartesian_path.assign(PlanQuery::kMaxCartesianPoints + 1, mm(0, 300));
  PlanQuery impossible = move(mm(-308, -55), mm(308, -55), Method::StraightLine);
  for (const Case& c : {Case{"nan goal", PlanStatus::InvalidRequest, nan_goal},
                        Case{"no start", PlanStatus::InvalidRequest, no_start},
                        Case{"far goal", PlanStatus::Unreachable, far_goal},
                        Case{"blocked start", PlanStatus::InvalidRequest, blocked_start},
                        Case{"limit above robot", PlanStatus::InvalidRequest, too_fast},
                        Case{"negative limit", PlanStatus::InvalidRequest, negative},
                        Case{"bad period", PlanStatus::InvalidRequest, bad_period},
                        Case{"long path", PlanStatus::InvalidRequest, long_path},
                        Case{"move 3 straight", PlanStatus::NoPath, impossible}}) {
    const PlanOutcome outcome = planner_->plan(c.query);
    EXPECT_EQ(outcome.status, c.expected) << c.name << ": " << outcome.message;
    EXPECT_FALSE(outcome.message.empty()) << c.name;
    EXPECT_TRUE(outcome.trajectory.points.empty()) << c.name;
  }
}

// Issue 18: max_velocity = max_acceleration = 1e-4 and the straight line gave 8,285,946 points
// (8286 s), 583 MB in plannerd. The rest-to-rest bound tells before any method runs.
TEST_F(TrajectoryPlannerTest, APlanOfEightMillionPointsIsRefusedBeforeItIsPlanned) {
  for (const double limit : {1e-4, 1e-3}) {
    PlanQuery query = move(mm(-150, 225), mm(150, 225), Method::StraightLine);
    query.limits.max_velocity.setConstant(limit);
    query.limits.max_acceleration.setConstant(limit);
    const PlanOutcome outcome = planner_->plan(query);
    EXPECT_EQ(outcome.status, PlanStatus::InvalidRequest) << outcome.message;
    EXPECT_NE(outcome.message.find("with these limits the motion lasts at least"),
              std::string::npos)
        << outcome.message;
    EXPECT_NE(outcome.message.find("above the cap of 120 s (MAX_PLAN_DURATION)"), std::string::npos)
        << outcome.message;
    EXPECT_TRUE(outcome.candidates.empty()) << "a method ran";
    EXPECT_TRUE(outcome.trajectory.points.empty());
  }
}

// Issue 21: limits.max_acceleration replaced both acceleration limits unchecked against the
// kinematic one: 500 rad/s^2 (below the robot's dynamic 1000) timed the straight line at 500
// rad/s^2, above the robot's own 240 rad/s^2 without dynamics.
TEST_F(TrajectoryPlannerTest, AnAccelerationOf500TimesTheStraightLineWithinTheRobots240) {
  PlanQuery query = move(mm(-150, 225), mm(150, 225), Method::StraightLine);
  query.limits.max_acceleration.setConstant(500.0);
  const Admission admission = planner_->admit(query);
  ASSERT_TRUE(admission.ok()) << admission.message;
  const model::ConstraintSet& hard = planner_->dynamics().robot().robot;
  EXPECT_EQ(admission.limits.max_acceleration_kinematic,
            Eigen::Vector2d::Constant(hard.max_acceleration_kinematic));
  EXPECT_EQ(admission.limits.max_acceleration_dynamic, Eigen::Vector2d::Constant(500.0));
  const PlanOutcome outcome = planner_->plan(query);  // validated against the limits asked
  ASSERT_EQ(outcome.status, PlanStatus::Ok) << outcome.message;
  double peak = 0.0;  // [rad/s^2]
  for (const TrajectoryPoint& p : outcome.trajectory.points)
    peak = std::max(peak, p.acceleration.cwiseAbs().maxCoeff());
  EXPECT_LE(peak, hard.max_acceleration_kinematic * (1.0 + 1e-9));
}

// Issue 24: limits per joint. Thesis move 2 (both motors near 35 rad/s), time-optimal, with motor 2
// alone held to half of its free peak velocity: motor 2 runs up to its own limit (within 3 %) and
// no faster, motor 1 faster than that, and the validator held each joint to its own limit.
TEST_F(TrajectoryPlannerTest, AVelocityLimitOnMotorTwoOnlyBindsMotorTwoAlone) {
  const auto peak_velocity = [](const Trajectory& trajectory) {
    Eigen::Vector2d peak = Eigen::Vector2d::Zero();  // [rad/s]
    for (const TrajectoryPoint& p : trajectory.points) peak = peak.cwiseMax(p.velocity.cwiseAbs());
    return peak;
  };
  PlanQuery query = move(mm(-150, 225), mm(150, 225), Method::TimeOptimal);
  const PlanOutcome free = planner_->plan(query);
  ASSERT_EQ(free.status, PlanStatus::Ok) << free.message;
  const double limit = 0.5 * peak_velocity(free.trajectory)[1];  // [rad/s]
  query.limits.max_velocity = Eigen::Vector2d(0.0, limit);       // motor 1: the robot's
  const PlanOutcome limited = planner_->plan(query);
  expect_sound(limited, *planner_, mm(150, 225));
  const Eigen::Vector2d peak = peak_velocity(limited.trajectory);
  EXPECT_LE(peak[1], limit * (1.0 + 1e-6));
  EXPECT_GT(peak[1], limit * 0.97);
  EXPECT_GT(peak[0], limit * 1.1);
  std::printf("move 2: motor 2 held to %.3f rad/s: peaks %.3f, %.3f rad/s; %.4f s (free %.4f s)\n",
              limit, peak[0], peak[1], limited.trajectory.duration(), free.trajectory.duration());
  EXPECT_GT(limited.trajectory.duration(), free.trajectory.duration());
  // The same limit on both joints as one value: both held to it.
  query.limits.max_velocity.setConstant(limit);
  const PlanOutcome both = planner_->plan(query);
  ASSERT_EQ(both.status, PlanStatus::Ok) << both.message;
  EXPECT_LE(peak_velocity(both.trajectory).maxCoeff(), limit * (1.0 + 1e-6));
  EXPECT_GE(both.trajectory.duration(), limited.trajectory.duration());
}

// Issue 24: the NLP timing and the random splines timed both joints with the smaller of their two
// limits. On a move of motor 1 by 0.9 rad and motor 2 by 0.1 rad, motor 2 held to 4 rad/s held
// motor 1 to 4 rad/s too: the motion of both held (NLP 0.506 s instead of 0.192 s). Each motor now
// runs to its own limit: each peak within its own, motor 1 well above 4 rad/s, and the motion far
// shorter than with both held.
TEST_F(TrajectoryPlannerTest, NlpTimingAndRandomSplinesHoldEachMotorToItsOwnVelocityLimit) {
  const Joints goal_joints(2.9, 2.2);
  const Vec2 goal = *planner_->dynamics().kinematics().direct(goal_joints);
  constexpr double kLimit = 4.0;  // [rad/s], below motor 1's free peaks, near motor 2's
  for (const Method method : {Method::NlpFixed, Method::RandomSplines}) {
    PlanQuery query;
    query.start_joints = Joints(2.0, 2.1);
    query.goal = goal;
    query.goal_mode = WorkingMode::MinusPlus;
    query.method = method;
    query.limits.max_velocity = Eigen::Vector2d(0.0, kLimit);  // motor 1: the robot's
    const PlanOutcome one = planner_->plan(query);
    expect_sound(one, *planner_, goal);
    query.limits.max_velocity.setConstant(kLimit);
    const PlanOutcome both = planner_->plan(query);
    expect_sound(both, *planner_, goal);
    Eigen::Vector2d peak = Eigen::Vector2d::Zero();  // [rad/s]
    for (const TrajectoryPoint& p : one.trajectory.points)
      peak = peak.cwiseMax(p.velocity.cwiseAbs());
    std::printf(
        "%s, motor 2 held to %.1f rad/s: peaks %.3f, %.3f rad/s, %.4f s; both held %.4f s\n",
        std::string(to_string(method)).c_str(), kLimit, peak[0], peak[1], one.trajectory.duration(),
        both.trajectory.duration());
    EXPECT_LE(peak[1], kLimit * (1.0 + 1e-6)) << to_string(method);
    EXPECT_GT(peak[0], 1.5 * kLimit) << to_string(method) << ": motor 1 held to motor 2's limit";
    EXPECT_LT(one.trajectory.duration(), 0.6 * both.trajectory.duration()) << to_string(method);
  }
}

// Issue 24: a limit per joint is refused naming the joint it is wrong on; one value for both
// joints is named without one.
TEST_F(TrajectoryPlannerTest, ABadLimitOnOneJointIsRefusedNamingThatMotor) {
  const double nan = std::nan("");
  PlanQuery query = move(mm(-150, 225), mm(150, 225), std::nullopt);
  for (const auto& [velocity, message] :
       {std::pair{Eigen::Vector2d(10.0, -1.0), "limits.max_velocity of motor 2 is negative"},
        std::pair{Eigen::Vector2d(nan, 10.0), "limits.max_velocity of motor 1 is not finite"},
        std::pair{Eigen::Vector2d(10.0, 60.0),
                  "limits.max_velocity of motor 2 60 rad/s is above the robot's limit 52 rad/s"},
        std::pair{Eigen::Vector2d(60.0, 60.0),
                  "limits.max_velocity 60 rad/s is above the robot's limit 52 rad/s"}}) {
    query.limits.max_velocity = velocity;
    const Admission admission = planner_->admit(query);
    EXPECT_EQ(admission.status, PlanStatus::InvalidRequest) << message;
    EXPECT_NE(admission.message.find(message), std::string::npos) << admission.message;
  }
}

// Issue 21: method cartesian without a Cartesian path was admitted and every goal candidate told
// "not available": no_path, as if the map had no way to the goal.
TEST_F(TrajectoryPlannerTest, TheCartesianMethodWithoutAPathIsAnInvalidRequest) {
  const PlanOutcome outcome =
      planner_->plan(move(mm(-150, 225), mm(150, 225), Method::CartesianPath));
  EXPECT_EQ(outcome.status, PlanStatus::InvalidRequest) << outcome.message;
  EXPECT_EQ(outcome.message, "method cartesian follows a Cartesian path and none is given");
}

// Issue 21: one admission. plannerd refused a goal out of reach, in an obstacle or without a
// configuration in the mode asked by its own checks, the offline planner by others (or not before
// planning); both now ask admit(), and plan() answers what admit() said, once.
TEST_F(TrajectoryPlannerTest, EveryRefusalIsTheAdmissionsAndPlanAnswersIt) {
  const auto with = [&](auto spoil) {
    PlanQuery query = move(mm(-150, 225), mm(150, 225), std::nullopt);
    spoil(query);
    return query;
  };
  struct Case {
    const char* name;
    PlanQuery query;
    PlanStatus status;
    const char* message;  // part of it
  };
  const double nan = std::nan("");
  const std::vector<Case> cases{
      {"two starts", with([](PlanQuery& q) { q.start_joints = Joints(0, 0); }),
       PlanStatus::InvalidRequest, "give exactly one start"},
      {"nan start", with([&](PlanQuery& q) { q.start_tool->x() = nan; }),
       PlanStatus::InvalidRequest, "the start point is not finite"},
      {"start mode with joints", with([](PlanQuery& q) {
         q.start_tool.reset();
         q.start_joints = Joints(0, 0);
         q.start_mode = WorkingMode::MinusPlus;
       }),
       PlanStatus::InvalidRequest, "a start mode goes with a start point"},
      {"start off range", with([](PlanQuery& q) {
         q.start_tool.reset();
         q.start_joints = Joints(1.30413e137, -1e300);
       }),
       PlanStatus::InvalidRequest, "outside the multi-turn range [-3 pi, 3 pi)"},
      {"blocked start", with([](PlanQuery& q) {
         q.start_tool.reset();
         q.start_joints = Joints(M_PI, 0.0);
       }),
       PlanStatus::InvalidRequest, "is not a valid configuration"},
      {"start out of reach", with([](PlanQuery& q) { q.start_tool = mm(0, 900); }),
       PlanStatus::Unreachable, "no allowed working mode reaches the start point"},
      {"nan goal", with([&](PlanQuery& q) { q.goal.y() = nan; }), PlanStatus::InvalidRequest,
       "the goal is not finite"},
      {"goal out of reach", with([](PlanQuery& q) { q.goal = mm(0, 900); }),
       PlanStatus::Unreachable, "goal (0, 0.9) m is out of reach of the robot"},
      {"nan limit", with([&](PlanQuery& q) { q.limits.max_jerk.setConstant(nan); }),
       PlanStatus::InvalidRequest, "limits.max_jerk is not finite"},
      {"negative limit", with([](PlanQuery& q) { q.limits.max_velocity.setConstant(-1.0); }),
       PlanStatus::InvalidRequest, "limits.max_velocity is negative (-1 rad/s)"},
      {"limit above the robot's",
       with([](PlanQuery& q) { q.limits.max_torque.setConstant(100.0); }),
       PlanStatus::InvalidRequest, "limits.max_torque 100 N m is above the robot's limit 22 N m"},
      {"acceleration above both",
       with([](PlanQuery& q) { q.limits.max_acceleration.setConstant(1001.0); }),
       PlanStatus::InvalidRequest, "limits.max_acceleration 1001 rad/s^2 is above the robot's"},
      {"bad period", with([](PlanQuery& q) { q.sample_period = 1.0; }), PlanStatus::InvalidRequest,
       "sample_period 1 s is outside [1e-4, 0.1] s"},
      {"no timeout", with([](PlanQuery& q) { q.timeout = 0.0; }), PlanStatus::InvalidRequest,
       "the timeout must be positive"},
      {"long path", with([](PlanQuery& q) {
         q.cartesian_path.assign(PlanQuery::kMaxCartesianPoints + 1, Vec2::Zero());
       }),
       PlanStatus::InvalidRequest, "more than 10000"},
      {"nan path point", with([&](PlanQuery& q) {
         q.cartesian_path = {mm(0, 300), Vec2(nan, 0.0)};
       }),
       PlanStatus::InvalidRequest, "a Cartesian path point is not finite"},
      {"path by another method", with([](PlanQuery& q) {
         q.cartesian_path = {mm(-150, 225), mm(0, 300)};
         q.method = Method::StraightLine;
       }),
       PlanStatus::InvalidRequest, "a Cartesian path is followed by its own method"},
      {"eight million points", with([](PlanQuery& q) {
         q.limits.max_velocity.setConstant(1e-4);
         q.limits.max_acceleration.setConstant(1e-4);
       }),
       PlanStatus::InvalidRequest, "with these limits the motion lasts at least"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Admission admission = planner_->admit(c.query);
    EXPECT_EQ(admission.status, c.status) << admission.message;
    EXPECT_NE(admission.message.find(c.message), std::string::npos) << admission.message;
    EXPECT_TRUE(admission.starts.empty());
    const PlanOutcome outcome = planner_->plan(c.query);
    EXPECT_EQ(outcome.status, admission.status);
    EXPECT_EQ(outcome.message, admission.message);
    EXPECT_TRUE(outcome.candidates.empty()) << "a method ran";
  }
}

// The termination is handed down to every method (OMPL's PlannerTerminationCondition): cancelled
// before planning starts, no method times anything and the answer is a timeout.
TEST_F(TrajectoryPlannerTest, APlanCancelledBeforeItStartsTimesOutWithoutATrajectory) {
  const Admission admission = planner_->admit(move(mm(-150, 225), mm(150, 225), std::nullopt));
  ASSERT_TRUE(admission.ok()) << admission.message;
  const std::atomic<bool> cancel{true};
  const Termination termination(Termination::Clock::now() + std::chrono::hours(1), &cancel);
  const PlanOutcome outcome = planner_->plan(admission, termination);
  EXPECT_EQ(outcome.status, PlanStatus::Timeout) << outcome.message;
  EXPECT_TRUE(outcome.trajectory.points.empty());
}

TEST_F(TrajectoryPlannerTest, GoalInsideAnObstacleIsUnreachable) {
  workspace::MapOptions environment;
  workspace::Obstacle post;
  post.name = "post";
  post.shape = workspace::Circle{mm(0, 300), 0.02};
  environment.obstacles.obstacles.push_back(post);
  const TrajectoryPlanner with_post(model::dextar(), environment);
  const PlanOutcome outcome = with_post.plan(move(mm(-150, 225), mm(0, 305), std::nullopt));
  EXPECT_EQ(outcome.status, PlanStatus::Unreachable) << outcome.message;
  EXPECT_NE(outcome.message.find("post"), std::string::npos) << outcome.message;
}

TEST_F(TrajectoryPlannerTest, MoveFourObstaclesBlockEveryStraightLineButNotThePath) {
  workspace::MapOptions environment;
  environment.obstacles =
      workspace::load_obstacles(FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml");
  const TrajectoryPlanner among_obstacles(model::dextar(), environment);
  EXPECT_EQ(among_obstacles.plan(move(mm(-180, 300), mm(180, 300), Method::StraightLine)).status,
            PlanStatus::NoPath);
  const PlanOutcome around =
      among_obstacles.plan(move(mm(-180, 300), mm(180, 300), Method::NlpFixed));
  expect_sound(around, among_obstacles, mm(180, 300));
}

TEST_F(TrajectoryPlannerTest, ReceivedMapPlansLikeALocalOne) {
  const auto& local = planner_->map();
  std::vector<kinematics::CellState> states(local.size() * local.size());
  for (int i1 = 0; i1 < local.size(); ++i1) {
    for (int i3 = 0; i3 < local.size(); ++i3) states[local.index(i1, i3)] = local.state(i1, i3);
  }
  const kinematics::FiveBar five_bar(model::dextar());
  const TrajectoryPlanner received(
      model::dextar(), workspace::JointMap::from_states(five_bar, local.grid(), states), {});
  const PlanQuery query = move(mm(-150, 225), mm(150, 225), std::nullopt);
  EXPECT_EQ(received.plan(query).trajectory.duration(),
            planner_->plan(query).trajectory.duration());
  // A map of another robot is refused.
  EXPECT_THROW(
      workspace::JointMap::from_states(kinematics::FiveBar(model::rp5ah()), local.grid(), states),
      std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::trajectory
