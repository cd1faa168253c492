// A plan request to the running planners, shared by `fivebar plan` and `fivebar execute --goal`.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/dds/types.hpp"
#include "fivebar/plan_json.hpp"

namespace fivebar::cli {

/// What a plan request asks besides its start.
struct PlanRequestOptions {
  std::string goal;  ///< "X,Y" in the CLI's length unit
  std::string method = "auto";
  std::string goal_mode = "any";
  double timeout = 0.0;  ///< [s], 0: the planner's default
  std::string planner_id;
  std::uint64_t environment_version = 0;

  /// Throws UsageError for an unknown method or mode, or a bad timeout.
  void validate() const;
};

/// Adds --goal (--to), --method, --goal-mode, --timeout, --planner, --environment-version.
void add_plan_request_options(CLI::App& command, PlanRequestOptions& options);

/// A planner's answer.
struct PlanReply {
  dds::Sample<fivebar_PlanResponse> response;
  std::vector<trajectory::TrajectoryPoint> points;

  bool ok() const { return response->status == fivebar_PLAN_OK; }
  /// The summary `plan --json` prints (points refer to this reply).
  PlanSummary summary() const;
};

/// Plans from `start` [rad] to the goal with a running planner (robot_id empty: the only robot);
/// CommandFailed when none answers within `wait` [s] (plus the planning time).
PlanReply request_plan(const dds::Participant& participant, const PlanRequestOptions& options,
                       const Units& units, const std::string& robot_id, const kinematics::Joints& start,
                       double wait);

}  // namespace fivebar::cli
