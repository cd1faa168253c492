// Every thesis method (issue 4) on the thesis moves 1-5 and on seeded random moves of both robots.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/nlp_timing.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"
#include "trajectory_checks.hpp"

namespace fivebar::trajectory {
namespace {

Vec2 mm(double x, double y) {
  return {x / 1000.0, y / 1000.0};
}

constexpr Method kThesisMethods[] = {Method::StraightLine, Method::StraightLineSmooth,
                                     Method::NlpFixed, Method::RandomSplines,
                                     Method::RandomSplinesFixed};

bool is_straight(Method method) {
  return method == Method::StraightLine || method == Method::StraightLineSmooth;
}

PlanQuery move_query(Vec2 from, Vec2 to, Method method, std::uint64_t seed) {
  PlanQuery query;
  query.start_tool = from;
  query.goal = to;
  query.method = method;
  query.seed = seed;
  return query;
}

/// Thesis move 5: the 150 mm circle around (-230, -70) mm, 48 segments, in "-+" from (-155, -70).
PlanQuery circle_query() {
  PlanQuery query;
  query.cartesian_path = circle_points(mm(-230, -70), 0.075, 48);
  query.start_tool = query.cartesian_path.front();
  query.start_mode = WorkingMode::MinusPlus;
  return query;
}

using cli::kThesisMoves;
using cli::ThesisMove;

class ThesisMethodsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    free_space_ = new TrajectoryPlanner(model::dextar(), {});
    workspace::MapOptions with_obstacles;
    with_obstacles.obstacles =
        workspace::load_obstacles(FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml");
    among_obstacles_ = new TrajectoryPlanner(model::dextar(), with_obstacles);
  }
  static void TearDownTestSuite() {
    delete free_space_;
    delete among_obstacles_;
  }
  static TrajectoryPlanner* free_space_;
  static TrajectoryPlanner* among_obstacles_;
};

TrajectoryPlanner* ThesisMethodsTest::free_space_ = nullptr;
TrajectoryPlanner* ThesisMethodsTest::among_obstacles_ = nullptr;

TEST_F(ThesisMethodsTest, EveryMethodOnMovesOneToFourIsValidAndReproducible) {
  for (std::size_t index = 0; index < kThesisMoves.size(); ++index) {
    const ThesisMove& move = kThesisMoves[index];
    const TrajectoryPlanner& planner = move.obstacles ? *among_obstacles_ : *free_space_;
    for (const Method method : kThesisMethods) {
      SCOPED_TRACE("move " + std::to_string(index + 1) + " " + std::string(to_string(method)));
      const PlanOutcome first = planner.plan(move_query(move.start(), move.goal(), method, 7));
      if (is_straight(method) && move.straight_line_impossible()) {
        EXPECT_EQ(first.status, PlanStatus::NoPath) << first.message;
        continue;
      }
      expect_sound(first, planner, move.goal());
      EXPECT_EQ(first.method, method);
      const PlanOutcome again = planner.plan(move_query(move.start(), move.goal(), method, 7));
      ASSERT_EQ(again.status, PlanStatus::Ok);
      EXPECT_EQ(again.trajectory.duration(), first.trajectory.duration());
      EXPECT_EQ(again.trajectory.points.size(), first.trajectory.points.size());
    }
  }
}

TEST_F(ThesisMethodsTest, TimeOptimalIsNoSlowerThanAnyThesisMethodOnMovesOneToFour) {
  // Issue 5. Durations, deterministic for the seed; planning times go to `fivebar bench topp`.
  for (std::size_t index = 0; index < kThesisMoves.size(); ++index) {
    const ThesisMove& move = kThesisMoves[index];
    const TrajectoryPlanner& planner = move.obstacles ? *among_obstacles_ : *free_space_;
    SCOPED_TRACE("move " + std::to_string(index + 1));
    const PlanOutcome best =
        planner.plan(move_query(move.start(), move.goal(), Method::TimeOptimal, 7));
    expect_sound(best, planner, move.goal());
    EXPECT_EQ(best.method, Method::TimeOptimal);
    int compared = 0;
    for (const Method method : kThesisMethods) {
      const PlanOutcome other = planner.plan(move_query(move.start(), move.goal(), method, 7));
      if (other.status != PlanStatus::Ok) continue;
      ++compared;
      EXPECT_LE(best.trajectory.duration(), other.trajectory.duration()) << to_string(method);
    }
    EXPECT_GE(compared, 3);
  }
}

TEST_F(ThesisMethodsTest, AutoIsNoSlowerOnMovesOneToFourThanBeforeTheSearchWasPruned) {
  // Issue 24: AUTO's durations on main before the time-optimal search skipped levels and checked
  // its trial shapes on a screen of samples [s]; the same or shorter within 0.1 %.
  constexpr double kBefore[] = {0.164174, 0.152852, 0.150948, 0.201756};
  for (std::size_t index = 0; index < kThesisMoves.size(); ++index) {
    const ThesisMove& move = kThesisMoves[index];
    const TrajectoryPlanner& planner = move.obstacles ? *among_obstacles_ : *free_space_;
    SCOPED_TRACE("move " + std::to_string(index + 1));
    const PlanOutcome automatic = planner.plan(move.query(std::nullopt));
    expect_sound(automatic, planner, move.goal());
    EXPECT_LE(automatic.trajectory.duration(), kBefore[index] * 1.001);
  }
}

// Issue 24: AUTO with the quick search (a jog's) on moves 1-4: sound and reproducible, under half
// the TOPP runs of the thorough search, motions at most 3 % longer.
TEST_F(ThesisMethodsTest,
       TheQuickSearchTakesUnderHalfTheToppRunsOnMovesOneToFourWithinThreePercent) {
  for (std::size_t index = 0; index < kThesisMoves.size(); ++index) {
    const ThesisMove& move = kThesisMoves[index];
    const TrajectoryPlanner& planner = move.obstacles ? *among_obstacles_ : *free_space_;
    SCOPED_TRACE("move " + std::to_string(index + 1));
    PlanQuery query = move.query(std::nullopt);
    const PlanOutcome thorough = planner.plan(query);
    query.search = ShapeSearch::Quick;
    const PlanOutcome quick = planner.plan(query);
    expect_sound(quick, planner, move.goal());
    EXPECT_EQ(planner.plan(query).trajectory.duration(), quick.trajectory.duration());
    EXPECT_GT(quick.topp_runs, 0);
    EXPECT_LT(2 * quick.topp_runs, thorough.topp_runs);
    EXPECT_LE(quick.trajectory.duration(), 1.03 * thorough.trajectory.duration());
  }
}

TEST_F(ThesisMethodsTest, MoveFiveFollowsTheCircleAndEveryOtherMethodRefusesAPath) {
  const Vec2 centre = mm(-230, -70);
  PlanQuery query = circle_query();
  const PlanOutcome outcome = free_space_->plan(query);
  ASSERT_EQ(outcome.status, PlanStatus::Ok) << outcome.message;
  EXPECT_EQ(outcome.method, Method::CartesianPath);
  EXPECT_GT(outcome.trajectory.duration(), 0.1);
  for (const auto& sample : outcome.trajectory.points) {
    const Vec2 tool = *free_space_->dynamics().kinematics().direct(sample.position);
    ASSERT_NEAR((tool - centre).norm(), 0.075, 0.001);
  }
  EXPECT_EQ(free_space_->plan(query).trajectory.duration(), outcome.trajectory.duration());
  // A path is followed by the Cartesian method only: asking another is a bad request.
  query.method = Method::NlpFixed;
  EXPECT_EQ(free_space_->plan(query).status, PlanStatus::InvalidRequest);
}

// Issue 24: the 150 mm circle took seconds to plan (an NLP timed the spline through its joint
// waypoints, twice) and ignored the torque limit. TOPP-RA times the same spline under the
// velocity, dynamic acceleration, torque and jerk limits: 5 % faster than the NLP or more, every
// sample within the limits and jerk-limited.
TEST_F(ThesisMethodsTest, ACartesianCircleIsTimedByToppFasterThanTheNlpAndJerkLimited) {
  PlanQuery query = circle_query();
  const PlanOutcome outcome = free_space_->plan(query);
  ASSERT_EQ(outcome.status, PlanStatus::Ok) << outcome.message;
  EXPECT_EQ(outcome.method, Method::CartesianPath);

  const model::RobotModel& robot = free_space_->dynamics().robot();
  const CartesianPathResult nlp =
      follow_cartesian_path(free_space_->dynamics().kinematics(), query.cartesian_path,
                            WorkingMode::MinusPlus, kinematic_limits(robot.planning));
  ASSERT_EQ(nlp.status, TimingStatus::Ok) << nlp.message;
  EXPECT_LT(outcome.trajectory.duration(), 0.95 * nlp.nlp.motion->duration());

  const auto& points = outcome.trajectory.points;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LE(points[i].velocity.cwiseAbs().maxCoeff(), robot.planning.max_velocity * (1 + 1e-9));
    EXPECT_LE(points[i].acceleration.cwiseAbs().maxCoeff(),
              robot.planning.max_acceleration_dynamic * (1 + 1e-9));
    EXPECT_LE(points[i].effort.cwiseAbs().maxCoeff(), robot.planning.max_torque * (1 + 1e-9));
    if (i > 0) {
      EXPECT_LE((points[i].acceleration - points[i - 1].acceleration).cwiseAbs().maxCoeff(),
                robot.planning.max_jerk * (points[i].time - points[i - 1].time) * (1 + 1e-6));
    }
  }
  // A path that does not move (its points all the start) is refused, not planned.
  query.cartesian_path.assign(3, query.cartesian_path.front());
  EXPECT_NE(free_space_->plan(query).status, PlanStatus::Ok);
}

