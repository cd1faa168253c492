#include "fivebar/trajectory/trajectory_planner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/joint_path.hpp"
#include "fivebar/trajectory/limits.hpp"
#include "fivebar/trajectory/nlp_timing.hpp"
#include "fivebar/trajectory/random_splines.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/time_optimal.hpp"
#include "fivebar/trajectory/topp.hpp"

namespace fivebar::trajectory {
namespace {

using Clock = std::chrono::steady_clock;

/// A goal candidate with the path that reaches it (A*, the time-optimal search's or the Cartesian
/// path's waypoints), through the restricted band or not.
struct PathCandidate {
  planning::GoalCandidate goal;
  std::vector<Joints> waypoints;
  bool restricted = false;
  /// The motion along waypoints when the search that found them timed it (time-optimal).
  const Motion* timed = nullptr;
};

/// A trajectory that passed the validator, with its report.
using Found = std::optional<std::pair<Trajectory, ValidationReport>>;

/// One path method on one start and goal candidate: what each is handed (the Context holds the
/// request, its limits and its termination).
struct Attempt {
  Method method;
  const StartCandidate& start;
  const PathCandidate& path;
};

/// Everything one admitted request needs while it is planned.
struct Context {
  const PlanQuery& query;
  const dynamics::DynamicModel& dynamics;
  const planning::Planner& paths;
  const JointConstraints& limits;  ///< the full set after the request's overrides
  const Termination& termination;
  /// Why a timed motion was refused unsampled (limits.hpp), if one was.
  mutable std::string over_cap;

