// A* on the grid and on the box graph against brute-force Dijkstra; passable paths and shortcuts.
#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <queue>
#include <random>

#include "fivebar/planning/search.hpp"
#include "path_checks.hpp"

namespace {

using namespace fivebar::planning;
using fivebar::kinematics::FiveBar;
using fivebar::test::densely_passable;
using fivebar::workspace::GridSpec;
using fivebar::workspace::MapOptions;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Fixture {
  JointMap map;
  Paving paving;
  explicit Fixture(int cells)
      : map(JointMap::build(FiveBar(fivebar::model::dextar()),
                            MapOptions{GridSpec{cells}, {}, 0, {}})),
        paving(Paving::build(map, false)) {}
};

const Fixture& fixture() {
  static const Fixture instance(180);
  return instance;
}

/// Random unwrapped configurations in passable cells anywhere in the 3 x 3 tiles.
std::vector<Joints> passable_points(const JointMap& map, int count, unsigned seed,
                                    bool restricted) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> angle(-3.0 * std::numbers::pi, 3.0 * std::numbers::pi);
  std::vector<Joints> points;
  while (static_cast<int>(points.size()) < count) {
    const Joints q(angle(random), angle(random));
    if (!map.grid().in_search_range(q)) continue;
    const auto [i1, i3] = map.cell_of(q);
    if (map.passable(i1, i3, restricted)) points.push_back(q);
  }
  return points;
}

/// Plain Dijkstra over the lifted grid with the same moves as grid_astar.
double grid_dijkstra(const JointMap& map, const Joints& start, const Joints& goal,
                     bool restricted) {
  const auto& grid = map.grid();
  const std::int64_t n = grid.cells_per_turn;
  const std::int64_t side = 3 * n;
  const auto id = [&](std::int64_t j1, std::int64_t j3) { return (j1 + n) * side + (j3 + n); };
  std::vector<double> dist(std::size_t(side * side), kInf);
  using Item = std::pair<double, std::int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  const std::int64_t source = id(grid.unwrapped_index(start[0]), grid.unwrapped_index(start[1]));
  const std::int64_t target = id(grid.unwrapped_index(goal[0]), grid.unwrapped_index(goal[1]));
  dist[source] = 0.0;
  queue.push({0.0, source});
  const double r = grid.resolution();
  while (!queue.empty()) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > dist[node]) continue;
    if (node == target) return d;
    const std::int64_t j1 = node / side - n, j3 = node % side - n;
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        if (!map.passable_unwrapped(j1 + a, j3 + b, restricted)) continue;
        if (a != 0 && b != 0 &&
            (!map.passable_unwrapped(j1 + a, j3, restricted) ||
             !map.passable_unwrapped(j1, j3 + b, restricted))) {
          continue;
        }
        const double next = d + ((a != 0 && b != 0) ? std::sqrt(2.0) * r : r);
        const std::int64_t to = id(j1 + a, j3 + b);
        if (next < dist[to]) {
          dist[to] = next;
          queue.push({next, to});
        }
      }
    }
  }
  return kInf;
}

/// Plain Dijkstra over the boxes lifted to the 3 x 3 tiles.
double graph_dijkstra(const Paving& paving, const Joints& start, const Joints& goal) {
  const auto& grid = paving.grid();
  const auto node = [&](const Joints& q) {
    const auto j1 = grid.unwrapped_index(q[0]), j3 = grid.unwrapped_index(q[1]);
    const auto box = paving.box_at(grid.wrap(j1), grid.wrap(j3));
    return std::int64_t(box) * 9 + (grid.turn(j1) + 1) * 3 + (grid.turn(j3) + 1);
  };
  std::vector<double> dist(paving.boxes().size() * 9, kInf);
  using Item = std::pair<double, std::int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  const std::int64_t source = node(start), target = node(goal);
  dist[source] = 0.0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [d, at] = queue.top();
    queue.pop();
    if (d > dist[at]) continue;
    if (at == target) return d;
    const int t1 = static_cast<int>(at % 9) / 3 - 1, t3 = static_cast<int>(at % 9) % 3 - 1;
    for (const auto& edge : paving.edges(std::size_t(at / 9))) {
      const int u1 = t1 + edge.turn[0], u3 = t3 + edge.turn[1];
      if (std::abs(u1) > 1 || std::abs(u3) > 1) continue;
      const std::int64_t to = std::int64_t(edge.target) * 9 + (u1 + 1) * 3 + (u3 + 1);
      if (d + edge.length < dist[to]) {
        dist[to] = d + edge.length;
        queue.push({dist[to], to});
      }
    }
  }
  return kInf;
}

void expect_passable_path(const JointMap& map, const Path& path, const Joints& start,
                          const Joints& goal, bool restricted) {
  ASSERT_GE(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints.front(), start);
  EXPECT_EQ(path.waypoints.back(), goal);
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    ASSERT_TRUE(densely_passable(map, path.waypoints[i - 1], path.waypoints[i], restricted))
        << "segment " << i;
  }
  EXPECT_NEAR(path.length, path_length(path.waypoints), 1e-12);
}

