#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/planning/planner.hpp"
#include "fivebar/trajectory/termination.hpp"
#include "fivebar/trajectory/topp.hpp"

namespace fivebar::trajectory {

/// Settings of plan_time_optimal.
struct TimeOptimalOptions {
  int search_intervals = 60;   ///< TOPP grid while shapes are compared
  int final_intervals = 1000;  ///< TOPP grid of the results
  int max_via_points = 7;      ///< shape search levels: the seed's points (3 on a line), 7, 15...
  int evaluations_per_point = 30;  ///< most TOPP runs per free coordinate and level of the search
  int screened_seeds = 6;          ///< the fastest graph-path seeds given a first level
  int optimized_seeds = 2;         ///< the fastest of them after that, given every level
  /// A seed slower than the best one by more than this fraction gets no level after its first:
  /// later levels gained up to 1.7 % on the thesis moves, 2 % lost a winner among obstacles in
  /// the seeded random moves of the tests, 3 % too; infinity: every level runs [-].
  double level_margin = 0.05;
  int results = 3;              ///< ranked results returned (fallbacks for the validator)
  double sample_period = 1e-3;  ///< the results are checked at these samples [s]
  /// Per joint [rad/s^3]; kNone: no jerk bound.
  Eigen::Vector2d max_jerk = Eigen::Vector2d::Constant(ToppLimits::kNone);
  dynamics::Friction friction;  ///< of the motors, in the torque limits (ToppOptions)

  /// Throws std::invalid_argument on a value out of range.
  void validate() const;
};

/// Where a path came from.
enum class PathOrigin { StraightLine, GraphPath, Optimized };

/// "straight line", "graph path", "optimized".
std::string_view to_string(PathOrigin origin);

/// One start/goal pair's fastest path: its spline points and its time-optimal timing.
struct TimeOptimalCandidate {
  std::size_t start = 0;  ///< index into the starts given
  planning::GoalCandidate goal;
  PathOrigin origin = PathOrigin::StraightLine;
  std::vector<Joints> points;  ///< the JointPath's points, start first, goal last [rad]
  ToppResult timing;           ///< on final_intervals, with its motion
};

/// Outcome of plan_time_optimal.
enum class TimeOptimalStatus { Ok, NoPath, Timeout, Invalid };

/// "ok", "no_path", "timeout", "invalid".
std::string_view to_string(TimeOptimalStatus status);

/// The ranked candidates (fastest first, at most one per start/goal pair) and how the search went.
struct TimeOptimalResult {
  TimeOptimalStatus status = TimeOptimalStatus::Invalid;
  std::string message;
  std::vector<TimeOptimalCandidate> ranked;
  int pairs = 0;        ///< start/goal pairs considered
  int pruned = 0;       ///< of them, skipped by the rest-to-rest lower bound
  int evaluations = 0;  ///< TOPP runs, all grids together
};

/// Judges a finished candidate (the planner validates it): true when it is taken.
using CandidateCheck = std::function<bool(const TimeOptimalCandidate&)>;

/// Shortest rest-to-rest time of one joint over `distance` [rad] under velocity and acceleration
/// limits (bang-bang, trapezoidal velocity) [s]: a lower bound for any path that moves a joint so
/// far.
double rest_to_rest_bound(double distance, double velocity, double acceleration);
/// The slower joint's rest-to-rest time over `distance` [rad], each under its own limits [s].
double rest_to_rest_bound(const Joints& distance, const Eigen::Vector2d& velocity,
                          const Eigen::Vector2d& acceleration);

/// True when the path, sampled at most the checker's step apart on either joint, is free by the
/// checker (map lookup, restricted allowed if asked), with a clearance from the distal-angle and
/// proximal-gap limits that fades out near the ends: what the validator checks, along the path.
bool path_is_free(const JointPath& path, const MotionChecker& checker, bool allow_restricted);

/// Time-optimal motions from any of `starts` to any of `goals` (unwrapped [rad]) on the planner's
/// map: for every pair, in the order of the rest-to-rest lower bound and skipped once that bound
/// exceeds the best time found, the seeds are the straight line in joint space (where its cells
/// are passable) and otherwise the reduced A* graph path (a spline through its points, densified
/// where the spline strays into blocked cells), each timed by parameterize() on a coarse grid.
/// The fastest seeds' shapes are then optimized: their interior points move (subplex, TOPP in
/// the loop, a path leaving the free cells at a screen of its samples rejected, the fastest that
/// is free at every sample kept), then points are inserted between them and the search goes on,
/// up to max_via_points, for the seeds within level_margin of the best. The best path of each pair
/// is timed on the fine grid. Working-mode changes come with the goal candidates of other modes:
/// the map lets paths cross type-1 singularities and keeps them off type-2 ones. Stops early, with
/// the best paths so far, once `termination` is reached. Deterministic unless that stops it. With
/// `accept`, the best paths are finished (timed on the fine grid) one by one in the order of their
/// coarse times and handed to it; finishing stops once one is taken and the next is more than 1 %
/// slower on the coarse grid (its error), so that fallbacks are timed only when needed. Never
/// throws.
TimeOptimalResult plan_time_optimal(
    const dynamics::DynamicModel& model, const planning::Planner& paths,
    const std::vector<Joints>& starts, const std::vector<planning::GoalCandidate>& goals,
    const JointConstraints& limits, bool allow_restricted, const Termination& termination,
    const TimeOptimalOptions& options = {}, const CandidateCheck& accept = {});

}  // namespace fivebar::trajectory