  bool out_of_time() const { return termination.reached(); }
  /// The robot's restricted set for a motion through the restricted band, else `limits`.
  JointConstraints set_for(bool restricted) const {
    return restricted ? JointConstraints(dynamics.robot().restricted) : limits;
  }
};

bool finite(const Vec2& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

/// "(x, y) unit".
std::string point(double x, double y, const char* unit) {
  return "(" + number(x) + ", " + number(y) + ") " + unit;
}

/// Empty when the fields are well formed; otherwise what is wrong.
std::string check_fields(const PlanQuery& query) {
  if (query.start_joints.has_value() == query.start_tool.has_value()) {
    return "give exactly one start: joint angles or a tool position";
  }
  if (query.start_joints && !query.start_joints->allFinite()) {
    return "the start joints are not finite";
  }
  if (query.start_tool && !finite(*query.start_tool)) return "the start point is not finite";
  if (query.start_joints && query.start_mode) {
    return "a start mode goes with a start point, not with joints";
  }
  if (query.cartesian_path.empty() && !finite(query.goal)) return "the goal is not finite";
  if (query.cartesian_path.size() > PlanQuery::kMaxCartesianPoints) {
    return "the Cartesian path has " + std::to_string(query.cartesian_path.size()) +
           " points, more than " + std::to_string(PlanQuery::kMaxCartesianPoints);
  }
  for (const Vec2& p : query.cartesian_path) {
    if (!finite(p)) return "a Cartesian path point is not finite";
  }
  if (!std::isfinite(query.sample_period) || query.sample_period < 1e-4 ||
      query.sample_period > 0.1) {
    return "sample_period " + number(query.sample_period) + " s is outside [1e-4, 0.1] s";
  }
  if (!std::isfinite(query.timeout) || query.timeout <= 0.0) return "the timeout must be positive";
  return {};
}

/// Empty when each joint's value is finite, non-negative and at most limit; otherwise what is
/// wrong (limit_name names the joint).
std::string check_limit(const char* name, const Eigen::Vector2d& values, double limit,
                        const char* unit) {
  for (int j = 0; j < 2; ++j) {
    const double value = values[j];
    const std::string what = limit_name(name, values, j) + " ";
    if (!std::isfinite(value)) return what + "is not finite";
    if (value < 0.0) return what + "is negative (" + number(value) + " " + unit + ")";
    if (value > limit * (1.0 + 1e-12)) {
      return what + number(value) + " " + unit + " is above the robot's limit " + number(limit) +
             " " + unit;
    }
  }
  return {};
}

/// Each joint of `limit` where `request` sets it (> 0).
void override_where_set(const Eigen::Vector2d& request, Eigen::Vector2d& limit) {
  limit = (request.array() > 0.0).select(request, limit);
}

/// The planning set with the request's overrides, or why they are refused.
std::string apply_overrides(const LimitOverrides& overrides, const model::RobotModel& robot,
                            JointConstraints& limits) {
  limits = robot.planning;
  const model::ConstraintSet& hard = robot.robot;
  const double max_acceleration =
      std::max(hard.max_acceleration_dynamic, hard.max_acceleration_kinematic);
  for (const std::string& problem :
       {check_limit("max_velocity", overrides.max_velocity, hard.max_velocity, "rad/s"),
        check_limit("max_acceleration", overrides.max_acceleration, max_acceleration, "rad/s^2"),
        check_limit("max_jerk", overrides.max_jerk, hard.max_jerk, "rad/s^3"),
        check_limit("max_torque", overrides.max_torque, hard.max_torque, "N m")}) {
    if (!problem.empty()) return problem;
  }
  override_where_set(overrides.max_velocity, limits.max_velocity);
  override_where_set(overrides.max_acceleration.cwiseMin(hard.max_acceleration_kinematic),
                     limits.max_acceleration_kinematic);
  override_where_set(overrides.max_acceleration.cwiseMin(hard.max_acceleration_dynamic),
                     limits.max_acceleration_dynamic);
  override_where_set(overrides.max_jerk, limits.max_jerk);
  override_where_set(overrides.max_torque, limits.max_torque);
  return {};
}

/// The configurations the motion may start from, or a refusal.
PlanStatus start_candidates(const dynamics::DynamicModel& dynamics, const planning::Planner& paths,
                            const PlanQuery& query, std::vector<StartCandidate>& starts,
                            std::string& message) {
  const auto& kinematics = dynamics.kinematics();
  const MotionChecker& checker = paths.checker();
  if (query.start_joints) {
    const Joints q = *query.start_joints;
    const std::string where = "the start " + point(q[0], q[1], "rad");
    if (!paths.map().grid().in_search_range(q)) {
      message = where + " is outside the multi-turn range [-3 pi, 3 pi)";
      return PlanStatus::InvalidRequest;
    }
    const auto mode = kinematics.working_mode(q);
    const ConfigurationVerdict verdict = checker.verdict(q);
    if (!mode || !verdict.passable(true)) {
      message = where + " is not a valid configuration: " +
                std::string(kinematics::to_string(verdict.reason));
      return PlanStatus::InvalidRequest;
    }
    starts.push_back({q, *mode});
    return PlanStatus::Ok;
  }
  for (const auto& solution : kinematics.inverse_all(*query.start_tool)) {
    if (!solution.valid || !kinematics.robot().allows(solution.mode)) continue;
    if (query.start_mode && solution.mode != *query.start_mode) continue;
    if (!checker.verdict(solution.q).passable(true)) continue;
    starts.push_back({solution.q, solution.mode});
  }
  if (starts.empty()) {
    message = "no allowed working mode reaches the start point in a usable configuration";
    return PlanStatus::Unreachable;
  }
  return PlanStatus::Ok;
}

/// Why the goal has no valid configuration (in the mode asked), or empty when it has one;
/// `candidates` are the planner's goal candidates of it, the restricted band allowed.
std::string goal_problem(const planning::Planner& paths, const PlanQuery& query,
                         const std::vector<planning::GoalCandidate>& candidates) {
  const std::string where = "goal " + point(query.goal.x(), query.goal.y(), "m");
  const auto solutions = paths.five_bar().inverse_all(query.goal);
  if (std::none_of(solutions.begin(), solutions.end(), [](const auto& s) { return s.valid; })) {
    return where + " is out of reach of the robot";
  }
  const workspace::ObstacleField& obstacles = paths.checker().obstacles();
  if (const auto hit = obstacles.tool_hit(query.goal)) {
    return where + " is inside obstacle '" + obstacles.set().obstacles[*hit].name + "'";
  }
  if (candidates.empty()) {
    return where +
           ": every configuration that reaches it is blocked (interference, obstacle or a mode "
           "the robot does not allow)";
  }
  if (query.goal_mode && std::none_of(candidates.begin(), candidates.end(),
                                      [&](const auto& c) { return c.mode == *query.goal_mode; })) {
    return where + " has no valid configuration in working mode " +
           std::string(model::to_string(*query.goal_mode));
  }
  return {};
}

ValidationOptions validation_options(const Context& context, const StartCandidate& start,
                                     Method method, bool jerk_limited, bool allow_restricted) {
  ValidationOptions options;
  options.allow_restricted = allow_restricted;
  options.limits = context.limits;
  options.restricted = context.dynamics.robot().restricted;
  options.dynamic_acceleration = uses_dynamic_model(method);
  // A jerk limit the client gives binds every method, not only the jerk-limited ones.
  options.check_jerk = jerk_limited || context.query.limits.jerk_set();
  options.start = start.q;
  options.goal_tool = context.query.cartesian_path.empty() ? context.query.goal
                                                           : context.query.cartesian_path.back();
  options.tool_tolerance = 1e-6;
  return options;
}

/// Samples and validates what a method timed for an attempt (with the limits it was timed to);
/// `outcome` records how it went.
Found finish(const Context& context, const Attempt& attempt, const Motion& motion,
             bool jerk_limited, bool restricted, CandidateOutcome& outcome) {
  const ValidationOptions options =
      validation_options(context, attempt.start, attempt.method, jerk_limited, restricted);
  SampleResult sampled =
      sample(motion, attempt.method, context.query.sample_period, context.dynamics);
  if (!sampled.ok) {
    if (sampled.over_cap) context.over_cap = sampled.message;
    outcome.message = sampled.message;
    return std::nullopt;
  }
  ValidationReport report =
      validate_trajectory(sampled.trajectory, context.dynamics, context.paths.checker(), options);
  if (!report.ok()) {
    outcome.message = report.message;
    outcome.violation = report.where.reason;
    return std::nullopt;
  }
  outcome.valid = true;
  outcome.duration = sampled.trajectory.duration();
  return std::pair{std::move(sampled.trajectory), std::move(report)};
}

/// Straight line in joint space, first with the full set avoiding the restricted band, then,
/// if the line enters the band, with the restricted set (thesis 7.3.1).
Found straight_line(const Context& context, const Attempt& attempt, CandidateOutcome& outcome) {
  const Joints& from = attempt.start.q;
  const Joints& to = attempt.path.goal.q;
  if (!planning::segment_passable(context.paths.map(), from, to, true)) {
    outcome.message = "the straight line crosses blocked cells";
    return std::nullopt;
  }
  const bool smooth = attempt.method == Method::StraightLineSmooth;
  const bool restricted = !planning::segment_passable(context.paths.map(), from, to, false);
  const JointConstraints set = context.set_for(restricted);
  const StraightLine motion(
      from, to, set.max_velocity, set.max_acceleration_kinematic, set.max_jerk,
      smooth ? StraightLine::Shape::Smoothed : StraightLine::Shape::Trapezoid);
  return finish(context, attempt, motion, smooth, restricted, outcome);
}

/// Splits every segment into equal parts no longer than `step` [rad] on either joint: the
/// NLP gets knots along long straight segments to shape the velocity profile on.
std::vector<Joints> resampled(const std::vector<Joints>& waypoints, double step) {
  std::vector<Joints> dense;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Joints delta = waypoints[i + 1] - waypoints[i];
    const int parts = std::max(1, static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / step)));
    for (int k = 0; k < parts; ++k)
      dense.push_back(waypoints[i] + (static_cast<double>(k) / parts) * delta);
  }
  dense.push_back(waypoints.back());
  return dense;
}

