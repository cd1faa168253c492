// `fivebar workspace [--export-map F] [--export-loci F] [--area] [--png F]` and `fivebar path`.
#include "fivebar/workspace_commands.hpp"

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

#include "fivebar/commands.hpp"
#include "fivebar/planning/planner.hpp"
#include "fivebar/workspace/paving.hpp"
#include "fivebar/workspace_pictures.hpp"

namespace fivebar::cli {
namespace {

using kinematics::Joints;
using kinematics::Vec2;
using model::WorkingMode;

constexpr double kDeg = std::numbers::pi / 180.0;

struct PathOptions {
  CommonOptions common;
  std::string from;
  std::string to;
  std::string start_mode = "-+";
  std::string obstacles;
  double resolution_deg = 1.0;
  bool allow_restricted = false;
  bool grid = false;
  bool no_reduce = false;
  unsigned threads = 0;
};

/// Progress bar on stderr, redrawn when the percentage changes.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)) {}
  ~ProgressBar() {
    if (shown_ >= 0) std::fputc('\n', stderr);
  }
  void operator()(double fraction) {
    const int percent = static_cast<int>(std::lround(fraction * 100.0));
    if (percent == shown_) return;
    shown_ = percent;
    const int filled = percent * 30 / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(30 - filled, ' ').c_str(), percent);
    std::fflush(stderr);
  }

 private:
  std::string label_;
  int shown_ = -1;
};

workspace::GridSpec grid_option(double resolution_deg) {
  try {
    return workspace::GridSpec::from_resolution(resolution_deg * kDeg);
  } catch (const std::invalid_argument& error) {
    throw UsageError(std::string("--resolution-deg: ") + error.what());
  }
}

workspace::ObstacleSet obstacles_option(const std::string& path) {
  if (path.empty()) return {};
  try {
    return workspace::load_obstacles(path);
  } catch (const workspace::ObstacleError& error) {
    throw UsageError(error.what());
  }
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream file(path);
  if (!file || !(file << text)) throw UsageError("cannot write '" + path + "'");
}

nlohmann::json polylines(const std::vector<workspace::Polyline>& lines) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& line : lines) {
    nlohmann::json points = nlohmann::json::array();
    for (const Vec2& p : line) points.push_back({p.x(), p.y()});
    list.push_back(points);
  }
  return list;
}

nlohmann::json area_json(const workspace::AreaFigures& figures) {
  constexpr double kMm2 = 1e6;
  nlohmann::json per_mode;
  for (const WorkingMode mode : model::kAllWorkingModes) {
    per_mode[std::string(model::to_string(mode))] =
        std::round(figures.per_mode[static_cast<int>(mode)] * kMm2);
  }
  return {{"total_mm2", std::round(figures.total * kMm2)},
          {"per_mode_mm2", per_mode},
          {"single_mode_best_mm2", std::round(figures.single_mode_best * kMm2)},
          {"best_mode", std::string(model::to_string(figures.best_mode))}};
}

void print_area(const workspace::AreaFigures& figures, const char* title) {
  std::printf("  %s: total %.0f mm^2, best single mode %s %.0f mm^2\n    per mode:", title,
              figures.total * 1e6, std::string(model::to_string(figures.best_mode)).c_str(),
              figures.single_mode_best * 1e6);
  for (const WorkingMode mode : model::kAllWorkingModes) {
    std::printf("  %s %.0f", std::string(model::to_string(mode)).c_str(),
                figures.per_mode[static_cast<int>(mode)] * 1e6);
  }
  std::printf(" mm^2\n");
}