/// Runs search and reference on start/goal pairs: the same verdict, the same cost, a passable
/// path, and a shortcut of it that is passable and no longer. Returns how many pairs connect.
template <typename Search, typename Reference>
int compare_with_reference(const JointMap& map, const std::vector<Joints>& points, bool restricted,
                           const Search& search, const Reference& reference) {
  int found = 0;
  for (std::size_t i = 0; i + 1 < points.size(); i += 2) {
    const Path path = search(points[i], points[i + 1]);
    const double expected = reference(points[i], points[i + 1]);
    if (expected == kInf) {
      EXPECT_EQ(path.status, Status::NoPath);
      continue;
    }
    ++found;
    EXPECT_EQ(path.status, Status::Ok) << path.message;
    if (path.status != Status::Ok) continue;
    EXPECT_NEAR(path.cost, expected, 1e-9);
    expect_passable_path(map, path, points[i], points[i + 1], restricted);
    Path reduced = path;
    reduced.waypoints = shortcut(map, path.waypoints, restricted);
    reduced.length = path_length(reduced.waypoints);
    EXPECT_LE(reduced.waypoints.size(), path.waypoints.size());
    EXPECT_LE(reduced.length, path.length + 1e-12);
    expect_passable_path(map, reduced, points[i], points[i + 1], restricted);
  }
  return found;
}

TEST(GridAstar, CostEqualsDijkstraAndPathsArePassable) {
  const Fixture& s = fixture();
  for (const bool restricted : {false, true}) {
    const auto points = passable_points(s.map, 24, restricted ? 2 : 1, restricted);
    EXPECT_GT(
        compare_with_reference(
            s.map, points, restricted,
            [&](const Joints& a, const Joints& b) { return grid_astar(s.map, a, b, restricted); },
            [&](const Joints& a, const Joints& b) {
              return grid_dijkstra(s.map, a, b, restricted);
            }),
        3);
  }
}

TEST(GraphAstar, CostEqualsDijkstraOnTheLiftedGraphAndPathsArePassable) {
  const Fixture& s = fixture();
  const auto points = passable_points(s.map, 40, 9, false);
  EXPECT_GT(compare_with_reference(
                s.map, points, false,
                [&](const Joints& a, const Joints& b) { return graph_astar(s.paving, a, b); },
                [&](const Joints& a, const Joints& b) { return graph_dijkstra(s.paving, a, b); }),
            5);
}

TEST(Search, MultiTurnPathsCrossTheSeams) {
  const Fixture& s = fixture();
  // The same configuration one turn further: reachable only across the seams of the map.
  const Joints start(1.6, 1.0);
  for (const Joints& turns :
       {Joints(0.0, 1.0), Joints(1.0, 0.0), Joints(1.0, 1.0), Joints(-1.0, 0.0)}) {
    const Joints goal = start + kTwoPi * turns;
    for (const Path& path :
         {grid_astar(s.map, start, goal, false), graph_astar(s.paving, start, goal)}) {
      ASSERT_EQ(path.status, Status::Ok) << path.message;
      expect_passable_path(s.map, path, start, goal, false);
      EXPECT_GE(path.length, kTwoPi * turns.norm() - 1e-9);
      Path reduced = path;
      reduced.waypoints = shortcut(s.map, path.waypoints, false);
      reduced.length = path_length(reduced.waypoints);
      expect_passable_path(s.map, reduced, start, goal, false);
    }
  }
  EXPECT_EQ(grid_astar(s.map, start, Joints(10.0, 0.0), false).status, Status::InvalidRequest);
  EXPECT_EQ(graph_astar(s.paving, Joints(std::nan(""), 0.0), start).status, Status::InvalidRequest);
  EXPECT_EQ(grid_astar(s.map, Joints(std::numbers::pi, 0.0), start, false).status,
            Status::Unreachable);
  EXPECT_EQ(graph_astar(s.paving, Joints(std::numbers::pi, 0.0), start).status,
            Status::Unreachable);
}

TEST(SegmentPassable, NeverPassesWhatDenseSamplingBlocks) {
  const Fixture& s = fixture();
  const auto points = passable_points(s.map, 2000, 4, false);
  std::mt19937_64 random(8);
  std::normal_distribution<double> offset(0.0, 0.3);
  int passable = 0;
  for (const Joints& a : points) {
    const Joints b = a + Joints(offset(random), offset(random));
    const bool fast = segment_passable(s.map, a, b, false);
    if (fast) {
      ++passable;
      ASSERT_TRUE(densely_passable(s.map, a, b, false)) << a.transpose() << " -> " << b.transpose();
    }
  }
  EXPECT_GT(passable, 200);
  EXPECT_LT(passable, 2000);
  // Exactly along grid diagonals, through cell corners: both side cells must be passable too.
  const double r = s.map.grid().resolution();
  int corner_segments = 0;
  for (int i1 = 0; i1 + 3 < s.map.size(); ++i1) {
    for (int i3 = 0; i3 + 3 < s.map.size(); ++i3) {
      const Joints corner(-std::numbers::pi + i1 * r, -std::numbers::pi + i3 * r);
      const Joints end = corner + Joints(3 * r, 3 * r);
      if (!segment_passable(s.map, corner, end, false)) continue;
      ++corner_segments;
      for (int k = 1; k < 3; ++k) {  // the corners inside the segment
        ASSERT_TRUE(s.map.passable(i1 + k, i3 + k - 1, false));
        ASSERT_TRUE(s.map.passable(i1 + k - 1, i3 + k, false));
      }
    }
  }
  EXPECT_GT(corner_segments, 100);
}

}  // namespace
