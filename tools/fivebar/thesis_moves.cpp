#include "fivebar/thesis_moves.hpp"

#include <cmath>

#include "fivebar/cli_support.hpp"

namespace fivebar::cli {
namespace {

workspace::MapOptions among(const workspace::ObstacleSet& obstacles) {
  workspace::MapOptions options;
  options.obstacles = obstacles;
  return options;
}

}  // namespace

ThesisPlanners::ThesisPlanners(const std::filesystem::path& deploy_dir)
    : move4(load_obstacles_option(deploy_dir / "obstacles/move4.yaml")),
      free_space(model::dextar(), {}),
      among_obstacles(model::dextar(), among(move4)) {}

kinematics::Joints random_free_configuration(const trajectory::TrajectoryPlanner& planner,
                                             std::mt19937_64& random) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (;;) {
    const kinematics::Joints q(angle(random), angle(random));
    if (planner.map().cell_at(q).state == kinematics::CellState::Free &&
        planner.paths().checker().verdict(q).state == kinematics::CellState::Free) {
      return q;
    }
  }
}

}  // namespace fivebar::cli