void run_workspace(const WorkspaceOptions& options) {
  const bool picture = !options.png.empty();
  if (picture) check_output_path(options.png, "--png");
  const bool summary =
      options.export_map.empty() && options.export_loci.empty() && !options.area && !picture;
  const WorkspaceScene scene = build_workspace_scene(
      options, {!options.export_loci.empty() || picture, options.area || picture});
  const workspace::JointMap& map = scene.map;
  if (!options.export_map.empty()) {
    const nlohmann::json document{{"resolution", map.grid().resolution()},
                                  {"origin", {map.grid().origin(), map.grid().origin()}},
                                  {"size", {map.size(), map.size()}},
                                  {"states", map.states_string()}};
    write_file(options.export_map, document.dump() + "\n");
  }
  if (!options.export_loci.empty()) {
    const auto loci_json = [](const workspace::Loci& loci) {
      return nlohmann::json{{"joint", polylines(loci.joint)},
                            {"cartesian", polylines(loci.cartesian)}};
    };
    write_file(options.export_loci, nlohmann::json{{"type1", loci_json(scene.loci.type1)},
                                                   {"type2", loci_json(scene.loci.type2)}}
                                            .dump() +
                                        "\n");
  }
  if (picture) save_figure(workspace_figure(scene), options.png);
  if (options.area) {
    const auto report = workspace::workspace_area(scene.coverage);
    if (options.common.json) {
      nlohmann::json document = area_json(report.full);
      document["with_restricted"] = area_json(report.with_restricted);
      document["robot"] = scene.five_bar.robot().name;
      document["step_m"] = report.step;
      document["map_resolution"] = map.grid().resolution();
      print_json(document);
    } else {
      std::printf("%s workspace area (Cartesian step %g mm, joint map %g deg)\n",
                  scene.five_bar.robot().name.c_str(), report.step * 1e3,
                  map.grid().resolution() / kDeg);
      print_area(report.full, "full constraints");
      print_area(report.with_restricted, "restricted band counted");
    }
  }
  if (!summary) return;
  const auto free = workspace::Paving::build(map, false);
  const nlohmann::json document{{"robot", scene.five_bar.robot().name},
                                {"resolution", map.grid().resolution()},
                                {"size", {map.size(), map.size()}},
                                {"free", map.count(kinematics::CellState::Free)},
                                {"restricted", map.count(kinematics::CellState::Restricted)},
                                {"blocked", map.count(kinematics::CellState::Blocked)},
                                {"boxes", free.boxes().size()},
                                {"edges", free.edge_count()}};
  if (options.common.json) {
    print_json(document);
    return;
  }
  std::printf("%s joint-space map %d x %d (%g deg): %zu free, %zu restricted, %zu blocked cells\n",
              scene.five_bar.robot().name.c_str(), map.size(), map.size(),
              map.grid().resolution() / kDeg, map.count(kinematics::CellState::Free),
              map.count(kinematics::CellState::Restricted),
              map.count(kinematics::CellState::Blocked));
  std::printf("  paving of the free cells: %zu boxes, %zu directed edges\n", free.boxes().size(),
              free.edge_count());
}

Vec2 point_option(const std::string& text, const char* name, const Units& units) {
  const auto [x, y] = parse_pair(text, name);
  return {units.length_in(x), units.length_in(y)};
}

nlohmann::json joints_json(const Joints& q) {
  return {q[0], q[1]};
}

void run_path(const PathOptions& options) {
  const Units& units = options.common.units;
  const Vec2 from = point_option(options.from, "--from", units);
  const Vec2 to = point_option(options.to, "--to", units);
  const auto start_mode = model::parse_working_mode(options.start_mode);
  if (!start_mode) throw UsageError("--start-mode must be --, -+, +- or ++");
  workspace::MapOptions map_options;
  map_options.grid = grid_option(options.resolution_deg);
  map_options.obstacles = obstacles_option(options.obstacles);
  map_options.threads = options.threads;
  kinematics::FiveBar five_bar(load_robot_option(options.common.robot));
  const auto start = five_bar.inverse(from, *start_mode);
  const bool start_valid =
      start && five_bar.direct(*start) && (*five_bar.direct(*start) - from).norm() < 1e-9;
  planning::PlanResult result;
  if (!start_valid) {
    result.status = planning::Status::Unreachable;
    result.message = "the start point is not reachable in working mode " + options.start_mode;
  } else {
    const planning::Planner planner(std::move(five_bar), std::move(map_options));
    planning::PlanRequest request;
    request.start = *start;
    request.goal = to;
    request.allow_restricted = options.allow_restricted;
    request.search = options.grid ? planning::SearchSpace::Grid : planning::SearchSpace::Graph;
    request.reduce = !options.no_reduce;
    result = planner.plan(request);
  }
  if (options.common.json) {
    nlohmann::json candidates = nlohmann::json::array();
    for (const auto& candidate : result.candidates) {
      nlohmann::json waypoints = nlohmann::json::array();
      for (const Joints& q : candidate.path.waypoints) waypoints.push_back(joints_json(q));
      candidates.push_back({{"status", planning::to_string(candidate.path.status)},
                            {"message", candidate.path.message},
                            {"mode", std::string(model::to_string(candidate.goal.mode))},
                            {"turns", {candidate.goal.turns[0], candidate.goal.turns[1]}},
                            {"goal", joints_json(candidate.goal.q)},
                            {"length", candidate.path.length},
                            {"cost", candidate.path.cost},
                            {"waypoints", waypoints}});
    }
    print_json({{"status", planning::to_string(result.status)},
                {"message", result.message},
                {"start", start ? joints_json(*start) : nlohmann::json(nullptr)},
                {"best", result.best ? nlohmann::json(*result.best) : nlohmann::json(nullptr)},
                {"candidates", candidates}});
    return;
  }
  std::printf("path %s: %s%s%s\n", options.common.robot.c_str(),
              std::string(planning::to_string(result.status)).c_str(),
              result.message.empty() ? "" : ": ", result.message.c_str());
  for (std::size_t i = 0; i < result.candidates.size(); ++i) {
    const auto& candidate = result.candidates[i];
    std::printf("%s %s turns (%+d, %+d): %s", result.best == i ? "*" : " ",
                std::string(model::to_string(candidate.goal.mode)).c_str(), candidate.goal.turns[0],
                candidate.goal.turns[1],
                std::string(planning::to_string(candidate.path.status)).c_str());
    if (candidate.path.status != planning::Status::Ok) {
      std::printf("\n");
      continue;
    }
    std::printf(", length %.4f %s,", units.angle_out(candidate.path.length), units.angle_unit());
    for (const Joints& q : candidate.path.waypoints) {
      std::printf(" (%.4f, %.4f)", units.angle_out(q[0]), units.angle_out(q[1]));
    }
    std::printf("\n");
  }
}

}  // namespace

