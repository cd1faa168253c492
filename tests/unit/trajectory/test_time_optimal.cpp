#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "fivebar/trajectory/time_optimal.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"
#include "trajectory_checks.hpp"

namespace fivebar::trajectory {
namespace {

Vec2 mm(double x, double y) {
  return {x / 1000.0, y / 1000.0};
}

PlanQuery query_for(Vec2 from, Vec2 to, std::optional<Method> method) {
  PlanQuery query;
  query.start_tool = from;
  query.goal = to;
  query.method = method;
  return query;
}

/// The shared soundness check (trajectory_checks.hpp) and the method that produced it.
void expect_time_optimal(const PlanOutcome& outcome, const TrajectoryPlanner& planner,
                         const Vec2& goal) {
  expect_sound(outcome, planner, goal);
  EXPECT_EQ(outcome.trajectory.method, Method::TimeOptimal);
}

/// Thesis moves 1 and 2 (DESIGN.md §4).
const Vec2 kMoveOneStart = mm(-20, 40), kMoveOneGoal = mm(280, -70);
const Vec2 kMoveTwoStart = mm(-150, 225), kMoveTwoGoal = mm(150, 225);

class TimeOptimalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { free_space_ = new TrajectoryPlanner(model::dextar(), {}); }
  static void TearDownTestSuite() { delete free_space_; }