/// Cubic splines through the A* waypoints timed by the NLP (thesis 6.6.4); when the spline
/// strays into a blocked cell between waypoints, again through twice as many points.
Found nlp_on_path(const Context& context, const Attempt& attempt, CandidateOutcome& outcome) {
  const PathCandidate& path = attempt.path;
  const JointConstraints set = context.set_for(path.restricted);
  constexpr double kKnotStep = 1.0;  // [rad]
  std::vector<Joints> waypoints = resampled(path.waypoints, kKnotStep);
  constexpr int kRefinements = 3;
  for (int round = 0; round < kRefinements && !context.out_of_time(); ++round) {
    const TimingResult timed = time_fixed_path(waypoints, kinematic_limits(set));
    if (timed.status != TimingStatus::Ok) {
      outcome.message = timed.message;
      return std::nullopt;
    }
    Found result = finish(context, attempt, *timed.motion, true, path.restricted, outcome);
    if (result || outcome.violation != Violation::Interference) return result;
    waypoints = with_midpoints(waypoints);
  }
  return std::nullopt;
}

/// Random cubic splines (thesis 6.6.1, 6.6.2): free via points, or via points on the A* path;
/// the A* points are injected when the search stalls. Timed with the dynamic model.
Found random_splines(const Context& context, const Attempt& attempt, CandidateOutcome& outcome) {
  const PathCandidate& path = attempt.path;
  if (path.restricted) {
    outcome.message = "the path crosses the restricted band, which the spline search avoids";
    return std::nullopt;
  }
  RandomSplineOptions options;
  options.seed = context.query.seed;
  options.sample_period = context.query.sample_period;
  const bool fixed_path = attempt.method == Method::RandomSplinesFixed;
  const std::vector<Joints> stall_points(path.waypoints.begin() + 1, path.waypoints.end() - 1);
  const RandomSplineResult found = plan_random_splines(
      context.dynamics, context.paths.checker(), attempt.start.q, path.goal.q, context.limits,
      fixed_path ? &path.waypoints : nullptr, stall_points, context.termination, options);
  if (found.status != RandomSplineStatus::Ok) {
    outcome.message = found.message;
    return std::nullopt;
  }
  return finish(context, attempt, *found.motion, false, false, outcome);
}

