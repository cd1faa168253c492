#include "fivebar/workspace/joint_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace fivebar::workspace {
namespace {

/// Elbow positions at every sample of one axis: the grid needs n + n trig calls, not n^2.
std::vector<Vec2> elbows(const FiveBar& five_bar, int arm, const GridSpec& grid) {
  std::vector<Vec2> result(grid.cells_per_turn);
  for (int i = 0; i < grid.cells_per_turn; ++i) result[i] = five_bar.elbow(arm, grid.centre(i));
  return result;
}

}  // namespace

JointMap JointMap::build(const FiveBar& five_bar, const MapOptions& options) {
  options.grid.validate();
  options.obstacles.validate();
  JointMap map;
  map.grid_ = options.grid;
  const int n = map.size();
  const std::size_t cells = std::size_t(n) * n;
  map.states_.assign(cells, CellState::Blocked);
  map.reasons_.assign(cells, Reason::Disassembled);
  map.modes_.assign(cells, -1);
  const std::vector<Vec2> elbows_1 = elbows(five_bar, 0, map.grid_);
  const std::vector<Vec2> elbows_2 = elbows(five_bar, 1, map.grid_);
  const bool has_obstacles = !options.obstacles.empty();
  // Obstacles take a share of the progress bar only when there are some.
  const double robot_share = has_obstacles ? 0.5 : 1.0;
  const ProgressCallback robot_progress =
      options.progress ? ProgressCallback([&](double f) { options.progress(f * robot_share); })
                       : ProgressCallback{};
  const model::RobotModel& robot = five_bar.robot();
  parallel_rows(
      n, options.threads,
      [&](int i1) {
        for (int i3 = 0; i3 < n; ++i3) {
          const auto pose = five_bar.pose_at_elbows(elbows_1[i1], elbows_2[i3]);
          if (!pose) continue;  // blocked, disassembled
          const std::size_t k = map.index(i1, i3);
          const WorkingMode mode = five_bar.working_mode(*pose);
          const auto verdict = five_bar.interference(*pose);
          map.modes_[k] = static_cast<std::int8_t>(mode);
          map.states_[k] = verdict.state;
          map.reasons_[k] = verdict.reason;
          if (verdict.state != CellState::Blocked && !robot.allows(mode)) {
            map.states_[k] = CellState::Blocked;
            map.reasons_[k] = Reason::ModeNotAllowed;
          }
        }
      },
      robot_progress);
  if (has_obstacles) {
    const ProgressCallback obstacle_progress =
        options.progress ? ProgressCallback([&](double f) { options.progress(0.5 + 0.5 * f); })
                         : ProgressCallback{};
    map.add_obstacles(five_bar, options.obstacles, options.threads, obstacle_progress);
  } else {
    map.update_cleared(options.threads);  // add_obstacles updates them otherwise
  }
  return map;
}

JointMap JointMap::from_states(const FiveBar& five_bar, const GridSpec& grid,
                               const std::vector<CellState>& states) {
  MapOptions options;
  options.grid = grid;
  JointMap map = build(five_bar, options);
  if (states.size() != map.states_.size()) {
    throw std::invalid_argument("map has " + std::to_string(states.size()) + " cells, expected " +
                                std::to_string(map.states_.size()));
  }
  std::size_t mismatches = 0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    if (states[k] == map.states_[k]) continue;
    if (states[k] == CellState::Blocked) {
      map.states_[k] = CellState::Blocked;
      map.reasons_[k] = Reason::Obstacle;
    } else {
      ++mismatches;
    }
  }
  if (mismatches > 0) {
    throw std::invalid_argument(std::to_string(mismatches) +
                                " cells disagree with the robot's own map: not a map of " +
                                five_bar.robot().name);
  }
  map.update_cleared(0);
  return map;
}

void JointMap::add_obstacles(const FiveBar& five_bar, const ObstacleSet& obstacles,
                             unsigned threads, const ProgressCallback& progress) {
  const ObstacleField field(obstacles);
  const double link_width = five_bar.robot().interference.link_width;
  const int n = size();
  parallel_rows(
      n, threads,
      [&](int i1) {
        for (int i3 = 0; i3 < n; ++i3) {
          const std::size_t k = index(i1, i3);
          if (states_[k] == CellState::Blocked) continue;
          const auto pose = five_bar.pose(centre(i1, i3));
          if (pose && field.pose_hit(*pose, link_width)) {
            states_[k] = CellState::Blocked;
            reasons_[k] = Reason::Obstacle;
          }
        }
      },
      progress);
  update_cleared(threads);
}

void JointMap::update_cleared(unsigned threads) {
  const int n = size();
  cleared_.assign(states_.size(), 0);
  // The cleared bits of a cell alone; a cell is cleared where its nine cells all have them.
  const auto alone = [&](int i1, int i3) {
    return static_cast<std::uint8_t>((passable(i1, i3, false) ? cleared_bit(false) : 0) |
                                     (passable(i1, i3, true) ? cleared_bit(true) : 0));
  };
  parallel_rows(n, threads, [&](int i1) {
    const int before = (i1 + n - 1) % n, after = (i1 + 1) % n;
    std::vector<std::uint8_t> column(n);  // the bits the three rows share, per column
    for (int i3 = 0; i3 < n; ++i3)
      column[i3] = alone(before, i3) & alone(i1, i3) & alone(after, i3);
    std::uint8_t* row = &cleared_[index(i1, 0)];
    for (int i3 = 1; i3 + 1 < n; ++i3) row[i3] = column[i3 - 1] & column[i3] & column[i3 + 1];
    row[0] = column[n - 1] & column[0] & column[1];
    row[n - 1] = column[n - 2] & column[n - 1] & column[0];
  });
}

std::optional<WorkingMode> JointMap::mode(int i1, int i3) const {
  const std::int8_t m = modes_[index(i1, i3)];
  if (m < 0) return std::nullopt;
  return static_cast<WorkingMode>(m);
}

std::array<int, 2> JointMap::cell_of(const Joints& q) const {
  return {grid_.wrap(grid_.unwrapped_index(q[0])), grid_.wrap(grid_.unwrapped_index(q[1]))};
}

Cell JointMap::cell_at(const Joints& q) const {
  const auto [i1, i3] = cell_of(q);
  return cell(i1, i3);
}

std::size_t JointMap::count(CellState state) const {
  return static_cast<std::size_t>(std::count(states_.begin(), states_.end(), state));
}

std::string JointMap::states_string() const {
  std::string text(states_.size(), 'B');
  for (std::size_t k = 0; k < states_.size(); ++k) text[k] = static_cast<char>(states_[k]);
  return text;
}

}  // namespace fivebar::workspace
