#pragma once

// Requests to the services as every client of the mesh makes them (the CLI, fivebar-bridge's
// panel): a plan request from what it asks, an execution command sent with its host and waited
// for with the same attempts.

#include <cstdint>
#include <string>
#include <vector>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/execution.h"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/plan.h"

namespace fivebar::mesh_client {

/// What a plan request asks, in the contract's terms.
struct PlanAsk {
  std::string robot_id;                                   ///< empty: the only robot
  kinematics::Joints start = kinematics::Joints::Zero();  ///< in the planner's range [rad]
  kinematics::Vec2 goal = kinematics::Vec2::Zero();       ///< [m]; ignored when path is given
  std::vector<kinematics::Vec2> path;  ///< a Cartesian path to follow [m], empty: to goal
  fivebar_WorkingMode goal_mode = fivebar_WM_ANY;
  fivebar_PlanMethod method = fivebar_METHOD_AUTO;
  fivebar_PlanSearch search = fivebar_SEARCH_THOROUGH;
  double timeout = 0.0;                   ///< planning time allowed [s], 0: the planner's default
  std::string planner_id;                 ///< empty: any planner
  std::uint64_t environment_version = 0;  ///< 0: the newest map
  fivebar_MotionLimits limits{};          ///< per joint, each 0: the robot's planning default
};

/// The request of `ask` (a path's last point is its goal); throws dds::UsageError for a robot or
/// planner id over its bound.
void fill_plan_request(const PlanAsk& ask, fivebar_PlanRequest& request);

/// A plan call's options: two attempts of the planning time allowed (10 s by default) plus 5 s,
/// a planner matched within match_timeout [ns].
dds::CallOptions plan_call_options(double timeout, dds_duration_t match_timeout);

using ExecutionClient = dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck>;

/// Sends an execution command (its host set here to this machine's) and waits for execd's ack:
/// two attempts of 8 s, an execd matched within match_timeout [ns].
dds::CallResult send_execution_command(ExecutionClient& client, fivebar_ExecutionCommand& command,
                                       dds::Sample<fivebar_ExecutionAck>& ack,
                                       dds_duration_t match_timeout);

}  // namespace fivebar::mesh_client