  static TrajectoryPlanner* free_space_;
};

TrajectoryPlanner* TimeOptimalTest::free_space_ = nullptr;

TEST_F(TimeOptimalTest, AutoReturnsTheTimeOptimalTrajectory) {
  const PlanOutcome automatic =
      free_space_->plan(query_for(kMoveTwoStart, kMoveTwoGoal, std::nullopt));
  const PlanOutcome alone =
      free_space_->plan(query_for(kMoveTwoStart, kMoveTwoGoal, Method::TimeOptimal));
  expect_time_optimal(automatic, *free_space_, kMoveTwoGoal);
  EXPECT_EQ(automatic.method, Method::TimeOptimal);
  EXPECT_EQ(automatic.trajectory.duration(), alone.trajectory.duration());
}

TEST_F(TimeOptimalTest, GoalModeIsHonoured) {
  for (const WorkingMode mode : {WorkingMode::MinusPlus, WorkingMode::PlusPlus}) {
    PlanQuery query = query_for(kMoveTwoStart, kMoveTwoGoal, Method::TimeOptimal);
    query.goal_mode = mode;
    const PlanOutcome outcome = free_space_->plan(query);
    expect_time_optimal(outcome, *free_space_, kMoveTwoGoal);
    EXPECT_EQ(outcome.goal_mode, mode);
    EXPECT_EQ(*free_space_->dynamics().kinematics().working_mode(
                  outcome.trajectory.points.back().position),
              mode);
  }
}

/// Time-optimal from `from` to `to` without and with the robot's jerk limit; the bounded one
/// valid with every sample within the jerk limit. Returns bounded / unbounded duration.
double jerk_cost(const TrajectoryPlanner& planner, PlanQuery query, const Vec2& goal) {
  query.method = Method::TimeOptimal;
  const PlanOutcome free = planner.plan(query);
  query.limits.max_jerk.setConstant(planner.dynamics().robot().planning.max_jerk);
  const PlanOutcome bounded = planner.plan(query);
  expect_time_optimal(free, planner, goal);
  expect_time_optimal(bounded, planner, goal);
  ValidationOptions options;
  options.limits = planner.dynamics().robot().planning;
  options.restricted = planner.dynamics().robot().restricted;
  options.check_jerk = true;
  const ValidationReport report = validate_trajectory(bounded.trajectory, planner.dynamics(),
                                                      planner.paths().checker(), options);
  EXPECT_TRUE(report.ok()) << report.message;
  return bounded.trajectory.duration() / free.trajectory.duration();
}

// The time-optimal motion was smoothed by a moving average of twice the peak acceleration over
// the jerk limit (16.7 ms on DexTAR) and slowed until the curvature's jerk fitted: thesis move 1
// took 12.8 % longer with the limit, move 2 14.3 %, move 3 31 %. Ramps centred on the steps of
// the acceleration cost only what the ends from and to rest need (a / j, 8.3 ms at 500 rad/s^2).
TEST_F(TimeOptimalTest, AJerkLimitCostsTheRampsFromAndToRestNotAWholeMovingAverage) {
  const double move_one =
      jerk_cost(*free_space_, query_for(kMoveOneStart, kMoveOneGoal, {}), kMoveOneGoal);
  const double move_two =
      jerk_cost(*free_space_, query_for(kMoveTwoStart, kMoveTwoGoal, {}), kMoveTwoGoal);
  const double move_three =
      jerk_cost(*free_space_, query_for(mm(-308, -55), mm(308, -55), {}), mm(308, -55));
  EXPECT_GT(move_one, 1.0);
  EXPECT_LT(move_one, 1.08);
  EXPECT_LT(move_two, 1.08);
  EXPECT_LT(move_three, 1.15);
  std::printf("jerk-limited / unbounded: move 1 %.3f, move 2 %.3f, move 3 %.3f\n", move_one,
              move_two, move_three);
}

// The jerk-limited search timed its trial shapes with the ramps from and to rest only, not the
// jerk of their own bending at speed (q''' s_dot^3): on this random move (bench jerk, seed 2026,
// move 51) it kept a shape whose last piece made 9 times the jerk limit at 30 rad/s, and the
// slow-down around it made the motion 28 % longer than the unbounded one (the ramps from and to
// rest are 5.6 %). The bending now bounds the path speed in every TOPP run with a jerk limit.
TEST_F(TimeOptimalTest, TheJerkLimitedSearchTimesTheJerkOfItsShapesOwnBending) {
  const Joints start(-0.6829851780287175, 0.64291092815162809);
  const Vec2 goal =
      *free_space_->dynamics().kinematics().direct(Joints(-1.0390880419131003, 2.9029382738237217));
  PlanQuery query;
  query.start_joints = start;
  query.goal = goal;
  query.seed = 1;
  const double cost = jerk_cost(*free_space_, query, goal);
  std::printf("jerk-limited / unbounded: %.4f\n", cost);
  EXPECT_LT(cost, 1.10);
}

TEST_F(TimeOptimalTest, StartInTheRestrictedBandUsesTheRestrictedLimits) {
  // Distal angle 150 deg, inside the restricted band (145, 162]: every path starts in it.
  const auto& kinematics = free_space_->dynamics().kinematics();
  std::optional<Joints> start;
  for (double y = 0.05; y < 0.2 && !start; y += 0.002) {
    const auto q = kinematics.inverse(Vec2(0.0, y), WorkingMode::MinusPlus);
    if (q && free_space_->map().cell_at(*q).state == kinematics::CellState::Restricted) start = q;
  }
  ASSERT_TRUE(start);
  PlanQuery query;
  query.start_joints = *start;
  query.goal = mm(0, 300);
  query.method = Method::TimeOptimal;
  const PlanOutcome outcome = free_space_->plan(query);
  expect_time_optimal(outcome, *free_space_, query.goal);
  EXPECT_TRUE(outcome.validation.enters_restricted);
  EXPECT_LE(outcome.validation.peak_torque_ratio, 1.0 + 1e-6);
  for (const auto& p : outcome.trajectory.points) {
    EXPECT_LE(p.effort.cwiseAbs().maxCoeff(),
              free_space_->dynamics().robot().restricted.max_torque * (1 + 1e-6));
  }
}

TEST_F(TimeOptimalTest, SearchRefusalsCarryTheirStatus) {
  const auto& planner = *free_space_;
  const auto limits = planner.dynamics().robot().planning;
  const std::vector<Joints> starts{
      planner.dynamics().kinematics().inverse(mm(-150, 225), WorkingMode::MinusMinus).value()};
  const auto goals = planner.paths().goal_candidates(mm(150, 225), false);
  const Termination budget = Termination::after(10.0);
  TimeOptimalOptions bad;
  bad.results = 0;
  EXPECT_EQ(plan_time_optimal(planner.dynamics(), planner.paths(), starts, goals, limits, false,
                              budget, bad)
                .status,
            TimeOptimalStatus::Invalid);
  EXPECT_EQ(plan_time_optimal(planner.dynamics(), planner.paths(), {Joints(std::nan(""), 0.0)},
                              goals, limits, false, budget)
                .status,
            TimeOptimalStatus::Invalid);
  const TimeOptimalResult none =
      plan_time_optimal(planner.dynamics(), planner.paths(), starts, {}, limits, false, budget);
  EXPECT_EQ(none.status, TimeOptimalStatus::NoPath);
  EXPECT_FALSE(none.message.empty());
  const TimeOptimalResult found =
      plan_time_optimal(planner.dynamics(), planner.paths(), starts, goals, limits, false, budget);
  ASSERT_EQ(found.status, TimeOptimalStatus::Ok);
  EXPECT_GT(found.pruned, 0);  // the lower bound spares most of the 9 turn offsets per mode
  for (std::size_t i = 1; i < found.ranked.size(); ++i) {
    EXPECT_LE(found.ranked[i - 1].timing.duration, found.ranked[i].timing.duration);
  }
}

TEST_F(TimeOptimalTest, ACandidateRefusedByTheValidatorGetsTheNextOneFinished) {
  // Thesis move 3 has many start/goal pairs: the fallbacks are finished only when asked for.
  const auto& planner = *free_space_;
  const auto& kinematics = planner.dynamics().kinematics();
  std::vector<Joints> starts;
  for (const auto& solution : kinematics.inverse_all(mm(-308, -55))) {
    if (solution.valid && planner.paths().checker().verdict(solution.q).passable(false)) {
      starts.push_back(solution.q);
    }
  }
  const auto goals = planner.paths().goal_candidates(mm(308, -55), false);
  const auto limits = planner.dynamics().robot().planning;
  const Termination budget = Termination::after(10.0);
  const TimeOptimalResult all =
      plan_time_optimal(planner.dynamics(), planner.paths(), starts, goals, limits, false, budget);
  ASSERT_EQ(all.status, TimeOptimalStatus::Ok);
  ASSERT_GE(all.ranked.size(), 2u);
  std::vector<double> handed;
  const auto take = [&](bool refuse_first) {
    handed.clear();
    return plan_time_optimal(planner.dynamics(), planner.paths(), starts, goals, limits, false,
                             budget, {}, [&](const TimeOptimalCandidate& candidate) {
                               handed.push_back(candidate.timing.duration);
                               return !(refuse_first && handed.size() == 1);
                             });
  };
  const TimeOptimalResult first = take(false);
  ASSERT_EQ(first.status, TimeOptimalStatus::Ok);
  EXPECT_LT(first.evaluations, all.evaluations);  // the fallbacks were not timed
  ASSERT_FALSE(handed.empty());
  EXPECT_EQ(handed.front(), all.ranked.front().timing.duration);
  const TimeOptimalResult second = take(true);
  ASSERT_GE(handed.size(), 2u);
  EXPECT_EQ(handed[0], all.ranked[0].timing.duration);
  EXPECT_EQ(handed[1], all.ranked[1].timing.duration);
  EXPECT_EQ(second.ranked.size(), handed.size());
}

/// A uniformly drawn configuration, free in its cell of `planner`'s map and at itself
/// (interference, allowed working mode).
Joints free_configuration(const TrajectoryPlanner& planner, std::mt19937_64& random) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (;;) {
    const Joints q(angle(random), angle(random));
    if (planner.map().cell_at(q).state == kinematics::CellState::Free &&
        planner.paths().checker().verdict(q).state == kinematics::CellState::Free) {
      return q;
    }
  }
}

