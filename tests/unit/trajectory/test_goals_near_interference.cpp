// Starts and goals free by the exact kinematics but in a map cell judged blocked at its centre
// (issue 21): the map is a search aid, the motion checker judges the configurations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include "fivebar/trajectory/trajectory_planner.hpp"
#include "trajectory_checks.hpp"

namespace fivebar::trajectory {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;  // [rad]
constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec2 mm(double x, double y) {
  return {x / 1000.0, y / 1000.0};
}

/// Free configurations (restricted band excluded) with a blocked configuration within 0.5 deg,
/// every working mode the robot allows; drawn from a seeded generator.
std::vector<Joints> free_near_blocked(const MotionChecker& checker, std::size_t count,
                                      std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::vector<Joints> found;
  while (found.size() < count) {
    const Joints q(angle(random), angle(random));
    if (checker.verdict(q).state != kinematics::CellState::Free) continue;
    bool near_blocked = false;
    for (int k = 0; k < 16 && !near_blocked; ++k) {
      const double direction = kTwoPi * k / 16.0;
      const Joints beside = q + 0.5 * kDegree * Joints(std::cos(direction), std::sin(direction));
      near_blocked = checker.verdict(beside).state == kinematics::CellState::Blocked;
    }
    if (near_blocked) found.push_back(q);
  }
  return found;
}

/// A start far from the interferences in `mode`: the first point down the y axis from 0.45 m
/// whose configuration in that mode lies in a passable cell and is free.
Joints start_in(const planning::Planner& planner, model::WorkingMode mode) {
  for (double y = 0.45; y > -0.45; y -= 0.005) {
    const auto q = planner.five_bar().inverse(Vec2(0.0, y), mode);
    if (!q || planner.map().cell_at(*q).state != kinematics::CellState::Free) continue;
    if (planner.checker().verdict(*q).state == kinematics::CellState::Free) return *q;
  }
  ADD_FAILURE() << "no free start in mode " << model::to_string(mode);
  return Joints::Zero();
}

/// Equal modulo 2 pi on both joints.
bool same_configuration(const Joints& a, const Joints& b) {
  const Joints d = a - b;
  return std::abs(std::remainder(d[0], kTwoPi)) < 1e-9 &&
         std::abs(std::remainder(d[1], kTwoPi)) < 1e-9;
}

/// A path found: every segment runs through passable cells of the map or is free by the exact
/// verdicts (the segments that join an end to the map's graph).
void expect_path_free(const planning::Planner& planner, const planning::Path& path) {
  ASSERT_EQ(path.status, planning::Status::Ok) << path.message;
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    const Joints& a = path.waypoints[i - 1];
    const Joints& b = path.waypoints[i];
    EXPECT_TRUE(planning::segment_passable(planner.map(), a, b, false) ||
                planner.checker().segment_free(a, b, false))
        << "segment " << i << " of " << path.waypoints.size() - 1;
  }
}

/// The defect as a user met it: `fivebar plan --offline --from 0,330 --to 85,-180 --mm` (table 26,
/// point 2) answered "unreachable", although mode -+ reaches the goal at (12.554, -172.206) deg,
/// free by the exact kinematics in a cell judged blocked at its centre.
TEST(ReachableGoalNearAnInterference, Table26Point2GoalRefused) {
  const TrajectoryPlanner planner(model::dextar(), {});
  const Vec2 goal = mm(85, -180);
  const Joints q = *planner.dynamics().kinematics().inverse(goal, model::WorkingMode::MinusPlus);
  ASSERT_NEAR(q[0] / kDegree, 12.554, 1e-3);
  ASSERT_NEAR(q[1] / kDegree, -172.206, 1e-3);
  ASSERT_EQ(planner.map().cell_at(q).state, kinematics::CellState::Blocked);
  ASSERT_EQ(planner.dynamics().kinematics().interference(q).state, kinematics::CellState::Free);

  PlanQuery query;
  query.start_tool = mm(0, 330);
  query.goal = goal;
  const PlanOutcome outcome = planner.plan(query);
  expect_sound(outcome, planner, goal);
}

