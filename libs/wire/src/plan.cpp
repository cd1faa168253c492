#include "fivebar/wire/plan.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <optional>
#include <utility>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/limits.h"
#include "fivebar/trajectory/limits.hpp"
#include "fivebar/wire/execution.hpp"
#include "fivebar/workspace/grid.hpp"

namespace fivebar::wire {

// The contract's caps (idl/fivebar/limits.idl) are the libraries' own.
static_assert(fivebar_limits_MAX_TRAJECTORY_POINTS == trajectory::kMaxTrajectoryPoints);
static_assert(fivebar_limits_MAX_PLAN_DURATION == trajectory::kMaxPlanDuration);
static_assert(fivebar_limits_MAX_CARTESIAN_PATH_POINTS ==
              trajectory::PlanQuery::kMaxCartesianPoints);

namespace {

using trajectory::Method;

constexpr std::array<std::pair<fivebar_PlanMethod, Method>, 7> kMethods{{
    {fivebar_METHOD_TIME_OPTIMAL, Method::TimeOptimal},
    {fivebar_METHOD_RANDOM_SPLINES, Method::RandomSplines},
    {fivebar_METHOD_RANDOM_SPLINES_FIXED, Method::RandomSplinesFixed},
    {fivebar_METHOD_NLP_FIXED, Method::NlpFixed},
    {fivebar_METHOD_STRAIGHT_LINE, Method::StraightLine},
    {fivebar_METHOD_STRAIGHT_LINE_SMOOTH, Method::StraightLineSmooth},
    {fivebar_METHOD_CARTESIAN_PATH, Method::CartesianPath},
}};

constexpr std::array<std::pair<fivebar_WorkingMode, model::WorkingMode>, 4> kModes{{
    {fivebar_WM_MINUS_MINUS, model::WorkingMode::MinusMinus},
    {fivebar_WM_MINUS_PLUS, model::WorkingMode::MinusPlus},
    {fivebar_WM_PLUS_MINUS, model::WorkingMode::PlusMinus},
    {fivebar_WM_PLUS_PLUS, model::WorkingMode::PlusPlus},
}};

constexpr std::array<std::pair<fivebar_PlanSearch, trajectory::ShapeSearch>, 2> kSearches{{
    {fivebar_SEARCH_THOROUGH, trajectory::ShapeSearch::Thorough},
    {fivebar_SEARCH_QUICK, trajectory::ShapeSearch::Quick},
}};

/// An enum field's number as it came, read without loading it as the enum: a foreign client may
/// send one outside it.
template <class Enum>
std::int32_t number_of(const Enum& field) {
  static_assert(sizeof(Enum) == sizeof(std::int32_t));
  std::int32_t number = 0;
  std::memcpy(&number, &field, sizeof number);
  return number;
}

/// The library's value of the enum field `field` in `table`, nullopt when the table has none.
template <class Wire, class Value, std::size_t N>
std::optional<Value> from_wire(const std::array<std::pair<Wire, Value>, N>& table,
                               const Wire& field) {
  const std::int32_t number = number_of(field);
  for (const auto& [key, value] : table) {
    if (static_cast<std::int32_t>(key) == number) return value;
  }
  return std::nullopt;
}

/// The name (to_string) of the library's value of the enum field `field` in `table`, "unknown"
/// when the table has none.
template <class Wire, class Value, std::size_t N>
std::string_view name_in(const std::array<std::pair<Wire, Value>, N>& table, const Wire& field) {
  const std::optional<Value> value = from_wire(table, field);
  return value ? to_string(*value) : std::string_view("unknown");
}

/// The wire value of the library's value named `name` in `table`, nullopt when none is.
template <class Wire, class Value, std::size_t N>
std::optional<Wire> wire_named(const std::array<std::pair<Wire, Value>, N>& table,
                               std::string_view name) {
  for (const auto& [wire, value] : table) {
    if (to_string(value) == name) return wire;
  }
  return std::nullopt;
}

/// The wire value of the library's `value` in `table`, `otherwise` when the table has none.
template <class Wire, class Value, std::size_t N>
Wire to_wire(const std::array<std::pair<Wire, Value>, N>& table, const Value& value,
             Wire otherwise) {
  for (const auto& [wire, entry] : table) {
    if (entry == value) return wire;
  }
  return otherwise;
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

RequestCheck invalid(std::string message) {
  RequestCheck check;
  check.status = fivebar_PLAN_INVALID_REQUEST;
  check.message = std::move(message);
  return check;
}

}  // namespace

std::string_view status_name(fivebar_PlanStatus status) noexcept {
  switch (status) {
    case fivebar_PLAN_OK:
      return "ok";
    case fivebar_PLAN_INVALID_REQUEST:
      return "invalid_request";
    case fivebar_PLAN_UNREACHABLE:
      return "unreachable";
    case fivebar_PLAN_NO_PATH:
      return "no_path";
    case fivebar_PLAN_TIMEOUT:
      return "timeout";
    case fivebar_PLAN_INTERNAL_ERROR:
      return "internal_error";
    case fivebar_PLAN_BUSY:
      return "busy";
  }
  return "unknown";
}

fivebar_PlanStatus status_to_wire(trajectory::PlanStatus status) noexcept {
  switch (status) {
    case trajectory::PlanStatus::Ok:
      return fivebar_PLAN_OK;
    case trajectory::PlanStatus::InvalidRequest:
      return fivebar_PLAN_INVALID_REQUEST;
    case trajectory::PlanStatus::Unreachable:
      return fivebar_PLAN_UNREACHABLE;
    case trajectory::PlanStatus::NoPath:
      return fivebar_PLAN_NO_PATH;
    case trajectory::PlanStatus::Timeout:
      return fivebar_PLAN_TIMEOUT;
    case trajectory::PlanStatus::InternalError:
      return fivebar_PLAN_INTERNAL_ERROR;
  }
  return fivebar_PLAN_INTERNAL_ERROR;
}

std::string_view method_name(fivebar_PlanMethod method) noexcept {
  if (number_of(method) == fivebar_METHOD_AUTO) return "auto";
  return name_in(kMethods, method);
}

fivebar_PlanMethod method_to_wire(std::optional<trajectory::Method> method) noexcept {
  return method ? to_wire(kMethods, *method, fivebar_METHOD_AUTO) : fivebar_METHOD_AUTO;
}

std::optional<fivebar_PlanMethod> parse_method_name(std::string_view name) noexcept {
  if (name == "auto") return fivebar_METHOD_AUTO;
  return wire_named(kMethods, name);
}

std::string_view mode_name(fivebar_WorkingMode mode) noexcept {
  if (number_of(mode) == fivebar_WM_ANY) return "any";
  return name_in(kModes, mode);
}

fivebar_WorkingMode mode_to_wire(std::optional<model::WorkingMode> mode) noexcept {
  return mode ? to_wire(kModes, *mode, fivebar_WM_ANY) : fivebar_WM_ANY;
}

std::optional<fivebar_WorkingMode> parse_mode_name(std::string_view name) noexcept {
  if (name == "any") return fivebar_WM_ANY;
  return wire_named(kModes, name);
}

std::string_view search_name(fivebar_PlanSearch search) noexcept {
  return name_in(kSearches, search);
}

std::optional<fivebar_PlanSearch> parse_search_name(std::string_view name) noexcept {
  return wire_named(kSearches, name);
}

fivebar_MotionLimits limits_to_wire(const trajectory::LimitOverrides& overrides) noexcept {
  fivebar_MotionLimits limits{};
  for (const MotionLimitField& field : kMotionLimitFields) {
    const Eigen::Vector2d& joints = overrides.*field.overrides;
    (limits.*field.wire)[0] = joints[0];
    (limits.*field.wire)[1] = joints[1];
  }
  return limits;
}

kinematics::Joints start_in_search_range(const kinematics::Joints& q) {
  if (workspace::GridSpec{}.in_search_range(q)) return q;
  constexpr double kTurn = 2.0 * std::numbers::pi;
  return q - kTurn * (q / kTurn).array().round().matrix();
}

RequestCheck query_from_request(const fivebar_PlanRequest& request, const model::RobotModel& robot,
                                const RequestDefaults& defaults,
                                const std::optional<kinematics::Joints>& current) {
  RequestCheck check;
  trajectory::PlanQuery& query = check.query;
  if (request.start_from_current && !current) {
    return invalid("start_from_current: no live joint state of robot " + robot.name +
                   " from fivebar-execd on fivebar/joint_state_monitor; give start_position");
  }
  const kinematics::Joints start =
      request.start_from_current
          ? start_in_search_range(*current)
          : kinematics::Joints{request.start_position[0], request.start_position[1]};
  if (!start.allFinite()) return invalid("start_position is not finite");
  query.start_joints = start;
  if (!std::isfinite(request.goal.x) || !std::isfinite(request.goal.y))
    return invalid("goal is not finite");
  query.goal = {request.goal.x, request.goal.y};

  if (number_of(request.goal_mode) != fivebar_WM_ANY) {
    query.goal_mode = from_wire(kModes, request.goal_mode);
    if (!query.goal_mode)
      return invalid("goal_mode " + std::to_string(number_of(request.goal_mode)) + " is unknown");
  }
  if (number_of(request.method) != fivebar_METHOD_AUTO) {
    query.method = from_wire(kMethods, request.method);
    if (!query.method)
      return invalid("method " + std::to_string(number_of(request.method)) + " is unknown");
  }
  const std::optional<trajectory::ShapeSearch> search = from_wire(kSearches, request.search);
  if (!search)
    return invalid("search " + std::to_string(number_of(request.search)) + " is unknown");
  query.search = *search;

  // Per joint: [0] motor 1, [1] motor 2. Negative values and values above the robot's are the
  // planner's to refuse (TrajectoryPlanner::admit), with the CLI's messages.
  for (const MotionLimitField& field : kMotionLimitFields) {
    const double(&values)[2] = request.limits.*field.wire;
    Eigen::Vector2d& joints = query.limits.*field.overrides;
    joints = Eigen::Vector2d(values[0], values[1]);
    for (int j = 0; j < 2; ++j) {
      if (!std::isfinite(values[j]))
        return invalid(trajectory::limit_name(field.name, joints, j) + " is not finite");
    }
  }

  const std::uint32_t path_points = request.cartesian_path._length;
  if (path_points > trajectory::PlanQuery::kMaxCartesianPoints) {
    return invalid("cartesian_path has " + std::to_string(path_points) + " points, at most " +
                   std::to_string(trajectory::PlanQuery::kMaxCartesianPoints));
  }
  for (std::uint32_t i = 0; i < path_points; ++i) {
    const fivebar_Point2& p = request.cartesian_path._buffer[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      return invalid("cartesian_path point " + std::to_string(i) + " is not finite");
    }
    query.cartesian_path.emplace_back(p.x, p.y);
  }

  if (!std::isfinite(request.sample_period)) return invalid("sample_period is not finite");
  query.sample_period =
      request.sample_period == 0.0 ? defaults.sample_period : request.sample_period;
  if (!std::isfinite(request.timeout) || request.timeout < 0.0) {
    return invalid("timeout " + number(request.timeout) + " s is not a finite duration >= 0");
  }
  if (request.timeout > defaults.max_timeout) {
    return invalid("timeout " + number(request.timeout) + " s is above the planner's maximum " +
                   number(defaults.max_timeout) + " s");
  }
  query.timeout = request.timeout == 0.0 ? defaults.timeout : request.timeout;
  query.seed = request.request_id;
  return check;
}

void outcome_to_response(const trajectory::PlanOutcome& outcome, fivebar_PlanResponse& response) {
  response.status = status_to_wire(outcome.status);
  std::string message = outcome.message.substr(0, sizeof response.message - 1);
  dds::assign_string(response.message, message, "message");
  response.method = method_to_wire(outcome.method);
  response.start_mode = mode_to_wire(outcome.start_mode);
  response.goal_mode = mode_to_wire(outcome.goal_mode);
  response.planning_time = outcome.planning_time;
  const auto& points = outcome.status == trajectory::PlanStatus::Ok
                           ? outcome.trajectory.points
                           : std::vector<trajectory::TrajectoryPoint>{};
  response.duration = points.empty() ? 0.0 : points.back().time;
  points_to_wire(points, response.points);
}

std::vector<trajectory::TrajectoryPoint> points_from_response(
    const fivebar_PlanResponse& response) {
  return points_from_wire(response.points);
}

}  // namespace fivebar::wire