// On the straight joint-space segment the synchronized trapezoid is bang-bang in the velocity and
// acceleration limits: the NLP (C2 splines, jerk-limited) timed on the same segment, under the
// same limits, cannot beat it; the smoothed trapezoid lies between.
TEST_F(ThesisMethodsTest, OnTheStraightSegmentNlpIsNeverFasterThanTheTrapezoid) {
  const JointLimits limits = kinematic_limits(model::dextar().planning);
  std::mt19937_64 random(41);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    const Joints start(angle(random), angle(random));
    const Joints goal(angle(random), angle(random));
    if ((goal - start).norm() < 0.05) continue;
    std::vector<Joints> waypoints;
    for (int k = 0; k <= 4; ++k) waypoints.push_back(start + (goal - start) * (k / 4.0));
    const double trapezoid =
        StraightLine(start, goal, limits, StraightLine::Shape::Trapezoid).duration();
    const double smoothed =
        StraightLine(start, goal, limits, StraightLine::Shape::Smoothed).duration();
    const TimingResult nlp = time_fixed_path(waypoints, limits);
    ASSERT_EQ(nlp.status, TimingStatus::Ok) << nlp.message;
    EXPECT_GE(smoothed, trapezoid - 1e-9);
    EXPECT_GE(nlp.motion->duration(), trapezoid - 1e-9) << "trial " << trial;
  }
}

