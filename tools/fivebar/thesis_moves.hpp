// The test moves of thesis 7.2 (DESIGN.md §4), shared by `fivebar bench thesis` and `bench limit`.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <random>

#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::cli {

/// A thesis figure meaning "the thesis found it impossible".
inline constexpr double kImpossible = -1.0;

/// One test move and the thesis's results [s]; nullopt: not given.
struct ThesisMove {
  const char* name;   ///< "move 1 (tables 8-10)"
  const char* label;  ///< "1", for narrow tables
  std::array<double, 2> start_mm;
  std::array<double, 2> goal_mm;
  bool obstacles;  ///< among deploy/obstacles/move4.yaml
  std::optional<double> splines;
  std::optional<double> splines_fixed;
  std::optional<double> nlp;
  std::optional<double> straight;

  kinematics::Vec2 start() const {
    return kinematics::Vec2(start_mm[0], start_mm[1]) / 1000.0;
  }  ///< [m]
  kinematics::Vec2 goal() const {
    return kinematics::Vec2(goal_mm[0], goal_mm[1]) / 1000.0;
  }  ///< [m]
  /// The thesis found no straight line in joint space.
  bool straight_line_impossible() const { return straight == kImpossible; }

  /// From the start point to the goal point (any modes) with `method` (nullopt: AUTO), seed 1.
  trajectory::PlanQuery query(std::optional<trajectory::Method> method) const {
    trajectory::PlanQuery query;
    query.start_tool = start();
    query.goal = goal();
    query.method = method;
    query.seed = 1;
    return query;
  }
};

inline const std::array<ThesisMove, 4> kThesisMoves{{
    {"move 1 (tables 8-10)", "1", {-20, 40}, {280, -70}, false, 0.213, 0.218, 0.290, 0.302},
    {"move 2 (tables 11-13)", "2", {-150, 225}, {150, 225}, false, 0.176, 0.232, 0.236, 0.270},
    {"move 3 (tables 14-16)",
     "3",
     {-308, -55},
     {308, -55},
     false,
     0.270,
     0.218,
     0.303,
     kImpossible},
    {"move 4, obstacles (tables 17-19)",
     "4, obstacles",
     {-180, 300},
     {180, 300},
     true,
     std::nullopt,
     0.286,
     0.316,
     kImpossible},
}};

/// DexTAR planners for the thesis moves: in free space and among the move-4 obstacles of
/// `deploy_dir`/obstacles/move4.yaml. Throws UsageError when that file is bad.
struct ThesisPlanners {
  explicit ThesisPlanners(const std::filesystem::path& deploy_dir);

  const trajectory::TrajectoryPlanner& planner(const ThesisMove& move) const {
    return move.obstacles ? among_obstacles : free_space;
  }
  const workspace::ObstacleSet& obstacles(const ThesisMove& move) const {
    return move.obstacles ? move4 : no_obstacles;
  }

  workspace::ObstacleSet move4;
  workspace::ObstacleSet no_obstacles;
  trajectory::TrajectoryPlanner free_space;
  trajectory::TrajectoryPlanner among_obstacles;
};

/// A uniformly drawn configuration that is free in its cell of `planner`'s map and at itself.
kinematics::Joints random_free_configuration(const trajectory::TrajectoryPlanner& planner,
                                             std::mt19937_64& random);

}  // namespace fivebar::cli
