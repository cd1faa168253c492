#pragma once

#include <string>

#include "fivebar/environment.h"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::wire {

/// Writes the obstacles into a wire sequence (grown with dds_realloc). Throws
/// workspace::ObstacleError when a name or polygon does not fit its bound in environment.idl.
void obstacles_to_wire(const workspace::ObstacleSet& set, dds_sequence_fivebar_Obstacle& obstacles);
/// The obstacle set of a wire sequence, validated; throws workspace::ObstacleError naming the
/// obstacle and what is wrong (more than MAX_OBSTACLES, checked before any is converted; unknown
/// shape, too many vertices, bad geometry).
workspace::ObstacleSet obstacles_from_wire(const dds_sequence_fivebar_Obstacle& obstacles,
                                           double tool_radius, bool links_must_clear);

/// Fills a RobotDescription (content_hash = description_hash). Throws dds::UsageError when a
/// name does not fit.
void describe_robot(const model::RobotModel& robot, const std::string& robot_id,
                    const std::string& source, fivebar_RobotDescription& description);

/// Wire value of one map cell of the workspace library.
fivebar_CellState cell_state_to_wire(kinematics::CellState state,
                                     kinematics::Reason reason) noexcept;

}  // namespace fivebar::wire