// Thesis 7.3.1: a goal inside the restricted band is reached with the restricted set; a goal
// outside it is reached avoiding the band.
TEST_F(ThesisMethodsTest, RestrictedBandIsUsedOnlyWhenTheGoalNeedsIt) {
  const auto& kinematics = free_space_->dynamics().kinematics();
  std::optional<Vec2> in_band;
  for (double x = -0.35; x < 0.35 && !in_band; x += 0.005) {
    for (double y = -0.20; y < 0.40 && !in_band; y += 0.005) {
      // Some configuration of the point is in the band and none is free: the band is needed.
      bool restricted = false;
      bool free = false;
      for (const WorkingMode mode : model::kAllWorkingModes) {
        const auto q = kinematics.inverse(Vec2(x, y), mode);
        if (!q) continue;
        // Judged at the configuration itself, as the planner judges goals.
        const workspace::CellState state = free_space_->paths().checker().verdict(*q).state;
        restricted |= state == workspace::CellState::Restricted;
        free |= state == workspace::CellState::Free;
      }
      if (restricted && !free) in_band = Vec2(x, y);
    }
  }
  ASSERT_TRUE(in_band);
  const model::ConstraintSet& restricted = model::dextar().restricted;
  for (const Method method : {Method::StraightLine, Method::NlpFixed}) {
    SCOPED_TRACE(std::string(to_string(method)));
    const PlanOutcome into = free_space_->plan(move_query(mm(0, 330), *in_band, method, 1));
    if (method == Method::StraightLine && into.status == PlanStatus::NoPath) continue;
    expect_sound(into, *free_space_, *in_band);
    EXPECT_TRUE(into.validation.enters_restricted);
    for (const auto& sample : into.trajectory.points) {
      ASSERT_LE(sample.velocity.cwiseAbs().maxCoeff(), restricted.max_velocity + 1e-9);
    }
    const PlanOutcome around = free_space_->plan(move_query(mm(0, 330), mm(-150, 225), method, 1));
    ASSERT_EQ(around.status, PlanStatus::Ok) << around.message;
    EXPECT_FALSE(around.validation.enters_restricted);
  }
}

