// A plan request to the running planners, shared by `fivebar plan` and `fivebar execute --goal`.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/plan_json.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::cli {

/// The limit flags as given, each empty (the robot's), one value for both joints, or two: motor 1
/// (q1), motor 2 (q3). Velocity, acceleration and jerk in rad or, with --deg, deg per s, s^2,
/// s^3; torque in N m; 0: the robot's planning default.
struct LimitFlags {
  std::vector<double> max_velocity;
  std::vector<double> max_acceleration;
  std::vector<double> max_jerk;
  std::vector<double> max_torque;
};

/// What a plan request asks besides its start.
struct PlanRequestOptions {
  std::string goal;  ///< "X,Y" in the CLI's length unit
  std::string
      circle;  ///< "CX,CY,R" in the CLI's length unit: follow this circle instead of going to goal
  std::string method = "auto";
  std::string goal_mode = "any";
  std::string search = "thorough";
  double timeout = 0.0;  ///< [s], 0: the planner's default
  std::string planner_id;
  std::uint64_t environment_version = 0;
  /// --max-velocity, --max-acceleration, --max-jerk and --max-torque.
  LimitFlags limits;

  /// Throws UsageError for an unknown method, mode or search, a bad timeout, a limit flag with more
  /// than two values or one not finite or negative, or both or neither of goal and circle.
  void validate() const;
  /// The limits in SI units: velocity, acceleration and jerk from deg with --deg.
  trajectory::LimitOverrides limits_in(const Units& units) const;
  /// The circle as a Cartesian path [m]: 48 segments counter-clockwise from (CX + R, CY), back
  /// there. Throws UsageError when it is not three numbers with R > 0.
  std::vector<kinematics::Vec2> circle_path(const Units& units) const;
};

/// Adds --goal (--to), --circle, --method, --goal-mode, --search, --timeout, --planner,
/// --environment-version, --max-velocity, --max-acceleration, --max-jerk, --max-torque.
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
                       const Units& units, const std::string& robot_id,
                       const kinematics::Joints& start, double wait);

}  // namespace fivebar::cli
