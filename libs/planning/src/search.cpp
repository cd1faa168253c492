#include "fivebar/planning/search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <queue>

namespace fivebar::planning {
namespace {

using workspace::GridSpec;
using workspace::kSearchTurns;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kTiles = 2 * kSearchTurns + 1;  ///< per axis

struct Open {
  double f;
  std::uint32_t node;
  bool operator>(const Open& other) const {
    return f > other.f || (f == other.f && node > other.node);
  }
};
using OpenList = std::priority_queue<Open, std::vector<Open>, std::greater<>>;

/// What a best-first search leaves: the cost of every settled node and how it was reached.
struct SearchTree {
  std::vector<double> cost;
  std::vector<std::uint32_t> parent;
  std::vector<std::uint32_t> tag;  ///< what expand() passed along the edge into each node
  bool reached = false;
};

/// A* core of both searches: settles nodes by cost + heuristic (consistent) until the target.
/// expand(node, relax) calls relax(next, step_cost, tag) for every neighbour of node.
template <typename Heuristic, typename Expand>
SearchTree best_first(std::size_t nodes, std::uint32_t source, std::uint32_t target,
                      const Heuristic& heuristic, const Expand& expand) {
  SearchTree tree{std::vector<double>(nodes, kInf), std::vector<std::uint32_t>(nodes, 0),
                  std::vector<std::uint32_t>(nodes, 0), false};
  std::vector<bool> closed(nodes, false);
  OpenList open;
  tree.cost[source] = 0.0;
  open.push({heuristic(source), source});
  while (!open.empty()) {
    const std::uint32_t node = open.top().node;
    open.pop();
    if (closed[node]) continue;
    closed[node] = true;
    if (node == target) {
      tree.reached = true;
      break;
    }
    expand(node, [&](std::uint32_t next, double step, std::uint32_t tag) {
      const double candidate = tree.cost[node] + step;
      if (candidate < tree.cost[next]) {
        tree.cost[next] = candidate;
        tree.parent[next] = node;
        tree.tag[next] = tag;
        open.push({candidate + heuristic(next), next});
      }
    });
  }
  return tree;
}

Path failure(Status status, std::string message) {
  Path path;
  path.status = status;
  path.message = std::move(message);
  return path;
}

Path finished(double cost, std::vector<Joints> waypoints) {
  Path path;
  path.status = Status::Ok;
  path.cost = cost;
  path.length = path_length(waypoints);
  path.waypoints = std::move(waypoints);
  return path;
}

}  // namespace

std::string_view to_string(Status status) {
  switch (status) {
    case Status::Ok:
      return "ok";
    case Status::Unreachable:
      return "unreachable";
    case Status::NoPath:
      return "no_path";
    case Status::InvalidRequest:
      return "invalid_request";
  }
  return "unknown";
}

double path_length(const std::vector<Joints>& waypoints) {
  double length = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    length += (waypoints[i] - waypoints[i - 1]).norm();
  }
  return length;
}

Path grid_astar(const JointMap& map, const Joints& start, const Joints& goal,
                bool allow_restricted) {
  const GridSpec& grid = map.grid();
  if (!grid.in_search_range(start) || !grid.in_search_range(goal)) {
    return failure(Status::InvalidRequest,
                   "start or goal outside the search range [-540, 540) deg");
  }
  const std::int64_t n = grid.cells_per_turn;
  const std::int64_t low = -kSearchTurns * n;
  const std::int64_t side = kTiles * n;
  const auto node_of = [&](std::int64_t j1, std::int64_t j3) {
    return static_cast<std::uint32_t>((j1 - low) * side + (j3 - low));
  };
  const std::int64_t s1 = grid.unwrapped_index(start[0]), s3 = grid.unwrapped_index(start[1]);
  const std::int64_t g1 = grid.unwrapped_index(goal[0]), g3 = grid.unwrapped_index(goal[1]);
  if (!map.passable_unwrapped(s1, s3, allow_restricted)) {
    return failure(Status::Unreachable, "the start cell is not passable");
  }
  if (!map.passable_unwrapped(g1, g3, allow_restricted)) {
    return failure(Status::Unreachable, "the goal cell is not passable");
  }
  const double r = grid.resolution();
  const double diagonal = std::numbers::sqrt2 * r;
  const auto octile = [&](std::uint32_t node) {
    const auto a = static_cast<double>(std::abs(node / side + low - g1));
    const auto b = static_cast<double>(std::abs(node % side + low - g3));
    return r * std::max(a, b) + (diagonal - r) * std::min(a, b);
  };
  const std::uint32_t source = node_of(s1, s3);
  const std::uint32_t target = node_of(g1, g3);
  const auto expand = [&](std::uint32_t node, const auto& relax) {
    const std::int64_t j1 = node / side + low;
    const std::int64_t j3 = node % side + low;
    for (int d1 = -1; d1 <= 1; ++d1) {
      for (int d3 = -1; d3 <= 1; ++d3) {
        if (d1 == 0 && d3 == 0) continue;
        const std::int64_t k1 = j1 + d1, k3 = j3 + d3;
        if (!map.passable_unwrapped(k1, k3, allow_restricted)) continue;
        if (d1 != 0 && d3 != 0 &&
            (!map.passable_unwrapped(k1, j3, allow_restricted) ||
             !map.passable_unwrapped(j1, k3, allow_restricted))) {
          continue;
        }
        relax(node_of(k1, k3), d1 != 0 && d3 != 0 ? diagonal : r, 0);
      }
    }
  };
  const SearchTree tree = best_first(std::size_t(side) * side, source, target, octile, expand);
  if (!tree.reached) return failure(Status::NoPath, "no passable grid path joins start and goal");
  std::vector<Joints> waypoints{goal};
  for (std::uint32_t node = target;; node = tree.parent[node]) {
    waypoints.emplace_back(grid.centre(node / side + low), grid.centre(node % side + low));
    if (node == source) break;
  }
  waypoints.push_back(start);
  std::reverse(waypoints.begin(), waypoints.end());
  return finished(tree.cost[target], std::move(waypoints));
}

