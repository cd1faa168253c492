// Goal candidates, the planner's statuses, obstacles and the restricted band.
#include <gtest/gtest.h>

#include <numbers>
#include <set>

#include "fivebar/planning/planner.hpp"
#include "path_checks.hpp"

namespace {

using namespace fivebar::planning;
using fivebar::kinematics::CellState;
using fivebar::test::densely_passable;
using fivebar::workspace::MapOptions;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

const Planner& planner_with_obstacles() {
  static const Planner planner = [] {
    MapOptions options;
    options.obstacles =
        fivebar::workspace::load_obstacles(FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml");
    return Planner(FiveBar(fivebar::model::dextar()), options);
  }();
  return planner;
}

Joints ik(const Planner& planner, const Vec2& c, WorkingMode mode) {
  return *planner.five_bar().inverse(c, mode);
}

TEST(GoalCandidates, AllMapBackToTheGoalAndStayInRange) {
  const Planner& planner = planner_with_obstacles();
  for (const Vec2& goal : {Vec2(0.0, 0.33), Vec2(0.18, 0.30), Vec2(-0.25, -0.05)}) {
    for (const bool restricted : {false, true}) {
      const auto candidates = planner.goal_candidates(goal, restricted);
      ASSERT_LE(candidates.size(), 36u);
      std::set<std::tuple<int, int, int>> seen;
      for (const auto& candidate : candidates) {
        ASSERT_TRUE(
            seen.insert({static_cast<int>(candidate.mode), candidate.turns[0], candidate.turns[1]})
                .second);
        const auto c = planner.five_bar().direct(candidate.q);
        ASSERT_TRUE(c);
        EXPECT_NEAR((*c - goal).norm(), 0.0, 1e-9);
        EXPECT_EQ(planner.five_bar().working_mode(candidate.q), candidate.mode);
        EXPECT_TRUE(planner.map().grid().in_search_range(candidate.q));
        EXPECT_TRUE(planner.checker().free(candidate.q, restricted));
        const Joints base = *planner.five_bar().inverse(goal, candidate.mode);
        EXPECT_NEAR(
            (candidate.q - base - kTwoPi * Joints(candidate.turns[0], candidate.turns[1])).norm(),
            0.0, 1e-12);
      }
    }
  }
  // DexTAR at (0, 330) mm, no obstacles: "-+", "++" and "--" reach it (DESIGN.md §2), "+-" not.
  const Planner plain(FiveBar(fivebar::model::dextar()), MapOptions{});
  EXPECT_TRUE(planner.goal_candidates(Vec2(0.0, 0.33), false).empty())
      << "(0, 330) mm is within the tool radius of the post";
  const auto candidates = plain.goal_candidates(Vec2(0.0, 0.33), false);
  std::set<WorkingMode> modes;
  for (const auto& candidate : candidates) modes.insert(candidate.mode);
  EXPECT_TRUE(modes.contains(WorkingMode::MinusPlus));
  EXPECT_FALSE(modes.contains(WorkingMode::PlusMinus));
  EXPECT_GE(candidates.size(), 9u);
}

TEST(Planner, Move4AroundTheObstaclesGivesPassableReducedPaths) {
  const Planner& planner = planner_with_obstacles();
  for (const SearchSpace search : {SearchSpace::Graph, SearchSpace::Grid}) {
    PlanRequest request;
    request.start = ik(planner, Vec2(-0.18, 0.30), WorkingMode::MinusPlus);
    request.goal = Vec2(0.18, 0.30);
    request.search = search;
    const PlanResult result = planner.plan(request);
    ASSERT_EQ(result.status, Status::Ok) << result.message;
    ASSERT_TRUE(result.best);
    for (const auto& candidate : result.candidates) {
      if (candidate.path.status != Status::Ok) continue;
      const auto& w = candidate.path.waypoints;
      EXPECT_EQ(w.front(), request.start);
      EXPECT_EQ(w.back(), candidate.goal.q);
      EXPECT_GE(candidate.path.length, result.candidates[*result.best].path.length);
      for (std::size_t i = 1; i < w.size(); ++i) {
        ASSERT_TRUE(densely_passable(planner.map(), w[i - 1], w[i], false));
      }
    }
  }
}

// connect() keeps its answers per planner: asked again, it gives the path of its first search;
// another planner (another map: obstacles added) searches its own map for the same ends.
TEST(Planner, ConnectAnswersFromItsCacheAsItsSearchAndPerMap) {
  const Planner plain(FiveBar(fivebar::model::dextar()), MapOptions{});
  const Planner& walled = planner_with_obstacles();
  const Joints start = ik(walled, Vec2(-0.18, 0.30), WorkingMode::MinusPlus);
  const Joints goal = ik(walled, Vec2(0.18, 0.30), WorkingMode::MinusPlus);
  for (int round = 0; round < 2; ++round) {
    std::vector<Path> paths;
    for (const Planner* planner : {&plain, &walled, &plain}) {
      paths.push_back(planner->connect(start, goal, false, SearchSpace::Graph, true));
      ASSERT_EQ(paths.back().status, Status::Ok) << paths.back().message;
      const auto& w = paths.back().waypoints;
      for (std::size_t i = 1; i < w.size(); ++i) {
        ASSERT_TRUE(densely_passable(planner->map(), w[i - 1], w[i], false));
      }
    }
    EXPECT_EQ(paths[0].waypoints, paths[2].waypoints);
    EXPECT_EQ(paths[0].length, paths[2].length);
    EXPECT_EQ(paths[0].waypoints.size(), 2u) << "nothing between the ends without obstacles";
    EXPECT_GT(paths[1].waypoints.size(), 2u) << "around the post";
  }
}

TEST(Planner, BadRequestsGetAStatusAndAMessage) {
  const Planner& planner = planner_with_obstacles();
  PlanRequest request;
  request.start = ik(planner, Vec2(-0.18, 0.30), WorkingMode::MinusPlus);
  request.goal = Vec2(0.0, 0.30);  // inside the post
  PlanResult result = planner.plan(request);
  EXPECT_EQ(result.status, Status::Unreachable);
  EXPECT_NE(result.message.find("inside obstacle 'wall'"), std::string::npos) << result.message;
  EXPECT_TRUE(result.candidates.empty());

  request.goal = Vec2(2.0, 0.0);  // out of reach
  result = planner.plan(request);
  EXPECT_EQ(result.status, Status::Unreachable);
  EXPECT_NE(result.message.find("no allowed working mode"), std::string::npos);

  request.goal = Vec2(std::nan(""), 0.3);
  EXPECT_EQ(planner.plan(request).status, Status::InvalidRequest);

  request.goal = Vec2(0.18, 0.30);
  request.start = Joints(std::numbers::pi, 0.0);  // disassembled
  result = planner.plan(request);
  EXPECT_EQ(result.status, Status::Unreachable);
  EXPECT_NE(result.message.find("blocked configuration (disassembled)"), std::string::npos)
      << result.message;

  request.start = Joints(12.0, 0.0);
  EXPECT_EQ(planner.plan(request).status, Status::InvalidRequest);
  request.start = Joints(0.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(planner.plan(request).status, Status::InvalidRequest);
}

TEST(Planner, RestrictedBandOnlyWhenAsked) {
  const Planner& planner = planner_with_obstacles();
  const auto& map = planner.map();
  Joints start = Joints::Zero();
  bool found = false;
  for (int i1 = 0; i1 < map.size() && !found; ++i1) {
    for (int i3 = 0; i3 < map.size() && !found; ++i3) {
      if (map.state(i1, i3) == CellState::Restricted) {
        start = map.centre(i1, i3);
        found = true;
      }
    }
  }
  ASSERT_TRUE(found);
  PlanRequest request;
  request.start = start;
  request.goal = Vec2(0.18, 0.30);
  PlanResult result = planner.plan(request);
  EXPECT_EQ(result.status, Status::Unreachable);
  EXPECT_NE(result.message.find("restricted band"), std::string::npos);
  request.allow_restricted = true;
  result = planner.plan(request);
  EXPECT_NE(result.status, Status::Unreachable) << result.message;
  EXPECT_NE(result.status, Status::InvalidRequest);

  // A free start and goal without the band: no path segment touches a restricted cell.
  request.start = ik(planner, Vec2(-0.18, 0.30), WorkingMode::MinusPlus);
  request.allow_restricted = false;
  result = planner.plan(request);
  ASSERT_EQ(result.status, Status::Ok);
  for (const auto& candidate : result.candidates) {
    const auto& w = candidate.path.waypoints;
    for (std::size_t i = 1; i < w.size(); ++i) {
      ASSERT_TRUE(densely_passable(map, w[i - 1], w[i], false));
    }
  }
}

}  // namespace
