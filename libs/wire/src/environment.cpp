#include "fivebar/wire/environment.hpp"

#include <variant>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/limits.h"
#include "fivebar/wire/hash.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::wire {

static_assert(fivebar_limits_MAX_OBSTACLES == workspace::ObstacleSet::kMaxObstacles);

namespace {

fivebar_Point2 point_to_wire(const kinematics::Vec2& p) {
  return {p.x(), p.y()};
}
kinematics::Vec2 point_from_wire(const fivebar_Point2& p) {
  return {p.x, p.y};
}

void constraints_to_wire(const model::ConstraintSet& set, fivebar_ConstraintSummary& summary) {
  summary = {set.max_velocity, set.max_acceleration_kinematic, set.max_acceleration_dynamic,
             set.max_jerk, set.max_torque};
}

}  // namespace

void obstacles_to_wire(const workspace::ObstacleSet& set,
                       dds_sequence_fivebar_Obstacle& obstacles) {
  if (const std::string problem = workspace::ObstacleSet::count_problem(set.obstacles.size());
      !problem.empty()) {
    throw workspace::ObstacleError(problem);
  }
  dds::resize(obstacles, static_cast<std::uint32_t>(set.obstacles.size()));
  for (std::size_t i = 0; i < set.obstacles.size(); ++i) {
    const workspace::Obstacle& obstacle = set.obstacles[i];
    fivebar_Obstacle& out = obstacles._buffer[i];
    if (!dds::set_string(out.name, obstacle.name)) {
      throw workspace::ObstacleError("obstacle '" + obstacle.name +
                                     "': name longer than 64 characters");
    }
    if (const auto* circle = std::get_if<workspace::Circle>(&obstacle.shape)) {
      out.shape = fivebar_SHAPE_CIRCLE;
      out.center = point_to_wire(circle->centre);
      out.radius = circle->radius;
    } else if (const auto* box = std::get_if<workspace::Box>(&obstacle.shape)) {
      out.shape = fivebar_SHAPE_BOX;
      out.center = point_to_wire(box->centre);
      out.half_extent[0] = box->size.x() / 2.0;
      out.half_extent[1] = box->size.y() / 2.0;
      out.angle = box->angle;
    } else {
      const auto& vertices = std::get<workspace::ConvexPolygon>(obstacle.shape).vertices;
      if (vertices.size() > 64) {
        throw workspace::ObstacleError("obstacle '" + obstacle.name +
                                       "': " + std::to_string(vertices.size()) +
                                       " vertices, at most 64 fit a message");
      }
      out.shape = fivebar_SHAPE_POLYGON;
      dds::resize(out.vertices, static_cast<std::uint32_t>(vertices.size()));
      for (std::size_t v = 0; v < vertices.size(); ++v)
        out.vertices._buffer[v] = point_to_wire(vertices[v]);
    }
  }
}

workspace::ObstacleSet obstacles_from_wire(const dds_sequence_fivebar_Obstacle& obstacles,
                                           double tool_radius, bool links_must_clear) {
  if (const std::string problem = workspace::ObstacleSet::count_problem(obstacles._length);
      !problem.empty()) {
    throw workspace::ObstacleError(problem);
  }
  workspace::ObstacleSet set;
  set.tool_radius = tool_radius;
  set.links_must_clear = links_must_clear;
  for (std::uint32_t i = 0; i < obstacles._length; ++i) {
    const fivebar_Obstacle& in = obstacles._buffer[i];
    workspace::Obstacle obstacle;
    obstacle.name = std::string(dds::view(in.name));
    switch (in.shape) {
      case fivebar_SHAPE_CIRCLE:
        obstacle.shape = workspace::Circle{point_from_wire(in.center), in.radius};
        break;
      case fivebar_SHAPE_BOX:
        obstacle.shape = workspace::Box{point_from_wire(in.center),
                                        {2.0 * in.half_extent[0], 2.0 * in.half_extent[1]},
                                        in.angle};
        break;
      case fivebar_SHAPE_POLYGON: {
        workspace::ConvexPolygon polygon;
        for (std::uint32_t v = 0; v < in.vertices._length; ++v) {
          polygon.vertices.push_back(point_from_wire(in.vertices._buffer[v]));
        }
        obstacle.shape = std::move(polygon);
        break;
      }
      default:
        throw workspace::ObstacleError("obstacle '" + obstacle.name + "': unknown shape " +
                                       std::to_string(static_cast<int>(in.shape)));
    }
    set.obstacles.push_back(std::move(obstacle));
  }
  set.validate();
  return set;
}

void describe_robot(const model::RobotModel& robot, const std::string& robot_id,
                    const std::string& source, fivebar_RobotDescription& description) {
  dds::assign_string(description.robot_id, robot_id, "robot_id");
  dds::assign_string(description.name, robot.name, "name");
  description.proximal_length[0] = robot.geometry.proximal_1;
  description.proximal_length[1] = robot.geometry.proximal_3;
  description.distal_length[0] = robot.geometry.distal_2;
  description.distal_length[1] = robot.geometry.distal_4;
  description.base_distance = robot.geometry.base_distance;
  description.link_width = robot.interference.link_width;
  description.min_proximal_gap = robot.interference.min_proximal_gap;
  description.distal_angle_min = robot.interference.distal_angle_min;
  description.distal_angle_max = robot.interference.distal_angle_max;
  description.restricted_angle_min = robot.interference.restricted_angle_min;
  description.restricted_angle_max = robot.interference.restricted_angle_max;
  constraints_to_wire(robot.planning, description.planning);
  constraints_to_wire(robot.robot, description.robot);
  constraints_to_wire(robot.restricted, description.restricted);
  description.peak_torque = robot.peak_torque;
  dds::resize(description.working_modes, static_cast<std::uint32_t>(robot.working_modes.size()));
  for (std::size_t i = 0; i < robot.working_modes.size(); ++i) {
    description.working_modes._buffer[i] = mode_to_wire(robot.working_modes[i]);
  }
  dds::assign_string(description.content_hash, description_hash(robot), "content_hash");
  dds::assign_string(description.source, source, "source");
}

fivebar_CellState cell_state_to_wire(kinematics::CellState state,
                                     kinematics::Reason reason) noexcept {
  switch (state) {
    case kinematics::CellState::Free:
      return fivebar_CELL_FREE;
    case kinematics::CellState::Restricted:
      return fivebar_CELL_RESTRICTED;
    case kinematics::CellState::Blocked:
      break;
  }
  switch (reason) {
    case kinematics::Reason::Obstacle:
      return fivebar_CELL_OBSTACLE;
    case kinematics::Reason::Disassembled:
      return fivebar_CELL_UNASSEMBLABLE;
    default:
      return fivebar_CELL_INTERFERENCE;
  }
}

}  // namespace fivebar::wire