Path graph_astar(const Paving& paving, const Joints& start, const Joints& goal) {
  const GridSpec& grid = paving.grid();
  if (!grid.in_search_range(start) || !grid.in_search_range(goal)) {
    return failure(Status::InvalidRequest,
                   "start or goal outside the search range [-540, 540) deg");
  }
  struct Lifted {
    std::int32_t box;
    std::array<int, 2> turn;
  };
  const auto lift = [&](const Joints& q) {
    const std::int64_t j1 = grid.unwrapped_index(q[0]), j3 = grid.unwrapped_index(q[1]);
    return Lifted{paving.box_at(grid.wrap(j1), grid.wrap(j3)), {grid.turn(j1), grid.turn(j3)}};
  };
  const Lifted from = lift(start);
  const Lifted to = lift(goal);
  if (from.box < 0) return failure(Status::Unreachable, "the start lies in no box of the paving");
  if (to.box < 0) return failure(Status::Unreachable, "the goal lies in no box of the paving");
  constexpr int kNodesPerBox = kTiles * kTiles;
  const auto node_of = [](std::size_t box, int t1, int t3) {
    return static_cast<std::uint32_t>(box * kNodesPerBox + (t1 + kSearchTurns) * kTiles +
                                      (t3 + kSearchTurns));
  };
  const auto lifted_centre = [&](std::uint32_t node) {
    const std::size_t box = node / kNodesPerBox;
    const int tile = static_cast<int>(node % kNodesPerBox);
    const Joints turns(tile / kTiles - kSearchTurns, tile % kTiles - kSearchTurns);
    return Joints(paving.centre(box) + kTwoPi * turns);
  };
  const std::uint32_t source = node_of(std::size_t(from.box), from.turn[0], from.turn[1]);
  const std::uint32_t target = node_of(std::size_t(to.box), to.turn[0], to.turn[1]);
  const Joints target_centre = lifted_centre(target);
  const auto heuristic = [&](std::uint32_t node) {
    return (lifted_centre(node) - target_centre).norm();
  };
  const auto expand = [&](std::uint32_t node, const auto& relax) {
    const std::size_t box = node / kNodesPerBox;
    const int tile = static_cast<int>(node % kNodesPerBox);
    const int t1 = tile / kTiles - kSearchTurns, t3 = tile % kTiles - kSearchTurns;
    const auto edges = paving.edges(box);
    for (std::uint32_t e = 0; e < edges.size(); ++e) {
      const int u1 = t1 + edges[e].turn[0], u3 = t3 + edges[e].turn[1];
      if (std::abs(u1) > kSearchTurns || std::abs(u3) > kSearchTurns) continue;
      relax(node_of(edges[e].target, u1, u3), edges[e].length, e);
    }
  };
  const SearchTree tree =
      best_first(paving.boxes().size() * kNodesPerBox, source, target, heuristic, expand);
  if (!tree.reached) return failure(Status::NoPath, "no chain of free boxes joins start and goal");
  std::vector<Joints> waypoints{goal};
  for (std::uint32_t node = target;; node = tree.parent[node]) {
    waypoints.push_back(lifted_centre(node));
    if (node == source) break;
    const std::uint32_t from_node = tree.parent[node];
    const int tile = static_cast<int>(from_node % kNodesPerBox);
    const Joints turns(tile / kTiles - kSearchTurns, tile % kTiles - kSearchTurns);
    const auto& edge = paving.edges(from_node / kNodesPerBox)[tree.tag[node]];
    waypoints.push_back(edge.portal + kTwoPi * turns);
  }
  waypoints.push_back(start);
  std::reverse(waypoints.begin(), waypoints.end());
  return finished(tree.cost[target], std::move(waypoints));
}

