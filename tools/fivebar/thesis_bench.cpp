#include "fivebar/thesis_bench.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"
#include "fivebar/workspace_commands.hpp"
#include "fivebar/workspace_pictures.hpp"

namespace fivebar::cli {
namespace {

using trajectory::Method;
using trajectory::PlanOutcome;
using trajectory::PlanQuery;
using trajectory::PlanStatus;
using trajectory::TrajectoryPlanner;

/// The methods benchmarked; nullopt is AUTO, the best of all.
constexpr std::array<std::optional<Method>, 7> kMethods{
    Method::TimeOptimal, Method::RandomSplines, Method::RandomSplinesFixed,
    Method::NlpFixed,    Method::StraightLine,  Method::StraightLineSmooth,
    std::nullopt};

std::optional<double> thesis_figure(const ThesisMove& move, std::optional<Method> method) {
  if (!method) return std::nullopt;
  switch (*method) {
    case Method::RandomSplines:
      return move.splines;
    case Method::RandomSplinesFixed:
      return move.splines_fixed;
    case Method::NlpFixed:
      return move.nlp;
    case Method::StraightLine:
      return move.straight;
    default:
      return std::nullopt;
  }
}

std::string seconds(std::optional<double> value) {
  if (!value) return "-";
  if (*value < 0.0) return "impossible";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", *value);
  return text;
}

std::string gain(double ours, std::optional<double> reference) {
  if (!reference || *reference <= 0.0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%+.1f %%", 100.0 * (*reference - ours) / *reference);
  return text;
}

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

/// Joint path in degrees on the principal turn, the pen lifted (NaN) where it wraps.
std::vector<plot::Point> joint_polyline(const trajectory::Trajectory& trajectory) {
  std::vector<plot::Point> points;
  std::optional<plot::Point> previous;
  for (const auto& sample : trajectory.points) {
    const plot::Point p{kinematics::wrap_angle(sample.position[0]) * kDegPerRad,
                        kinematics::wrap_angle(sample.position[1]) * kDegPerRad};
    if (previous && (std::abs(p.x - previous->x) > 180.0 || std::abs(p.y - previous->y) > 180.0)) {
      points.push_back({NAN, NAN});
    }
    points.push_back(p);
    previous = p;
  }
  return points;
}

/// The move's trajectories over the joint-space map and the Cartesian workspace (like thesis
/// figures 52-59), written to `path`.
void draw_move(const ThesisMove& move,
               const std::vector<std::pair<std::optional<Method>, PlanOutcome>>& results,
               const kinematics::FiveBar& five_bar, const std::filesystem::path& deploy_dir,
               const std::filesystem::path& path) {
  WorkspaceOptions options;
  options.quiet = true;
  options.area_step_mm = 2.0;
  if (move.obstacles) options.obstacles = (deploy_dir / "obstacles/move4.yaml").string();
  const WorkspaceScene scene = build_workspace_scene(options, {.loci = true, .coverage = true});
  plot::Figure figure(1800, 820, 1, 2);
  figure.title(std::string("DexTAR ") + move.name);
  plot::Axes& joints = figure.panel(0, 0);
  plot::Axes& cartesian = figure.panel(0, 1);
  draw_joint_map(joints, scene);
  draw_cartesian_workspace(cartesian, scene, std::nullopt);
  std::size_t colour = 0;
  for (const auto& [method, outcome] : results) {
    if (outcome.status != PlanStatus::Ok || !method) continue;
    const plot::Color color = plot::palette::series(colour++);
    const std::string label = std::string(trajectory::to_string(*method));
    joints.polyline(joint_polyline(outcome.trajectory), color, 2.0, false, label);
    std::vector<plot::Point> tool;
    for (const auto& sample : outcome.trajectory.points) {
      const auto c = five_bar.direct(sample.position);
      if (c) tool.push_back({c->x() * 1000.0, c->y() * 1000.0});
    }
    cartesian.polyline(tool, color, 2.0, false, label);
  }
  cartesian.markers({{move.start_mm[0], move.start_mm[1]}, {move.goal_mm[0], move.goal_mm[1]}},
                    plot::palette::kRed, 5.0, "start, goal");
  save_figure(figure, path);
}

std::string table(const ThesisMove& move, const TrajectoryPlanner& planner,
                  const std::filesystem::path& deploy_dir, const std::filesystem::path& picture) {
  std::vector<std::pair<std::optional<Method>, PlanOutcome>> results;
  for (const std::optional<Method> method : kMethods) {
    results.emplace_back(method, planner.plan(move.query(method)));
  }
  const auto duration_of = [&](Method method) -> std::optional<double> {
    for (const auto& [m, outcome] : results) {
      if (m == method && outcome.status == PlanStatus::Ok) return outcome.trajectory.duration();
    }
    return std::nullopt;
  };
  const auto straight = duration_of(Method::StraightLine);
  const auto nlp = duration_of(Method::NlpFixed);
  std::ostringstream out;
  char start_goal[128];
  std::snprintf(start_goal, sizeof start_goal, "(%g, %g) mm to (%g, %g) mm", move.start_mm[0],
                move.start_mm[1], move.goal_mm[0], move.goal_mm[1]);
  out << "### " << move.name << ": " << start_goal
      << (move.obstacles ? ", obstacles of deploy/obstacles/move4.yaml" : "") << "\n\n";
  out << "| method | ours (s) | thesis (s) | gain over straight line | gain over NLP | planning "
         "time (s) | modes |\n";
  out << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [method, outcome] : results) {
    out << "| "
        << (method ? std::string(trajectory::to_string(*method))
                   : "auto (" + std::string(trajectory::to_string(outcome.method)) + ")")
        << " | ";
    if (outcome.status == PlanStatus::Ok) {
      const double ours = outcome.trajectory.duration();
      char planning[32];
      std::snprintf(planning, sizeof planning, "%.4f", outcome.planning_time);
      out << seconds(ours) << " | " << seconds(thesis_figure(move, method)) << " | "
          << gain(ours, straight) << " | " << gain(ours, nlp) << " | " << planning << " | "
          << model::to_string(outcome.start_mode) << " to " << model::to_string(outcome.goal_mode)
          << (outcome.validation.enters_restricted ? ", restricted band" : "") << " |\n";
    } else {
      out << trajectory::to_string(outcome.status) << " | " << seconds(thesis_figure(move, method))
          << " | - | - | - | " << outcome.message << " |\n";
    }
  }
  draw_move(move, results, planner.dynamics().kinematics(), deploy_dir, picture);
  out << "\n![" << move.name << "](" << picture.filename().string() << ")\n\n";
  return out.str();
}

/// Thesis 7.2.6 (DESIGN.md §4, move 5): a 150 mm circle followed in "-+" without a mode change
/// (the thesis timed it with equal steps, then an NLP; the planner times the spline through the
/// IK of its points by TOPP-RA); its centre (-230, -70) mm is where "-+" holds the whole circle.
constexpr double kCircleThesis = 0.911;  // [s]

std::string circle_table(const TrajectoryPlanner& planner) {
  const kinematics::Vec2 centre(-0.230, -0.070);
  const double radius = 0.075;  // [m]
  PlanQuery query;
  query.cartesian_path = trajectory::circle_points(centre, radius, 48);
  query.start_tool = query.cartesian_path.front();
  query.start_mode = model::WorkingMode::MinusPlus;
  const PlanOutcome outcome = planner.plan(query);
  std::ostringstream out;
  out << "### move 5, circle (7.2.6): 150 mm diameter, centre (-230, -70) mm, mode -+\n\n"
      << "| method | ours (s) | thesis (s) | planning time (s) | largest distance to the circle "
         "(mm) |\n"
      << "| --- | --- | --- | --- | --- |\n";
  if (outcome.status != PlanStatus::Ok) {
    out << "| cartesian | " << trajectory::to_string(outcome.status) << " | "
        << seconds(kCircleThesis) << " | - | " << outcome.message << " |\n\n";
    return out.str();
  }
  double deviation = 0.0;  // [m]
  for (const auto& sample : outcome.trajectory.points) {
    const auto tool = planner.dynamics().kinematics().direct(sample.position);
    if (tool) deviation = std::max(deviation, std::abs((*tool - centre).norm() - radius));
  }
  char row[160];
  std::snprintf(row, sizeof row, "| cartesian | %.3f | %.3f | %.4f | %.2f |\n\n",
                outcome.trajectory.duration(), kCircleThesis, outcome.planning_time,
                deviation * 1000.0);
  out << row;
  return out.str();
}

}  // namespace

void run_thesis_bench(const std::filesystem::path& out_dir,
                      const std::filesystem::path& deploy_dir) {
  const ThesisPlanners planners(deploy_dir);
  std::ostringstream report;
  report << "## Thesis moves on DexTAR, our implementations (fivebar bench thesis)\n\n"
         << "Planning constraints of thesis table 7 (52 rad/s, 220 rad/s^2 without dynamics, "
         << "500 rad/s^2 with, 20 N m). Thesis figures from DESIGN.md §4. Every trajectory here "
         << "passed the validator (limits, torque from our dynamic model, the interference map "
         << "between samples).\n\n";
  std::filesystem::create_directories(out_dir);
  for (std::size_t i = 0; i < kThesisMoves.size(); ++i) {
    const ThesisMove& move = kThesisMoves[i];
    report << table(move, planners.planner(move), deploy_dir,
                    out_dir / ("move" + std::to_string(i + 1) + ".png"));
  }
  report << circle_table(planners.free_space);
  const auto path = out_dir / "thesis.md";
  std::ofstream(path) << report.str();
  std::cout << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
