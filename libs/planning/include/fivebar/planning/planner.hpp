#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "fivebar/planning/search.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::planning {

using kinematics::FiveBar;
using model::WorkingMode;

/// One joint-space configuration that puts the tool on a Cartesian goal (thesis 6.5).
struct GoalCandidate {
  WorkingMode mode = WorkingMode::MinusPlus;
  std::array<int, 2> turns{};  ///< 2 pi turns added to q1, q3 (-1, 0, 1)
  Joints q;                    ///< unwrapped [rad]
};

/// Every valid IK solution of the goal with turn offsets {-1, 0, 1} on q1 and q3 (up to 36), kept
/// when inside the search range, allowed by the robot, and in a passable map cell.
std::vector<GoalCandidate> goal_candidates(const FiveBar& five_bar, const JointMap& map,
                                           const Vec2& goal, bool allow_restricted);

/// Which search finds the paths.
enum class SearchSpace { Graph, Grid };

/// From a joint configuration to a Cartesian goal.
struct PlanRequest {
  Joints start = Joints::Zero();  ///< unwrapped, within [-3 pi, 3 pi) [rad]
  Vec2 goal = Vec2::Zero();       ///< tool position [m]
  bool allow_restricted = false;  ///< may cross the restricted distal-angle band
  SearchSpace search = SearchSpace::Graph;
  bool reduce = true;  ///< shorten each path by line-of-sight shortcuts
};

/// The path to one goal candidate.
struct CandidatePlan {
  GoalCandidate goal;
  Path path;
};

/// All candidates' paths; `best` is the shortest reduced path that was found.
struct PlanResult {
  Status status = Status::InvalidRequest;
  std::string message;
  std::vector<CandidatePlan> candidates;
  std::optional<std::size_t> best;
};

/// Joint-space planner over a robot's map (obstacles merged) and its pavings. Thread-safe.
class Planner {
 public:
  /// Builds the map, merges the obstacles and paves it (with and without the restricted band).
  /// Throws ObstacleError or std::invalid_argument on bad input.
  Planner(FiveBar five_bar, workspace::MapOptions options);
  /// Plans on a map computed elsewhere (obstacles already merged into it); `obstacles` is the set
  /// it was made with, used to tell a goal inside an obstacle. Throws like Paving::build.
  Planner(FiveBar five_bar, JointMap map, const workspace::ObstacleSet& obstacles);

  const FiveBar& five_bar() const { return five_bar_; }
  const JointMap& map() const { return map_; }
  const Paving& paving(bool allow_restricted) const {
    return allow_restricted ? paving_restricted_ : paving_free_;
  }

  /// Never throws on bad requests: the status and message say what is wrong.
  PlanResult plan(const PlanRequest& request) const;

 private:
  FiveBar five_bar_;
  workspace::ObstacleField obstacles_;
  JointMap map_;
  Paving paving_free_;
  Paving paving_restricted_;
};

}  // namespace fivebar::planning