/// Seeded random moves between free configurations: every time-optimal trajectory valid, none
/// slower than the straight line in joint space where that is feasible. Prints what it found.
void random_moves(const model::RobotModel& robot, int count, std::uint64_t seed) {
  const TrajectoryPlanner planner(robot, {});
  const auto& kinematics = planner.dynamics().kinematics();
  std::mt19937_64 random(seed);
  int valid = 0, straight = 0, slower = 0;
  double gain = 0.0, least_gain = 1.0;
  for (int i = 0; i < count; ++i) {
    const Joints from = free_configuration(planner, random);
    PlanQuery query;
    if (i % 2 == 0) {
      query.start_joints = from;
    } else {
      query.start_tool = *kinematics.direct(from);
    }
    query.goal = *kinematics.direct(free_configuration(planner, random));
    query.method = Method::TimeOptimal;
    const PlanOutcome best = planner.plan(query);
    SCOPED_TRACE(robot.name + " move " + std::to_string(i));
    expect_time_optimal(best, planner, query.goal);
    if (best.status == PlanStatus::Ok && !::testing::Test::HasFailure()) ++valid;
    query.method = Method::StraightLine;
    const PlanOutcome line = planner.plan(query);
    if (line.status != PlanStatus::Ok || best.status != PlanStatus::Ok) continue;
    ++straight;
    EXPECT_LE(best.trajectory.duration(), line.trajectory.duration());
    slower += best.trajectory.duration() > line.trajectory.duration();
    const double g = 1.0 - best.trajectory.duration() / line.trajectory.duration();
    gain += g;
    least_gain = std::min(least_gain, g);
  }
  EXPECT_GT(straight, count / 2);
  std::printf(
      "%s, seed %llu: %d moves, %d valid; straight line feasible on %d, time-optimal slower "
      "on %d, faster by %.1f %% on average, %.1f %% at least\n",
      robot.name.c_str(), static_cast<unsigned long long>(seed), count, valid, straight, slower,
      100.0 * gain / std::max(straight, 1), 100.0 * least_gain);
}