/// The motion the time-optimal search timed along the attempt's path (it times every start and
/// goal candidate at once, time_optimal.hpp). The jerk is bounded (and validated) when the
/// request gives a jerk limit.
Found time_optimal_on_path(const Context& context, const Attempt& attempt,
                           CandidateOutcome& outcome) {
  if (attempt.path.timed == nullptr) {
    outcome.message = "the time-optimal search timed no motion on this path";
    return std::nullopt;
  }
  const bool jerk_limited = context.query.limits.jerk_set();
  return finish(context, attempt, *attempt.path.timed, jerk_limited, attempt.path.restricted,
                outcome);
}

/// The spline through the Cartesian path's joint waypoints, timed by TOPP-RA under the velocity,
/// "with dynamics" acceleration, torque and jerk limits (thesis 7.2.6).
Found topp_on_cartesian_path(const Context& context, const Attempt& attempt,
                             CandidateOutcome& outcome) {
  const std::vector<Joints>& waypoints = attempt.path.waypoints;
  if (waypoints.size() < 2) {
    outcome.message = "the Cartesian path does not move";
    return std::nullopt;
  }
  ToppLimits limits = topp_limits(context.limits);
  limits.jerk = context.limits.max_jerk;
  ToppOptions timing;
  timing.sample_period = context.query.sample_period;
  timing.friction = context.dynamics.friction();
  const ToppResult timed = parameterize(JointPath(waypoints), context.dynamics, limits, timing);
  if (!timed.ok()) {
    outcome.message = "cartesian path: " + timed.message;
    return std::nullopt;
  }
  return finish(context, attempt, *timed.motion, true, false, outcome);
}

/// The method of an attempt, on it: every method has this one shape.
Found solve(const Context& context, const Attempt& attempt, CandidateOutcome& outcome) {
  switch (attempt.method) {
    case Method::StraightLine:
    case Method::StraightLineSmooth:
      return straight_line(context, attempt, outcome);
    case Method::NlpFixed:
      return nlp_on_path(context, attempt, outcome);
    case Method::RandomSplines:
    case Method::RandomSplinesFixed:
      return random_splines(context, attempt, outcome);
    case Method::TimeOptimal:
      return time_optimal_on_path(context, attempt, outcome);
    case Method::CartesianPath:
      return topp_on_cartesian_path(context, attempt, outcome);
  }
  outcome.message = "not a method";
  return std::nullopt;
}

/// Solves an attempt, records how it went in `outcome` and keeps its trajectory in `best` when it
/// is the first or the fastest; true when it is valid.
bool try_attempt(const Context& context, const Attempt& attempt, Found& best,
                 PlanOutcome& outcome) {
  CandidateOutcome tried{
      attempt.method, attempt.start.mode, attempt.path.goal.mode, false, 0.0, ""};
  Found result = solve(context, attempt, tried);
  const bool valid = result.has_value();
  if (result && (!best || result->first.duration() < best->first.duration())) {
    best = std::move(result);
    outcome.start_mode = attempt.start.mode;
    outcome.goal_mode = attempt.path.goal.mode;
  }
  outcome.candidates.push_back(std::move(tried));
  return valid;
}

