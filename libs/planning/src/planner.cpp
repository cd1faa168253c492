#include "fivebar/planning/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

Planner::Planner(FiveBar five_bar, workspace::MapOptions options)
    : map_(std::make_shared<const JointMap>(JointMap::build(five_bar, options))),
      checker_(std::move(five_bar), options.obstacles, map_),
      paving_free_(Paving::build(*map_, false)),
      paving_restricted_(Paving::build(*map_, true)) {}

Planner::Planner(FiveBar five_bar, JointMap map, const workspace::ObstacleSet& obstacles)
    : map_(std::make_shared<const JointMap>(std::move(map))),
      checker_(std::move(five_bar), obstacles, map_),
      paving_free_(Paving::build(*map_, false)),
      paving_restricted_(Paving::build(*map_, true)) {}

std::vector<GoalCandidate> Planner::goal_candidates(const Vec2& goal, bool allow_restricted) const {
  std::vector<GoalCandidate> candidates;
  for (const auto& solution : five_bar().inverse_all(goal)) {
    if (!solution.valid || !five_bar().robot().allows(solution.mode)) continue;
    for (int k1 = -workspace::kSearchTurns; k1 <= workspace::kSearchTurns; ++k1) {
      for (int k3 = -workspace::kSearchTurns; k3 <= workspace::kSearchTurns; ++k3) {
        const Joints q = solution.q + kTwoPi * Joints(k1, k3);
        if (!map_->grid().in_search_range(q) || !checker_.free(q, allow_restricted)) continue;
        candidates.push_back({solution.mode, {k1, k3}, q});
      }
    }
  }
  return candidates;
}

std::optional<Joints> Planner::gate(const Joints& q, bool allow_restricted) const {
  const workspace::GridSpec& grid = map_->grid();
  const std::int64_t j1 = grid.unwrapped_index(q[0]), j3 = grid.unwrapped_index(q[1]);
  if (map_->passable_unwrapped(j1, j3, allow_restricted)) return q;
  std::vector<Joints> centres;
  for (int d1 = -kGateReach; d1 <= kGateReach; ++d1) {
    for (int d3 = -kGateReach; d3 <= kGateReach; ++d3) {
      if (map_->passable_unwrapped(j1 + d1, j3 + d3, allow_restricted)) {
        centres.emplace_back(grid.centre(j1 + d1), grid.centre(j3 + d3));
      }
    }
  }
  std::sort(centres.begin(), centres.end(), [&](const Joints& a, const Joints& b) {
    return (a - q).squaredNorm() < (b - q).squaredNorm();
  });
  for (const Joints& centre : centres) {
    if (checker_.segment_free(q, centre, allow_restricted)) return centre;
  }
  return std::nullopt;
}

Path Planner::connect(const Joints& start, const Joints& goal, bool allow_restricted,
                      SearchSpace search, bool reduce) const {
  if (!start.allFinite() || !goal.allFinite()) {
    return find_path(start, goal, allow_restricted, search, reduce);
  }
  const ConnectKey key{start[0], start[1], goal[0], goal[1], allow_restricted, search, reduce};
  {
    const std::lock_guard lock(connect_cache_->mutex);
    const auto known = connect_cache_->paths.find(key);
    if (known != connect_cache_->paths.end()) return known->second;
  }
  Path path = find_path(start, goal, allow_restricted, search, reduce);
  const std::lock_guard lock(connect_cache_->mutex);
  if (connect_cache_->paths.size() >= kConnectCacheSize) connect_cache_->paths.clear();
  connect_cache_->paths.emplace(key, path);
  return path;
}

Path Planner::find_path(const Joints& start, const Joints& goal, bool allow_restricted,
                        SearchSpace search, bool reduce) const {
  const std::optional<Joints> from = gate(start, allow_restricted);
  const std::optional<Joints> to = gate(goal, allow_restricted);
  if (!from || !to) {
    Path none;
    none.message = std::string("no free segment joins the ") + (from ? "goal" : "start") +
                   " to a passable cell of the map";
    return none;
  }
  Path path = search == SearchSpace::Graph ? graph_astar(paving(allow_restricted), *from, *to)
                                           : grid_astar(*map_, *from, *to, allow_restricted);
  if (path.status != Status::Ok) return path;
  if (*from != start) path.waypoints.insert(path.waypoints.begin(), start);
  if (*to != goal) path.waypoints.push_back(goal);
  if (reduce) path.waypoints = shortcut(*map_, path.waypoints, allow_restricted);
  path.length = path_length(path.waypoints);
  return path;
}

PlanResult Planner::plan(const PlanRequest& request) const {
  if (!std::isfinite(request.start[0]) || !std::isfinite(request.start[1])) {
    return refuse(Status::InvalidRequest, "the start configuration is not finite");
  }
  if (!std::isfinite(request.goal.x()) || !std::isfinite(request.goal.y())) {
    return refuse(Status::InvalidRequest, "the goal point is not finite");
  }
  if (!map_->grid().in_search_range(request.start)) {
    return refuse(Status::InvalidRequest, format_point("the start", request.start, "rad") +
                                              " lies outside the search range [-540, 540) deg");
  }
  const trajectory::ConfigurationVerdict start = checker_.verdict(request.start);
  if (!start.passable(request.allow_restricted)) {
    const std::string why = start.state == kinematics::CellState::Restricted
                                ? "in the restricted band (allow the restricted band to use it)"
                                : "in a blocked configuration (" +
                                      std::string(kinematics::to_string(start.reason)) + ")";
    return refuse(Status::Unreachable,
                  format_point("the start", request.start, "rad") + " lies " + why);
  }
  if (const auto hit = checker_.obstacles().tool_hit(request.goal)) {
    return refuse(Status::Unreachable, format_point("the goal", request.goal, "m") +
                                           " lies inside obstacle '" +
                                           checker_.obstacles().set().obstacles[*hit].name + "'");
  }
  PlanResult result;
  for (const GoalCandidate& goal : goal_candidates(request.goal, request.allow_restricted)) {
    CandidatePlan plan{goal, connect(request.start, goal.q, request.allow_restricted,
                                     request.search, request.reduce)};
    if (plan.path.status == Status::Ok &&
        (!result.best || plan.path.length < result.candidates[*result.best].path.length)) {
      result.best = result.candidates.size();
    }
    result.candidates.push_back(std::move(plan));
  }
  if (result.candidates.empty()) {
    return refuse(Status::Unreachable,
                  format_point("no allowed working mode reaches the goal", request.goal, "m") +
                      " in a free configuration");
  }
  result.status = result.best ? Status::Ok : Status::NoPath;
  result.message = result.best ? "" : "no goal candidate is connected to the start";
  return result;
}

}  // namespace fivebar::planning
