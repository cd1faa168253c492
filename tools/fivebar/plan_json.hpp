// The JSON of a plan, shared by `fivebar plan` (through the services) and `fivebar plan --offline`.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::cli {

/// What `fivebar plan --json` prints, whoever planned (SI units).
struct PlanSummary {
  std::string status;  ///< ok, invalid_request, unreachable, no_path, timeout, internal_error, busy
  std::string message;
  std::string method;      ///< trajectory::to_string of the method, or auto
  std::string start_mode;  ///< "-+" ..., or any
  std::string goal_mode;
  double duration = 0.0;       ///< [s]
  double planning_time = 0.0;  ///< [s]
  std::span<const trajectory::TrajectoryPoint> points;
};

/// {"status", "message", "method", "duration", "start_mode", "goal_mode", "planning_time",
///  "points": [{"t", "q", "qd", "qdd", "tau"}, ...]}.
nlohmann::json plan_outcome_json(const PlanSummary& plan);

/// The points of a document in that format (a plan whose status, when given, is "ok"). JSON has
/// no NaN: a null number (what a NaN is written as) reads as NaN, for the executor to refuse.
/// Throws UsageError naming the point and the field that is missing or not a number, or a first
/// time that is not 0.
std::vector<trajectory::TrajectoryPoint> points_from_plan_json(const nlohmann::json& document);

/// Largest trajectory file read [bytes]: a plan of MAX_TRAJECTORY_POINTS points is about 24 MB as
/// plan --json writes it, 42 MB indented by 2 and 57 MB by 4.
inline constexpr std::uintmax_t kMaxTrajectoryFileBytes = std::uintmax_t{64} << 20;

/// The points of a file in that format. Throws UsageError naming the file: larger than
/// kMaxTrajectoryFileBytes (before it is read), not JSON, more than MAX_TRAJECTORY_POINTS points
/// (while it is read, before the first point beyond), or what points_from_plan_json refuses.
std::vector<trajectory::TrajectoryPoint> points_from_plan_file(const std::string& file);

/// The points of the text of a file named `name`: what points_from_plan_file refuses once the file
/// is read (the points counted before a document is built).
std::vector<trajectory::TrajectoryPoint> points_from_plan_text(const std::string& text,
                                                               const std::string& name);

}  // namespace fivebar::cli