/// Goal candidates with their paths: avoiding the restricted band where a path exists, through
/// it (and then with the restricted set) otherwise.
std::vector<PathCandidate> path_candidates(const Context& context, const StartCandidate& start,
                                           std::string& message) {
  std::vector<PathCandidate> candidates;
  for (const bool restricted : {false, true}) {
    const planning::PlanResult plans =
        context.paths.plan({start.q, context.query.goal, restricted});
    if (plans.status == planning::Status::InvalidRequest ||
        plans.status == planning::Status::Unreachable) {
      if (!restricted || candidates.empty()) message = plans.message;
      continue;
    }
    for (const planning::CandidatePlan& plan : plans.candidates) {
      if (context.query.goal_mode && plan.goal.mode != *context.query.goal_mode) continue;
      const bool known = std::any_of(
          candidates.begin(), candidates.end(),
          [&](const PathCandidate& c) { return c.goal.q == plan.goal.q && !c.waypoints.empty(); });
      if (known) continue;
      const bool reached = plan.path.status == planning::Status::Ok;
      candidates.push_back(
          {plan.goal, reached ? plan.path.waypoints : std::vector<Joints>{}, restricted});
    }
  }
  // Shortest paths first: the path-based methods only time the kShortestPaths best of them.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const PathCandidate& a, const PathCandidate& b) {
                     const auto length = [](const PathCandidate& c) {
                       return c.waypoints.empty() ? std::numeric_limits<double>::infinity()
                                                  : planning::path_length(c.waypoints);
                     };
                     return length(a) < length(b);
                   });
  // A candidate found unreachable without the band and reachable through it is kept once.
  std::erase_if(candidates, [&](const PathCandidate& c) {
    return c.waypoints.empty() &&
           std::any_of(candidates.begin(), candidates.end(), [&](const PathCandidate& o) {
             return o.goal.q == c.goal.q && !o.waypoints.empty();
           });
  });
  return candidates;
}

/// The joint waypoints that follow query.cartesian_path in the start's working mode (no mode
/// change), from the start point: the start is prepended when the path does not begin there. Empty
/// with `message` when the inverse kinematics fails.
std::optional<PathCandidate> cartesian_candidate(const Context& context,
                                                 const StartCandidate& start,
                                                 std::string& message) {
  const auto& kinematics = context.dynamics.kinematics();
  std::vector<Vec2> points = context.query.cartesian_path;
  const Vec2 start_tool = *kinematics.direct(start.q);
  if ((points.front() - start_tool).norm() > 1e-9) points.insert(points.begin(), start_tool);
  const CartesianWaypoints joints = cartesian_waypoints(kinematics, points, start.mode);
  if (!joints.ok()) {
    message = joints.message;
    return std::nullopt;
  }
  // The waypoints are unwrapped from the first IK solution: shift them onto the start. Repeated
  // points are dropped (the path needs distinct consecutive points).
  const Joints shift = start.q - joints.waypoints.front();
  PathCandidate path{{start.mode, {}, joints.waypoints.back() + shift}, {}, false};
  for (const Joints& q : joints.waypoints) {
    if (path.waypoints.empty() || (q + shift - path.waypoints.back()).norm() > 1e-9) {
      path.waypoints.push_back(q + shift);
    }
  }
  return path;
}

/// Follows query.cartesian_path (thesis 7.2.6) from each start, in its working mode; the fastest
/// valid trajectory is kept in `best`.
void try_cartesian_path(const Context& context, const std::vector<StartCandidate>& starts,
                        Found& best, PlanOutcome& outcome) {
  for (const StartCandidate& start : starts) {
    std::string message;
    if (const std::optional<PathCandidate> path = cartesian_candidate(context, start, message)) {
      try_attempt(context, {Method::CartesianPath, start, *path}, best, outcome);
    } else {
      outcome.candidates.push_back(
          {Method::CartesianPath, start.mode, start.mode, false, 0.0, std::move(message)});
    }
  }
}

