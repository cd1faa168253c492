#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fivebar/workspace/joint_map.hpp"
#include "fivebar/workspace/paving.hpp"

namespace fivebar::planning {

using kinematics::Joints;
using kinematics::Vec2;
using workspace::JointMap;
using workspace::Paving;

/// Outcome of a planning call.
enum class Status { Ok, Unreachable, NoPath, InvalidRequest };

/// "ok", "unreachable", "no_path", "invalid_request".
std::string_view to_string(Status status);

/// A joint-space path through the multi-turn search range [rad], unwrapped.
struct Path {
  Status status = Status::NoPath;
  std::string message;
  double cost = 0.0;    ///< what the search minimised: sum of grid steps or of graph edges [rad]
  double length = 0.0;  ///< length of the waypoint polyline [rad]
  std::vector<Joints> waypoints;  ///< start first, goal last
};

/// Length of a joint-space polyline [rad].
double path_length(const std::vector<Joints>& waypoints);

/// A* on the lifted grid: 8-connected over the cells of [-3 pi, 3 pi)^2, a diagonal step only when
/// both cells beside it are passable too (no corner cutting), octile heuristic (consistent, so the
/// cost is optimal). Waypoints: start, the centres of the cells, goal.
Path grid_astar(const JointMap& map, const Joints& start, const Joints& goal,
                bool allow_restricted);

/// A* on the box graph lifted to the 3 x 3 tiles (node = box and turn), Euclidean heuristic to the
/// goal box centre (consistent: an edge is never shorter than the distance it spans).
/// Waypoints: start, box centres and the portals between them, goal.
Path graph_astar(const Paving& paving, const Joints& start, const Joints& goal);

/// True when every map cell the segment a-b touches is passable (an exact walk through the cells,
/// both side cells checked where it passes through a corner) and within the search range.
bool segment_passable(const JointMap& map, const Joints& a, const Joints& b, bool allow_restricted);

/// Shortens a passable path by line-of-sight shortcuts checked with segment_passable: a forward
/// walk (jump on while the next waypoint stays visible), then from each kept point the farthest
/// kept point it sees. Keeps the first and last points; every new segment is passable.
std::vector<Joints> shortcut(const JointMap& map, const std::vector<Joints>& waypoints,
                             bool allow_restricted);

}  // namespace fivebar::planning
