#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "fivebar/model/robot_model.hpp"
#include "fivebar/plan.h"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::wire {

/// "ok", "invalid_request", "unreachable", "no_path", "timeout", "internal_error", "busy".
std::string_view status_name(fivebar_PlanStatus status) noexcept;
fivebar_PlanStatus status_to_wire(trajectory::PlanStatus status) noexcept;

/// "auto" for METHOD_AUTO, else trajectory::to_string of the method; "unknown" out of range.
std::string_view method_name(fivebar_PlanMethod method) noexcept;
fivebar_PlanMethod method_to_wire(std::optional<trajectory::Method> method) noexcept;
/// "auto" parses to METHOD_AUTO; nullopt for an unknown name.
std::optional<fivebar_PlanMethod> parse_method_name(std::string_view name) noexcept;

/// "any" for WM_ANY, else "--", "-+", "+-", "++"; "unknown" out of range.
std::string_view mode_name(fivebar_WorkingMode mode) noexcept;
fivebar_WorkingMode mode_to_wire(std::optional<model::WorkingMode> mode) noexcept;
/// "any" parses to WM_ANY.
std::optional<fivebar_WorkingMode> parse_mode_name(std::string_view name) noexcept;

/// "thorough" or "quick" (trajectory::to_string); "unknown" out of range.
std::string_view search_name(fivebar_PlanSearch search) noexcept;
/// nullopt for an unknown name.
std::optional<fivebar_PlanSearch> parse_search_name(std::string_view name) noexcept;

/// A limit a plan request may set (`fivebar plan --max-velocity ...`): its name, the request's
/// field and the planner's ([0] motor 1, [1] motor 2; 0: the robot's).
struct MotionLimitField {
  const char* name;
  double (fivebar_MotionLimits::*wire)[2];
  Eigen::Vector2d trajectory::LimitOverrides::*overrides;
};
inline constexpr std::array<MotionLimitField, 4> kMotionLimitFields{{
    {"max_velocity", &fivebar_MotionLimits::max_velocity,
     &trajectory::LimitOverrides::max_velocity},
    {"max_acceleration", &fivebar_MotionLimits::max_acceleration,
     &trajectory::LimitOverrides::max_acceleration},
    {"max_jerk", &fivebar_MotionLimits::max_jerk, &trajectory::LimitOverrides::max_jerk},
    {"max_torque", &fivebar_MotionLimits::max_torque, &trajectory::LimitOverrides::max_torque},
}};
/// `overrides` as a request's limits.
fivebar_MotionLimits limits_to_wire(const trajectory::LimitOverrides& overrides) noexcept;

/// Service-side defaults of a request's zero fields.
struct RequestDefaults {
  double timeout = 10.0;        ///< planning time when the request says 0 [s]
  double max_timeout = 600.0;   ///< longest planning time a request may ask [s]
  double sample_period = 1e-3;  ///< when the request says 0 [s]
};

/// A request turned into a query, or the status and message that say what is wrong with it.
struct RequestCheck {
  fivebar_PlanStatus status = fivebar_PLAN_OK;
  std::string message;
  trajectory::PlanQuery query;
  bool ok() const noexcept { return status == fivebar_PLAN_OK; }
};

/// Maps the fields of a request onto a query, refusing only what cannot be mapped: NaN/inf, enums
/// out of range, a path over its cap, a timeout that is negative or above the service's maximum.
/// Everything else (ranges, limits against the robot's, start and goal) is
/// TrajectoryPlanner::admit's; the robot, environment version and planner id are the service's.
/// With start_from_current, the start is `current` (the robot's measured joints, whole turns
/// removed when outside the multi-turn range); none known is an invalid request.
RequestCheck query_from_request(const fivebar_PlanRequest& request, const model::RobotModel& robot,
                                const RequestDefaults& defaults = {},
                                const std::optional<kinematics::Joints>& current = std::nullopt);

/// q when the planners' multi-turn range [-3 pi, 3 pi) holds it, else q with whole turns removed
/// (an executor adds them back: a trajectory starts at the robot modulo 2 pi) [rad].
kinematics::Joints start_in_search_range(const kinematics::Joints& q);

/// Status, message, method, modes, duration, planning time and points of an outcome into a
/// response (the key, planner_id and environment_version are the service's).
void outcome_to_response(const trajectory::PlanOutcome& outcome, fivebar_PlanResponse& response);

/// The points of a response as library trajectory points.
std::vector<trajectory::TrajectoryPoint> points_from_response(const fivebar_PlanResponse& response);

}  // namespace fivebar::wire
