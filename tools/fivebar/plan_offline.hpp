#pragma once

#include <string>

#include "fivebar/cli_support.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::cli {

/// `fivebar plan --offline`: the query, the robot and the obstacle file, planned in this process
/// by the same TrajectoryPlanner the planner service runs.
struct OfflinePlan {
  std::string robot;           ///< dextar, rp5ah or a YAML file
  std::string obstacles_file;  ///< empty: none
  trajectory::PlanQuery query;
  bool json = false;
};

/// Plans and prints like `fivebar plan`; throws CommandFailed unless the status is ok.
void run_offline_plan(const OfflinePlan& plan);

}  // namespace fivebar::cli
