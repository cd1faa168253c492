#pragma once

#include <optional>
#include <string>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/trajectory/joint_constraints.hpp"
#include "fivebar/trajectory/motion_checker.hpp"
#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::trajectory {

/// Which limits a trajectory must meet and where it must start and end.
struct ValidationOptions {
  JointConstraints limits;            ///< the full set (e.g. robot.planning), each joint its own
  JointConstraints restricted;        ///< applies to the whole trajectory once it enters the band
  bool dynamic_acceleration = true;   ///< acceleration limit of methods with dynamics, or without
  bool check_jerk = false;            ///< jerk from finite differences of the sampled acceleration
  bool allow_restricted = false;      ///< may the trajectory enter the restricted band
  std::optional<Joints> start;        ///< the first sample must be here [rad]
  std::optional<Joints> goal_joints;  ///< the last sample must be here [rad]
  std::optional<kinematics::Vec2> goal_tool;  ///< the last sample must put the tool here [m]
  double position_tolerance = 1e-6;           ///< on start and goal joints [rad]
  double tool_tolerance = 1e-6;               ///< on the goal tool position [m]
  double rest_tolerance = 1e-6;               ///< |velocity| at both ends [rad/s]
  double relative_tolerance = 1e-6;           ///< on every limit, relative

  /// Throws std::invalid_argument for non-positive limits or tolerances.
  void validate() const;
};

/// Verdict, where it failed, and how close to the limits the trajectory goes.
struct ValidationReport {
  std::string message;
  double time = 0.0;  ///< of the first violation [s]
  /// The first violation (reason: None when accepted), its sample (the later one of a step),
  /// joint, value and limit (SI), in the motion checker's terms.
  CheckResult where;
  bool enters_restricted = false;        ///< some checked configuration lies in the band
  double peak_velocity_ratio = 0.0;      ///< max |qd| / its joint's limit
  double peak_acceleration_ratio = 0.0;  ///< max |qdd| / its joint's limit
  double peak_torque_ratio = 0.0;        ///< max drive_torque / its joint's limit

  bool ok() const { return where.ok(); }
};

/// Checks every sample against the limits (torque recomputed by the dynamic model, held to the
/// limit with the model's friction by drive_torque; the stored effort must be the model's torque
/// without it), rest at both
/// ends, start and goal, continuity, and the motion checker's exact verdicts (interference,
/// allowed modes, obstacles) at the samples and densely along the cubic Hermite curve between
/// them. The restricted set replaces the full one when the trajectory enters the restricted band.
ValidationReport validate_trajectory(const Trajectory& trajectory,
                                     const dynamics::DynamicModel& dynamics,
                                     const MotionChecker& checker,
                                     const ValidationOptions& options);

}  // namespace fivebar::trajectory