WorkspaceScene build_workspace_scene(const WorkspaceOptions& options, SceneParts parts) {
  workspace::MapOptions map_options;
  map_options.grid = grid_option(options.resolution_deg);
  map_options.obstacles = obstacles_option(options.obstacles);
  map_options.threads = options.threads;
  if (!std::isfinite(options.area_step_mm) || options.area_step_mm <= 0.0) {
    throw UsageError("--area-step-mm must be a positive number");
  }
  const bool show_progress = !options.quiet && map_options.grid.cells_per_turn > 360;
  kinematics::FiveBar five_bar(load_robot_option(options.common.robot));
  std::unique_ptr<ProgressBar> bar;
  if (show_progress) {
    bar = std::make_unique<ProgressBar>("map");
    map_options.progress = [&bar](double f) { (*bar)(f); };
  }
  workspace::JointMap map = workspace::JointMap::build(five_bar, map_options);
  bar.reset();
  WorkspaceScene scene{five_bar, map_options.obstacles, std::move(map), {}, {}};
  if (parts.loci) {
    scene.loci = workspace::singularity_loci(scene.five_bar,
                                             std::min(0.5 * kDeg, scene.map.grid().resolution()));
  }
  if (parts.coverage) {
    workspace::CoverageOptions coverage;
    coverage.step = options.area_step_mm / 1000.0;
    coverage.threads = options.threads;
    scene.coverage = workspace::cartesian_coverage(scene.five_bar, scene.map, coverage);
  }
  return scene;
}

void register_workspace_commands(CLI::App& app) {
  auto ws = std::make_shared<WorkspaceOptions>();
  CLI::App* command = app.add_subcommand(
      "workspace",
      "joint-space map of the robot (with obstacles): summary, exports, areas, pictures");
  add_common_options(*command, ws->common);
  command->add_option("--resolution-deg", ws->resolution_deg, "map resolution [deg]")
      ->capture_default_str();
  command->add_option("--obstacles", ws->obstacles, "obstacle YAML file");
  command->add_option("--export-map", ws->export_map, "write the map as JSON to this file");
  command->add_option("--export-loci", ws->export_loci,
                      "write the singularity loci (joint and Cartesian polylines) as JSON");
  command->add_option("--png", ws->png,
                      "draw the joint-space map and the Cartesian workspace per mode to this PNG");
  command->add_flag("--area", ws->area, "Cartesian workspace area per working mode and in total");
  command->add_option("--area-step-mm", ws->area_step_mm, "Cartesian sampling step for --area [mm]")
      ->capture_default_str();
  command->add_option("--threads", ws->threads, "worker threads (0: one per core)");
  command->add_flag("--quiet", ws->quiet, "no progress bar");
  command->callback([ws] { run_workspace(*ws); });

  auto path = std::make_shared<PathOptions>();
  CLI::App* path_command = app.add_subcommand(
      "path", "A* joint-space paths from a point to every goal candidate of another point");
  add_common_options(*path_command, path->common);
  path_command->add_option("--from", path->from, "start point X,Y (m, or mm with --mm)")
      ->required();
  path_command->add_option("--to", path->to, "goal point X,Y (m, or mm with --mm)")->required();
  path_command->add_option("--start-mode", path->start_mode, "working mode at the start")
      ->capture_default_str();
  path_command->add_option("--obstacles", path->obstacles, "obstacle YAML file");
  path_command->add_option("--resolution-deg", path->resolution_deg, "map resolution [deg]")
      ->capture_default_str();
  path_command->add_flag("--allow-restricted", path->allow_restricted,
                         "may cross the restricted distal-angle band");
  path_command->add_flag("--grid", path->grid, "search the grid instead of the box graph");
  path_command->add_flag("--no-reduce", path->no_reduce, "keep every waypoint of the search");
  path_command->add_option("--threads", path->threads, "worker threads (0: one per core)");
  path_command->callback([path] { run_path(*path); });
}

}  // namespace fivebar::cli
