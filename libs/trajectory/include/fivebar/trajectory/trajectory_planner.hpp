#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/planning/planner.hpp"
#include "fivebar/trajectory/joint_constraints.hpp"
#include "fivebar/trajectory/termination.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {

using kinematics::Vec2;
using model::WorkingMode;

/// Outcome of a planning request (plan.idl PlanStatus without BUSY, which is the service's).
enum class PlanStatus { Ok, InvalidRequest, Unreachable, NoPath, Timeout, InternalError };

/// "ok", "invalid_request", "unreachable", "no_path", "timeout", "internal_error".
std::string_view to_string(PlanStatus status);

/// How long the time-optimal search shapes the path (plan.idl PlanSearch).
enum class ShapeSearch {
  Thorough,  ///< every level: the shortest motions
  Quick,     ///< the first level only: 2-3x fewer TOPP runs, motions up to ~4 % longer
};

/// "thorough", "quick".
std::string_view to_string(ShapeSearch search);
/// The search named by to_string; nullopt for another name.
std::optional<ShapeSearch> parse_shape_search(std::string_view name);

/// Limits a client may ask for, per joint (index 0: motor 1, q1; 1: motor 2, q3); 0 means the
/// robot's planning default for that joint. Values above the robot's own limits (robot constraint
/// set) are rejected.
struct LimitOverrides {
  Eigen::Vector2d max_velocity = Eigen::Vector2d::Zero();  ///< [rad/s]
  /// [rad/s^2], replaces both acceleration limits, each held to the robot's own limit of its kind
  /// (a value above the larger of the two is rejected).
  Eigen::Vector2d max_acceleration = Eigen::Vector2d::Zero();
  /// [rad/s^3]; set on either joint, every method is held to it and the time-optimal one bounds
  /// both joints' jerk (the other at the robot's)
  Eigen::Vector2d max_jerk = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_torque = Eigen::Vector2d::Zero();  ///< [N m]

  /// True when some joint's jerk limit is set.
  bool jerk_set() const { return (max_jerk.array() > 0.0).any(); }
};

/// How messages name a requested limit: "limits.max_velocity", with " of motor 2" (joint 1) when
/// the two joints' values differ.
std::string limit_name(const char* name, const Eigen::Vector2d& values, int joint);

/// One planning request, in the planner's own terms (the service converts plan.idl to this).
struct PlanQuery {
  /// Start: joint angles (unwrapped [rad]), or a tool position with a working mode (any mode when
  /// start_mode is empty: every valid start is tried).
  std::optional<Joints> start_joints;
  std::optional<Vec2> start_tool;  ///< [m]
  std::optional<WorkingMode> start_mode;
  Vec2 goal = Vec2::Zero();              ///< tool goal [m]; ignored when cartesian_path is set
  std::optional<WorkingMode> goal_mode;  ///< empty: any
  /// Empty: AUTO, the best valid trajectory of all methods: time-optimal first, then each other
  /// method where its rest-to-rest lower bound could beat it; the random splines, which it beats
  /// on every move measured, only when it finds nothing.
  std::optional<Method> method;
  LimitOverrides limits;
  std::vector<Vec2> cartesian_path;  ///< non-empty: follow this polyline, one working mode
  double sample_period = 1e-3;       ///< [s]
  double timeout = 10.0;             ///< [s] of planning time
  std::uint64_t seed = 1;            ///< for the stochastic methods
  ShapeSearch search = ShapeSearch::Thorough;

  static constexpr std::size_t kMaxCartesianPoints = 10000;
};

/// One joint configuration the motion may start from.
struct StartCandidate {
  Joints q;  ///< unwrapped [rad]
  WorkingMode mode;
};

/// A query judged by TrajectoryPlanner::admit (Ruckig's validate() with its one Result): Ok with
/// what planning needs, or the status and message of its refusal.
struct Admission {
  PlanStatus status = PlanStatus::InvalidRequest;
  std::string message;
  PlanQuery query;
  JointConstraints limits;             ///< the robot's planning set after the query's overrides
  std::vector<StartCandidate> starts;  ///< free by the exact kinematics, in an allowed mode
  bool ok() const { return status == PlanStatus::Ok; }
};

/// How one method did on one start/goal candidate pair.
struct CandidateOutcome {
  Method method = Method::StraightLine;
  WorkingMode start_mode = WorkingMode::MinusPlus;
  WorkingMode goal_mode = WorkingMode::MinusPlus;
  bool valid = false;
  double duration = 0.0;                  ///< [s], when valid
  std::string message;                    ///< why not, when not valid
  Violation violation = Violation::None;  ///< the validator's verdict, when it refused the result
};

/// The answer: the fastest valid trajectory found, or why there is none.
struct PlanOutcome {
  PlanStatus status = PlanStatus::InternalError;
  std::string message;
  Method method = Method::StraightLine;
  WorkingMode start_mode = WorkingMode::MinusPlus;
  WorkingMode goal_mode = WorkingMode::MinusPlus;
  Trajectory trajectory;  ///< validated; empty unless ok
  ValidationReport validation;
  double planning_time = 0.0;  ///< [s]
  int topp_runs = 0;           ///< TOPP runs of the time-optimal search
  std::vector<CandidateOutcome> candidates;
};

/// Plans trajectories for one robot on one environment (its map with obstacles): every method,
/// every feasible start and goal candidate, the fastest valid result kept. Every result has been
/// through validate_trajectory. Thread-safe: plan() is const.
class TrajectoryPlanner {
 public:
  /// Throws on a bad robot or obstacles (as planning::Planner does).
  TrajectoryPlanner(const model::RobotModel& robot, workspace::MapOptions environment);
  /// On a map computed elsewhere (see workspace::JointMap::from_states) with its obstacle set.
  TrajectoryPlanner(const model::RobotModel& robot, workspace::JointMap map,
                    const workspace::ObstacleSet& obstacles);

  const dynamics::DynamicModel& dynamics() const { return dynamics_; }
  const planning::Planner& paths() const { return paths_; }
  const workspace::JointMap& map() const { return paths_.map(); }

  /// Every check of a query, once: its fields (NaN, both or no start, period outside [1e-4, 0.1]
  /// s, path longer than kMaxCartesianPoints, ...), its limits against the robot's, its method,
  /// its start and goal by the exact kinematics and obstacles, and the duration its limits
  /// imply against the caps of limits.hpp. Never throws.
  Admission admit(PlanQuery query) const;
  /// Plans a query this planner admitted until done or until `termination` is reached (the best
  /// trajectory found so far is kept); a refused admission comes back as its outcome. Never throws.
  PlanOutcome plan(const Admission& admission, const Termination& termination) const;
  /// admit, then plan with query.timeout from now. Never throws.
  PlanOutcome plan(const PlanQuery& query) const;

 private:
  dynamics::DynamicModel dynamics_;
  planning::Planner paths_;
};

}  // namespace fivebar::trajectory