/// Time-optimal parameterization on optimized paths (time_optimal.hpp) over every start and goal
/// candidate, avoiding the restricted band, or through it (and then with the restricted set) when
/// no path avoids it. The search hands its results to the validator as it finishes them, fastest
/// first; the fastest valid one is kept in `best`.
void try_time_optimal(const Context& context, const std::vector<StartCandidate>& starts,
                      Found& best, PlanOutcome& outcome) {
  std::vector<Joints> start_joints;
  for (const StartCandidate& start : starts) start_joints.push_back(start.q);
  for (const bool restricted : {false, true}) {
    std::vector<planning::GoalCandidate> goals =
        context.paths.goal_candidates(context.query.goal, restricted);
    if (context.query.goal_mode) {
      std::erase_if(goals, [&](const planning::GoalCandidate& g) {
        return g.mode != *context.query.goal_mode;
      });
    }
    const JointConstraints set = context.set_for(restricted);
    TimeOptimalOptions options;
    options.sample_period = context.query.sample_period;
    options.friction = context.dynamics.friction();
    if (context.query.limits.jerk_set()) options.max_jerk = set.max_jerk;
    // The first level always runs; every later one has more than one point.
    if (context.query.search == ShapeSearch::Quick) options.max_via_points = 1;
    bool valid = false;
    const auto validate = [&](const TimeOptimalCandidate& candidate) {
      const PathCandidate timed{candidate.goal, candidate.points, restricted,
                                candidate.timing.motion ? &*candidate.timing.motion : nullptr};
      const Attempt attempt{Method::TimeOptimal, starts[candidate.start], timed};
      const bool taken = try_attempt(context, attempt, best, outcome);
      valid = valid || taken;
      return taken;
    };
    const TimeOptimalResult found =
        plan_time_optimal(context.dynamics, context.paths, start_joints, goals, set, restricted,
                          context.termination, options, validate);
    outcome.topp_runs += found.evaluations;
    if (valid) return;
    if (found.status == TimeOptimalStatus::Ok || context.out_of_time()) break;
  }
}

/// Shortest time any path from `start` to `goal` can take under the limits `set` holds a method
/// to (rest to rest, the joint that moves the most) [s].
double method_bound(const JointConstraints& set, Method method, const Joints& start,
                    const Joints& goal) {
  const Eigen::Vector2d& acceleration =
      uses_dynamic_model(method) ? set.max_acceleration_dynamic : set.max_acceleration_kinematic;
  return rest_to_rest_bound(goal - start, set.max_velocity, acceleration);
}

/// Why every motion from the admission's starts to `goals` would break the caps of limits.hpp,
/// from the rest-to-rest bound to the nearest goal candidate under the request's limits (a motion
/// timed with the restricted set instead fails them outside the band); empty when one may keep
/// within the caps.
std::string predicted_size_problem(const Admission& admission,
                                   const std::vector<planning::GoalCandidate>& goals) {
  const JointConstraints& set = admission.limits;
  const Eigen::Vector2d acceleration =
      set.max_acceleration_kinematic.cwiseMax(set.max_acceleration_dynamic);
  double shortest = std::numeric_limits<double>::infinity();
  for (const planning::GoalCandidate& goal : goals) {
    for (const StartCandidate& start : admission.starts) {
      shortest =
          std::min(shortest, rest_to_rest_bound(goal.q - start.q, set.max_velocity, acceleration));
    }
  }
  if (!std::isfinite(shortest)) return {};  // no goal candidate: the methods say why
  return size_problem(shortest, admission.query.sample_period,
                      "with these limits the motion lasts at least");
}

/// Path-based methods time the paths to this many goal candidates per start, shortest first.
constexpr std::size_t kShortestPaths = 3;

constexpr std::array<Method, 6> kAvailable{Method::TimeOptimal,        Method::StraightLine,
                                           Method::StraightLineSmooth, Method::NlpFixed,
                                           Method::RandomSplines,      Method::RandomSplinesFixed};

std::vector<Method> methods_to_try(const PlanQuery& query) {
  if (query.method) return {*query.method};
  return {kAvailable.begin(), kAvailable.end()};
}