/// The fastest duration of plan_time_optimal on the free configurations `from` to the tool point
/// of `to` [s], and its TOPP runs; 0 s when it found nothing.
std::pair<double, int> fastest(const TrajectoryPlanner& planner, const Joints& from,
                               const Joints& to, const TimeOptimalOptions& options) {
  const Vec2 goal = *planner.dynamics().kinematics().direct(to);
  const TimeOptimalResult found = plan_time_optimal(
      planner.dynamics(), planner.paths(), {from}, planner.paths().goal_candidates(goal, false),
      planner.dynamics().robot().planning, false, Termination::after(60.0), options);
  if (found.status != TimeOptimalStatus::Ok) return {0.0, found.evaluations};
  return {found.ranked.front().timing.duration, found.evaluations};
}

/// Seeded random moves of DexTAR in free space and among the obstacles of thesis move 4: the
/// search as configured (later levels only for seeds within level_margin of the best) against
/// every level for every seed optimized (level_margin infinity): the same fastest duration
/// within 0.5 % (the optimizer's noise) on every move and within 0.05 % on average, never more
/// TOPP runs. Prints what it found.
TEST(TimeOptimalBranchAndBound, LosesNoOptimumOfAnExhaustiveSearchOnSeededRandomMoves) {
  workspace::MapOptions with_obstacles;
  with_obstacles.obstacles =
      workspace::load_obstacles(FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml");
  const TrajectoryPlanner free_space(model::dextar(), {});
  const TrajectoryPlanner among_obstacles(model::dextar(), with_obstacles);
  TimeOptimalOptions exhaustive;
  exhaustive.level_margin = std::numeric_limits<double>::infinity();
  std::mt19937_64 random(2426);
  int moves = 0, pruned_evaluations = 0, exhaustive_evaluations = 0;
  double ratio_sum = 0.0, worst = 0.0;
  for (const TrajectoryPlanner* planner : {&free_space, &among_obstacles}) {
    for (int i = 0; i < 20; ++i) {
      const Joints from = free_configuration(*planner, random);
      const Joints to = free_configuration(*planner, random);
      const auto [pruned, pruned_runs] = fastest(*planner, from, to, {});
      const auto [best, exhaustive_runs] = fastest(*planner, from, to, exhaustive);
      SCOPED_TRACE("move " + std::to_string(moves));
      ASSERT_EQ(pruned > 0.0, best > 0.0);
      EXPECT_LE(pruned_runs, exhaustive_runs);
      if (best == 0.0) continue;
      EXPECT_LE(pruned, best * 1.005);
      ++moves;
      ratio_sum += pruned / best;
      worst = std::max(worst, pruned / best);
      pruned_evaluations += pruned_runs;
      exhaustive_evaluations += exhaustive_runs;
    }
  }
  ASSERT_GT(moves, 30);
  EXPECT_LE(ratio_sum / moves, 1.0005);
  std::printf(
      "branch and bound on %d moves: duration / exhaustive %.5f on average, %.5f at most; TOPP "
      "runs %d against %d\n",
      moves, ratio_sum / moves, worst, pruned_evaluations, exhaustive_evaluations);
}

/// Issue 24: the quick search (a jog's) gives the shapes their first level only. On seeded random
/// moves of DexTAR and 10 mm steps from their starts, every quick plan is sound and reproducible,
/// never asks for more TOPP runs than the thorough one and for under half of them in all, and its
/// motions are at most 5 % longer, 0.5 % on average. Prints what it found.
TEST(TimeOptimalQuickSearch, TakesUnderHalfTheToppRunsOfTheThoroughOneOnRandomMovesAndSteps) {
  const TrajectoryPlanner planner(model::dextar(), {});
  std::mt19937_64 random(2427);
  std::uniform_real_distribution<double> direction(-M_PI, M_PI);
  int moves = 0, quick_runs = 0, thorough_runs = 0;
  double ratio_sum = 0.0, worst = 0.0;
  for (int i = 0; i < 24; ++i) {
    PlanQuery query;
    query.start_joints = free_configuration(planner, random);
    const Vec2 start = *planner.dynamics().kinematics().direct(*query.start_joints);
    const double step = direction(random);
    query.goal = i % 2 == 0
                     ? *planner.dynamics().kinematics().direct(free_configuration(planner, random))
                     : start + 0.010 * Vec2(std::cos(step), std::sin(step));
    const PlanOutcome thorough = planner.plan(query);
    query.search = ShapeSearch::Quick;
    const PlanOutcome quick = planner.plan(query);
    SCOPED_TRACE("move " + std::to_string(i));
    ASSERT_EQ(quick.status, thorough.status) << quick.message;
    if (quick.status != PlanStatus::Ok) continue;
    expect_sound(quick, planner, query.goal);
    EXPECT_EQ(planner.plan(query).trajectory.duration(), quick.trajectory.duration());
    EXPECT_LE(quick.topp_runs, thorough.topp_runs);
    const double ratio = quick.trajectory.duration() / thorough.trajectory.duration();
    EXPECT_LE(ratio, 1.05);
    ++moves;
    ratio_sum += ratio;
    worst = std::max(worst, ratio);
    quick_runs += quick.topp_runs;
    thorough_runs += thorough.topp_runs;
  }
  ASSERT_GT(moves, 16);
  EXPECT_LT(2 * quick_runs, thorough_runs);
  EXPECT_LE(ratio_sum / moves, 1.005);
  std::printf(
      "quick search on %d moves: duration / thorough %.5f on average, %.5f at most; TOPP runs %d "
      "against %d\n",
      moves, ratio_sum / moves, worst, quick_runs, thorough_runs);
}

// 1000 moves in all, in four tests that ctest can run side by side.
TEST(TimeOptimalRandomMoves, DexTarA) {
  random_moves(model::dextar(), 250, 2024);
}
TEST(TimeOptimalRandomMoves, DexTarB) {
  random_moves(model::dextar(), 250, 2026);
}
TEST(TimeOptimalRandomMoves, Rp5ahA) {
  random_moves(model::rp5ah(), 250, 2025);
}
TEST(TimeOptimalRandomMoves, Rp5ahB) {
  random_moves(model::rp5ah(), 250, 2027);
}

}  // namespace
}  // namespace fivebar::trajectory