/// Thousands of goals and starts free by the exact kinematics and within 0.5 deg of a blocked
/// configuration, every working mode of both robots: each is a goal candidate and a valid start,
/// and the joint-space planner reaches it from a start far away (and back).
class NearInterferencePaths : public ::testing::TestWithParam<model::RobotModel (*)()> {};

TEST_P(NearInterferencePaths, EveryOneIsReachedNoneRefused) {
  const model::RobotModel robot = GetParam()();
  const planning::Planner planner(kinematics::FiveBar(robot), workspace::MapOptions{});
  const std::vector<Joints> configurations = free_near_blocked(planner.checker(), 2000, 21);
  std::set<model::WorkingMode> modes;
  for (std::size_t k = 0; k < configurations.size(); ++k) {
    const Joints& q = configurations[k];
    SCOPED_TRACE(::testing::Message() << "q = (" << q[0] << ", " << q[1] << ") rad");
    const model::WorkingMode mode = *planner.five_bar().working_mode(q);
    modes.insert(mode);
    const Joints start = start_in(planner, mode);
    // To q: goal candidates at q (not refused), one of them joined to the start.
    bool refused = true, reached = false;
    for (const planning::GoalCandidate& goal :
         planner.goal_candidates(*planner.five_bar().direct(q), false)) {
      if (!same_configuration(goal.q, q)) continue;
      refused = false;
      const planning::Path path =
          planner.connect(start, goal.q, false, planning::SearchSpace::Graph, true);
      if (path.status != planning::Status::Ok) continue;
      reached = true;
      EXPECT_EQ(path.waypoints.back(), goal.q);
      expect_path_free(planner, path);
    }
    EXPECT_FALSE(refused);
    EXPECT_TRUE(reached);
    // From q: a valid start, through the whole request (every tenth, the slower call).
    if (k % 10 == 0) {
      const planning::PlanResult from_q =
          planner.plan({q, *planner.five_bar().direct(start), false});
      ASSERT_EQ(from_q.status, planning::Status::Ok) << from_q.message;
      EXPECT_EQ(from_q.candidates[*from_q.best].path.waypoints.front(), q);
      expect_path_free(planner, from_q.candidates[*from_q.best].path);
    }
  }
  // Every mode with a free cell beside a blocked one was drawn.
  const workspace::JointMap& map = planner.map();
  for (int i1 = 0; i1 < map.size(); ++i1) {
    for (int i3 = 0; i3 + 1 < map.size(); ++i3) {
      if (map.state(i1, i3) == kinematics::CellState::Free &&
          map.state(i1, i3 + 1) == kinematics::CellState::Blocked) {
        EXPECT_TRUE(modes.contains(*map.mode(i1, i3))) << model::to_string(*map.mode(i1, i3));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothRobots, NearInterferencePaths,
                         ::testing::Values(&model::dextar, &model::rp5ah));

/// The slow path, fewer points: whole plans (every method, AUTO) to goals near an interference,
/// in the goal's own working mode, each passing the validator.
class NearInterferenceTrajectories : public ::testing::TestWithParam<model::RobotModel (*)()> {};

TEST_P(NearInterferenceTrajectories, EveryOneIsReachedAndValid) {
  const model::RobotModel robot = GetParam()();
  const TrajectoryPlanner planner(robot, {});
  const auto& five_bar = planner.dynamics().kinematics();
  for (const Joints& q : free_near_blocked(planner.paths().checker(), 200, 2026)) {
    PlanQuery query;
    query.start_joints = start_in(planner.paths(), *five_bar.working_mode(q));
    query.goal = *five_bar.direct(q);
    query.goal_mode = five_bar.working_mode(q);
    query.timeout = 60.0;
    const PlanOutcome outcome = planner.plan(query);
    expect_sound(outcome, planner, query.goal);
    EXPECT_EQ(outcome.goal_mode, *query.goal_mode);
  }
}

INSTANTIATE_TEST_SUITE_P(BothRobots, NearInterferenceTrajectories,
                         ::testing::Values(&model::dextar, &model::rp5ah));

}  // namespace
}  // namespace fivebar::trajectory