/// Every check of TrajectoryPlanner::admit, in order; fills `admission` and returns its status.
PlanStatus judge(const dynamics::DynamicModel& dynamics, const planning::Planner& paths,
                 Admission& admission) {
  const PlanQuery& query = admission.query;
  const model::RobotModel& robot = dynamics.robot();
  std::string& message = admission.message;
  if (message = check_fields(query); !message.empty()) return PlanStatus::InvalidRequest;
  if (message = apply_overrides(query.limits, robot, admission.limits); !message.empty()) {
    return PlanStatus::InvalidRequest;
  }
  if (query.goal_mode && !robot.allows(*query.goal_mode)) {
    message = "goal_mode " + std::string(model::to_string(*query.goal_mode)) +
              " is not a mode of robot " + robot.name;
    return PlanStatus::InvalidRequest;
  }
  if (query.method == Method::CartesianPath && query.cartesian_path.empty()) {
    message = "method cartesian follows a Cartesian path and none is given";
    return PlanStatus::InvalidRequest;
  }
  if (!query.cartesian_path.empty() && query.method && *query.method != Method::CartesianPath) {
    message = "a Cartesian path is followed by its own method";
    return PlanStatus::InvalidRequest;
  }
  if (const PlanStatus status = start_candidates(dynamics, paths, query, admission.starts, message);
      status != PlanStatus::Ok) {
    return status;
  }
  if (!query.cartesian_path.empty()) return PlanStatus::Ok;  // its size is known once it is timed
  const std::vector<planning::GoalCandidate> goals = paths.goal_candidates(query.goal, true);
  if (message = goal_problem(paths, query, goals); !message.empty()) return PlanStatus::Unreachable;
  if (message = predicted_size_problem(admission, goals); !message.empty()) {
    return PlanStatus::InvalidRequest;
  }
  return PlanStatus::Ok;
}

}  // namespace

std::string limit_name(const char* name, const Eigen::Vector2d& values, int joint) {
  const bool one_value = values[0] == values[1] || (std::isnan(values[0]) && std::isnan(values[1]));
  return std::string("limits.") + name +
         (one_value ? "" : " of motor " + std::to_string(joint + 1));
}

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Ok:
      return "ok";
    case PlanStatus::InvalidRequest:
      return "invalid_request";
    case PlanStatus::Unreachable:
      return "unreachable";
    case PlanStatus::NoPath:
      return "no_path";
    case PlanStatus::Timeout:
      return "timeout";
    case PlanStatus::InternalError:
      return "internal_error";
  }
  return "internal_error";
}

std::string_view to_string(ShapeSearch search) {
  return search == ShapeSearch::Quick ? "quick" : "thorough";
}

std::optional<ShapeSearch> parse_shape_search(std::string_view name) {
  for (const ShapeSearch search : {ShapeSearch::Thorough, ShapeSearch::Quick}) {
    if (to_string(search) == name) return search;
  }
  return std::nullopt;
}

TrajectoryPlanner::TrajectoryPlanner(const model::RobotModel& robot,
                                     workspace::MapOptions environment)
    : dynamics_(robot), paths_(kinematics::FiveBar(robot), std::move(environment)) {}

TrajectoryPlanner::TrajectoryPlanner(const model::RobotModel& robot, workspace::JointMap map,
                                     const workspace::ObstacleSet& obstacles)
    : dynamics_(robot), paths_(kinematics::FiveBar(robot), std::move(map), obstacles) {}

Admission TrajectoryPlanner::admit(PlanQuery query) const {
  Admission admission;
  admission.query = std::move(query);
  admission.status = judge(dynamics_, paths_, admission);
  if (!admission.ok()) admission.starts.clear();
  return admission;
}

PlanOutcome TrajectoryPlanner::plan(const PlanQuery& query) const {
  const auto started = Clock::now();
  const Termination termination = Termination::after(query.timeout);
  PlanOutcome outcome = plan(admit(query), termination);
  outcome.planning_time = std::chrono::duration<double>(Clock::now() - started).count();
  return outcome;
}

