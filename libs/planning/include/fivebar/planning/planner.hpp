#pragma once

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "fivebar/planning/search.hpp"
#include "fivebar/trajectory/motion_checker.hpp"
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
/// The map guides the search; starts, goals and the segments that join them to the map's graph
/// are judged by the motion checker at the configurations themselves.
class Planner {
 public:
  /// Builds the map, merges the obstacles and paves it (with and without the restricted band).
  /// Throws ObstacleError or std::invalid_argument on bad input.
  Planner(FiveBar five_bar, workspace::MapOptions options);
  /// Plans on a map computed elsewhere (obstacles already merged into it); `obstacles` is the set
  /// it was made with, used to tell a goal inside an obstacle. Throws like Paving::build.
  Planner(FiveBar five_bar, JointMap map, const workspace::ObstacleSet& obstacles);

  const FiveBar& five_bar() const { return checker_.five_bar(); }
  const JointMap& map() const { return *map_; }
  /// Exact verdicts with this planner's obstacles, and its map for Lookup::Map.
  const trajectory::MotionChecker& checker() const { return checker_; }
  const Paving& paving(bool allow_restricted) const {
    return allow_restricted ? paving_restricted_ : paving_free_;
  }

  /// Every valid IK solution of the goal with turn offsets {-1, 0, 1} on q1 and q3 (up to 36),
  /// kept when inside the search range and free by the checker (allowed mode, no obstacle).
  std::vector<GoalCandidate> goal_candidates(const Vec2& goal, bool allow_restricted) const;

  /// A path from start to goal (both free by the checker): each end in a cell that is not
  /// passable is first joined by a free straight segment to the nearest passable cell centre
  /// within kGateReach cells, then the search runs between the passable ends; `reduce` shortens
  /// the result by line-of-sight shortcuts.
  Path connect(const Joints& start, const Joints& goal, bool allow_restricted, SearchSpace search,
               bool reduce) const;
  /// connect() answers kept per planner (so per map and obstacle set): a plan asks for the same
  /// paths from its time-optimal seeds and from its path candidates. Cleared when it holds this
  /// many.
  static constexpr std::size_t kConnectCacheSize = 512;
  /// Cells around an end that connect() looks at, per axis and side.
  static constexpr int kGateReach = 3;

  /// Never throws on bad requests: the status and message say what is wrong.
  PlanResult plan(const PlanRequest& request) const;

 private:
  /// q when its cell is passable; else the nearest passable cell centre joined to q by a free
  /// segment; nothing when there is none within kGateReach cells.
  std::optional<Joints> gate(const Joints& q, bool allow_restricted) const;
  /// connect() without the cache.
  Path find_path(const Joints& start, const Joints& goal, bool allow_restricted, SearchSpace search,
                 bool reduce) const;

  /// The arguments of connect() (finite ones), compared exactly.
  using ConnectKey = std::tuple<double, double, double, double, bool, SearchSpace, bool>;
  struct ConnectCache {
    std::mutex mutex;
    std::map<ConnectKey, Path> paths;
  };

  std::shared_ptr<const JointMap> map_;
  trajectory::MotionChecker checker_;
  Paving paving_free_;
  Paving paving_restricted_;
  std::shared_ptr<ConnectCache> connect_cache_ = std::make_shared<ConnectCache>();
};

}  // namespace fivebar::planning
