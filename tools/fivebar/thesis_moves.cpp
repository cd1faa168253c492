#include "fivebar/thesis_moves.hpp"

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

}  // namespace fivebar::cli