/// Seeded random tool positions that some configuration of the robot reaches in a free cell.
std::vector<Vec2> random_reachable_points(const TrajectoryPlanner& planner, std::uint64_t seed,
                                          int count) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<Vec2> points;
  const auto& kinematics = planner.dynamics().kinematics();
  while (static_cast<int>(points.size()) < count) {
    const Joints q(angle(random), angle(random));
    const auto tool = kinematics.direct(q);
    if (!tool || !kinematics.working_mode(q) ||
        planner.map().cell_at(q).state != workspace::CellState::Free)
      continue;
    points.push_back(*tool);
  }
  return points;
}

void expect_random_moves_sound(const model::RobotModel& robot, std::uint64_t seed, int moves) {
  const TrajectoryPlanner planner(robot, {});
  const std::vector<Vec2> points = random_reachable_points(planner, seed, 2 * moves);
  int planned = 0;
  for (int k = 0; k < moves; ++k) {
    const Vec2 from = points[2 * k];
    const Vec2 to = points[2 * k + 1];
    for (const Method method : kThesisMethods) {
      SCOPED_TRACE(robot.name + " move " + std::to_string(k) + " " +
                   std::string(to_string(method)));
      const PlanOutcome outcome = planner.plan(move_query(from, to, method, seed + k));
      if (outcome.status != PlanStatus::Ok) {
        // The straight line may be blocked; every other method plans on the A* path.
        EXPECT_TRUE(is_straight(method)) << to_string(outcome.status) << ": " << outcome.message;
        EXPECT_EQ(outcome.status, PlanStatus::NoPath);
        continue;
      }
      ++planned;
      expect_sound(outcome, planner, to);
      if (method == Method::RandomSplines) {
        EXPECT_EQ(planner.plan(move_query(from, to, method, seed + k)).trajectory.duration(),
                  outcome.trajectory.duration());
      }
    }
  }
  EXPECT_GE(planned, 4 * moves);
}

TEST(ThesisMethodsRandomMoves, DexTar) {
  expect_random_moves_sound(model::dextar(), 2026, 6);
}

TEST(ThesisMethodsRandomMoves, Rp5ah) {
  expect_random_moves_sound(model::rp5ah(), 2027, 6);
}

}  // namespace
}  // namespace fivebar::trajectory
