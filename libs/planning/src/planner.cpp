#include "fivebar/planning/planner.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace fivebar::planning {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string format_point(const char* what, const Vec2& p, const char* unit) {
  char text[96];
  std::snprintf(text, sizeof text, "%s (%.6g, %.6g) %s", what, p.x(), p.y(), unit);
  return text;
}

PlanResult refuse(Status status, std::string message) {
  PlanResult result;
  result.status = status;
  result.message = std::move(message);
  return result;
}

}  // namespace

std::vector<GoalCandidate> goal_candidates(const FiveBar& five_bar, const JointMap& map,
                                           const Vec2& goal, bool allow_restricted) {
  std::vector<GoalCandidate> candidates;
  for (const auto& solution : five_bar.inverse_all(goal)) {
    if (!solution.valid || !five_bar.robot().allows(solution.mode)) continue;
    for (int k1 = -workspace::kSearchTurns; k1 <= workspace::kSearchTurns; ++k1) {
      for (int k3 = -workspace::kSearchTurns; k3 <= workspace::kSearchTurns; ++k3) {
        const Joints q = solution.q + kTwoPi * Joints(k1, k3);
        if (!map.grid().in_search_range(q)) continue;
        const auto [i1, i3] = map.cell_of(q);
        if (!map.passable(i1, i3, allow_restricted)) continue;
        candidates.push_back({solution.mode, {k1, k3}, q});
      }
    }
  }
  return candidates;
}

Planner::Planner(FiveBar five_bar, workspace::MapOptions options)
    : five_bar_(std::move(five_bar)),
      obstacles_(options.obstacles),
      map_(JointMap::build(five_bar_, options)),
      paving_free_(Paving::build(map_, false)),
      paving_restricted_(Paving::build(map_, true)) {}

Planner::Planner(FiveBar five_bar, JointMap map, const workspace::ObstacleSet& obstacles)
    : five_bar_(std::move(five_bar)),
      obstacles_(obstacles),
      map_(std::move(map)),
      paving_free_(Paving::build(map_, false)),
      paving_restricted_(Paving::build(map_, true)) {}

PlanResult Planner::plan(const PlanRequest& request) const {
  if (!std::isfinite(request.start[0]) || !std::isfinite(request.start[1])) {
    return refuse(Status::InvalidRequest, "the start configuration is not finite");
  }
  if (!std::isfinite(request.goal.x()) || !std::isfinite(request.goal.y())) {
    return refuse(Status::InvalidRequest, "the goal point is not finite");
  }
  if (!map_.grid().in_search_range(request.start)) {
    return refuse(Status::InvalidRequest,
                  format_point("the start", request.start, "rad") +
                      " lies outside the search range [-540, 540) deg");
  }
  const workspace::Cell start_cell = map_.cell_at(request.start);
  const auto [s1, s3] = map_.cell_of(request.start);
  if (!map_.passable(s1, s3, request.allow_restricted)) {
    const std::string why = start_cell.state == kinematics::CellState::Restricted
                                ? "in the restricted band (allow the restricted band to use it)"
                                : "in a blocked cell (" +
                                      std::string(kinematics::to_string(start_cell.reason)) + ")";
    return refuse(Status::Unreachable, format_point("the start", request.start, "rad") + " lies " + why);
  }
  if (const auto hit = obstacles_.tool_hit(request.goal)) {
    return refuse(Status::Unreachable, format_point("the goal", request.goal, "m") +
                                           " lies inside obstacle '" +
                                           obstacles_.set().obstacles[*hit].name + "'");
  }
  PlanResult result;
  for (const GoalCandidate& goal :
       goal_candidates(five_bar_, map_, request.goal, request.allow_restricted)) {
    CandidatePlan plan{goal, request.search == SearchSpace::Graph
                                 ? graph_astar(paving(request.allow_restricted), request.start, goal.q)
                                 : grid_astar(map_, request.start, goal.q, request.allow_restricted)};
    if (plan.path.status == Status::Ok && request.reduce) {
      plan.path.waypoints = shortcut(map_, plan.path.waypoints, request.allow_restricted);
      plan.path.length = path_length(plan.path.waypoints);
    }
    if (plan.path.status == Status::Ok &&
        (!result.best || plan.path.length < result.candidates[*result.best].path.length)) {
      result.best = result.candidates.size();
    }
    result.candidates.push_back(std::move(plan));
  }
  if (result.candidates.empty()) {
    return refuse(Status::Unreachable,
                  format_point("no allowed working mode reaches the goal", request.goal, "m") +
                      " in a passable cell of the map");
  }
  result.status = result.best ? Status::Ok : Status::NoPath;
  result.message = result.best ? "" : "no goal candidate is connected to the start";
  return result;
}

}  // namespace fivebar::planning