PlanOutcome TrajectoryPlanner::plan(const Admission& admission,
                                    const Termination& termination) const {
  const auto started = Clock::now();
  PlanOutcome outcome;
  const auto finish_with = [&](PlanStatus status, std::string message) {
    outcome.status = status;
    outcome.message = std::move(message);
    outcome.planning_time = std::chrono::duration<double>(Clock::now() - started).count();
    return outcome;
  };
  if (!admission.ok()) return finish_with(admission.status, admission.message);
  const PlanQuery& query = admission.query;
  const Context context{query, dynamics_, paths_, admission.limits, termination, {}};
  std::vector<StartCandidate> starts = admission.starts;
  std::string message;

  Found best;
  bool any_goal = !query.cartesian_path.empty();
  if (!query.cartesian_path.empty()) {
    try_cartesian_path(context, starts, best, outcome);
    starts.clear();
  }
  std::vector<Method> methods = methods_to_try(query);
  if (query.cartesian_path.empty() && std::erase(methods, Method::TimeOptimal) > 0) {
    try_time_optimal(context, starts, best, outcome);
    any_goal = best.has_value();
    // AUTO: the random splines are held to the same limits as the time-optimal method, which
    // beats them on every move measured (tests, bench thesis); they run only when it found nothing.
    if (best && !query.method) {
      std::erase_if(methods, [](Method m) {
        return m == Method::RandomSplines || m == Method::RandomSplinesFixed;
      });
    }
  }
  // Once a trajectory is known, a method runs only where its lower bound could beat it (with the
  // restricted set where the method would cross the restricted band).
  const auto could_beat = [&](Method method, const Joints& from, const Joints& to,
                              bool restricted) {
    return !best ||
           method_bound(context.set_for(restricted), method, from, to) < best->first.duration();
  };
  for (const StartCandidate& start : starts) {
    if (best) {
      // Goal candidates outside the band may be reached without it; those inside only with it.
      const auto free_goals = paths_.goal_candidates(query.goal, false);
      const auto all_goals = paths_.goal_candidates(query.goal, true);
      const auto worth_it = [&](const std::vector<planning::GoalCandidate>& goals,
                                bool restricted) {
        return std::any_of(goals.begin(), goals.end(), [&](const planning::GoalCandidate& g) {
          return std::any_of(methods.begin(), methods.end(),
                             [&](Method m) { return could_beat(m, start.q, g.q, restricted); });
        });
      };
      const bool start_free =
          paths_.checker().verdict(start.q).state == kinematics::CellState::Free;
      if (!worth_it(free_goals, !start_free) && !worth_it(all_goals, true)) continue;
    }
    const std::vector<PathCandidate> paths = path_candidates(context, start, message);
    for (std::size_t rank = 0; rank < paths.size(); ++rank) {
      const PathCandidate& path = paths[rank];
      any_goal = true;
      for (const Method method : methods) {
        if (context.out_of_time()) break;
        const bool needs_path =
            method != Method::StraightLine && method != Method::StraightLineSmooth;
        const bool restricted =
            needs_path ? path.restricted
                       : !planning::segment_passable(map(), start.q, path.goal.q, false);
        if (!could_beat(method, start.q, path.goal.q, restricted)) continue;
        if (needs_path && (path.waypoints.empty() || rank >= kShortestPaths)) {
          outcome.candidates.push_back({method, start.mode, path.goal.mode, false, 0.0,
                                        path.waypoints.empty()
                                            ? "no path to this goal candidate"
                                            : "not among the shortest paths timed"});
          continue;
        }
        try_attempt(context, {method, start, path}, best, outcome);
      }
    }
  }
  if (best) {
    outcome.method = best->first.method;
    outcome.trajectory = std::move(best->first);
    outcome.validation = std::move(best->second);
    return finish_with(PlanStatus::Ok,
                       context.out_of_time() ? "timed out: best trajectory so far" : "");
  }
  if (!context.over_cap.empty()) return finish_with(PlanStatus::InvalidRequest, context.over_cap);
  if (context.out_of_time())
    return finish_with(PlanStatus::Timeout, "no valid trajectory within the timeout");
  if (!query.cartesian_path.empty()) {
    return finish_with(PlanStatus::Unreachable,
                       "no working mode follows the Cartesian path: " +
                           (outcome.candidates.empty() ? std::string("no start")
                                                       : outcome.candidates.front().message));
  }
  if (!any_goal) {
    return finish_with(
        PlanStatus::Unreachable,
        message.empty() ? "no goal candidate in the requested working mode" : message);
  }
  return finish_with(PlanStatus::NoPath,
                     "no method found a valid trajectory to any goal candidate");
}

}  // namespace fivebar::trajectory
