// The JSON of a plan, shared by `fivebar plan` (through the services) and `fivebar plan --offline`.
#pragma once

#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::cli {

/// What `fivebar plan --json` prints, whoever planned (SI units).
struct PlanSummary {
  std::string status;       ///< ok, invalid_request, unreachable, no_path, timeout, internal_error, busy
  std::string message;
  std::string method;       ///< trajectory::to_string of the method, or auto
  std::string start_mode;   ///< "-+" ..., or any
  std::string goal_mode;
  double duration = 0.0;       ///< [s]
  double planning_time = 0.0;  ///< [s]
  std::span<const trajectory::TrajectoryPoint> points;
};

/// {"status", "message", "method", "duration", "start_mode", "goal_mode", "planning_time",
///  "points": [{"t", "q", "qd", "qdd", "tau"}, ...]}.
nlohmann::json plan_outcome_json(const PlanSummary& plan);

}  // namespace fivebar::cli