bool segment_passable(const JointMap& map, const Joints& a, const Joints& b,
                      bool allow_restricted) {
  const GridSpec& grid = map.grid();
  if (!grid.in_search_range(a) || !grid.in_search_range(b)) return false;
  // Cell units: cell j spans [j, j + 1).
  const double r = grid.resolution();
  const Vec2 u((a[0] + std::numbers::pi) / r, (a[1] + std::numbers::pi) / r);
  const Vec2 v((b[0] + std::numbers::pi) / r, (b[1] + std::numbers::pi) / r);
  const Vec2 d = v - u;
  std::array<std::int64_t, 2> cell{grid.unwrapped_index(a[0]), grid.unwrapped_index(a[1])};
  const std::array<std::int64_t, 2> last{grid.unwrapped_index(b[0]), grid.unwrapped_index(b[1])};
  std::array<int, 2> step{};
  std::array<double, 2> next{};   // segment parameter where the walk leaves the cell on each axis
  std::array<double, 2> delta{};  // parameter per cell
  for (int k = 0; k < 2; ++k) {
    step[k] = d[k] > 0.0 ? 1 : (d[k] < 0.0 ? -1 : 0);
    delta[k] = step[k] != 0 ? 1.0 / std::abs(d[k]) : kInf;
    const double boundary =
        step[k] > 0 ? static_cast<double>(cell[k] + 1) : static_cast<double>(cell[k]);
    next[k] = step[k] != 0 ? std::abs(boundary - u[k]) * delta[k] : kInf;
  }
  const auto ok = [&](std::int64_t j1, std::int64_t j3) {
    return map.passable_unwrapped(j1, j3, allow_restricted);
  };
  if (!ok(cell[0], cell[1])) return false;
  const std::int64_t guard = std::abs(last[0] - cell[0]) + std::abs(last[1] - cell[1]) + 4;
  constexpr double kTie = 1e-12;
  for (std::int64_t i = 0; i < guard && cell != last; ++i) {
    const double t = std::min(next[0], next[1]);
    if (t > 1.0 + kTie) break;
    if (std::abs(next[0] - next[1]) <= kTie) {  // through a corner: both side cells count
      if (!ok(cell[0] + step[0], cell[1]) || !ok(cell[0], cell[1] + step[1])) return false;
      cell[0] += step[0];
      cell[1] += step[1];
      next[0] += delta[0];
      next[1] += delta[1];
    } else {
      const int k = next[0] < next[1] ? 0 : 1;
      cell[k] += step[k];
      next[k] += delta[k];
    }
    if (!ok(cell[0], cell[1])) return false;
  }
  return ok(last[0], last[1]);
}

std::vector<Joints> shortcut(const JointMap& map, const std::vector<Joints>& waypoints,
                             bool allow_restricted) {
  if (waypoints.size() <= 2) return waypoints;
  const auto visible = [&](const Joints& a, const Joints& b) {
    return segment_passable(map, a, b, allow_restricted);
  };
  // Forward pass, linear in the path: walk on while the next waypoint stays visible.
  std::vector<Joints> forward{waypoints.front()};
  for (std::size_t i = 0; i + 1 < waypoints.size();) {
    std::size_t j = i + 1;
    while (j + 1 < waypoints.size() && visible(waypoints[i], waypoints[j + 1])) ++j;
    forward.push_back(waypoints[j]);
    i = j;
  }
  // Farthest-first pass over the few points left: catches shortcuts the walk stopped short of.
  std::vector<Joints> reduced{forward.front()};
  for (std::size_t i = 0; i + 1 < forward.size();) {
    std::size_t j = forward.size() - 1;
    while (j > i + 1 && !visible(forward[i], forward[j])) --j;
    reduced.push_back(forward[j]);
    i = j;
  }
  return reduced;
}

}  // namespace fivebar::planning
