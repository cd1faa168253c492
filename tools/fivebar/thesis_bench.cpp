#include "fivebar/thesis_bench.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::cli {
namespace {

using trajectory::Method;
using trajectory::PlanOutcome;
using trajectory::PlanQuery;
using trajectory::PlanStatus;
using trajectory::TrajectoryPlanner;

/// One test move of thesis 7.2 and the thesis's results (DESIGN.md §4) [s]; nullopt: not given,
/// a negative value: the thesis found it impossible.
struct ThesisMove {
  const char* name;
  std::array<double, 2> start_mm;
  std::array<double, 2> goal_mm;
  bool obstacles;
  std::optional<double> splines;
  std::optional<double> splines_fixed;
  std::optional<double> nlp;
  std::optional<double> straight;
};

constexpr double kImpossible = -1.0;

const std::array<ThesisMove, 4> kMoves{{
    {"move 1 (tables 8-10)", {-20, 40}, {280, -70}, false, 0.213, 0.218, 0.290, 0.302},
    {"move 2 (tables 11-13)", {-150, 225}, {150, 225}, false, 0.176, 0.232, 0.236, 0.270},
    {"move 3 (tables 14-16)", {-308, -55}, {308, -55}, false, 0.270, 0.218, 0.303, kImpossible},
    {"move 4, obstacles (tables 17-19)", {-180, 300}, {180, 300}, true, std::nullopt, 0.286, 0.316,
     kImpossible},
}};

constexpr std::array<Method, 6> kMethods{Method::TimeOptimal,  Method::RandomSplines,
                                         Method::RandomSplinesFixed, Method::NlpFixed,
                                         Method::StraightLine, Method::StraightLineSmooth};

std::optional<double> thesis_figure(const ThesisMove& move, Method method) {
  switch (method) {
    case Method::RandomSplines: return move.splines;
    case Method::RandomSplinesFixed: return move.splines_fixed;
    case Method::NlpFixed: return move.nlp;
    case Method::StraightLine: return move.straight;
    default: return std::nullopt;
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

std::string table(const ThesisMove& move, const TrajectoryPlanner& planner) {
  std::vector<std::pair<Method, PlanOutcome>> results;
  for (const Method method : kMethods) {
    PlanQuery query;
    query.start_tool = kinematics::Vec2(move.start_mm[0], move.start_mm[1]) / 1000.0;
    query.goal = kinematics::Vec2(move.goal_mm[0], move.goal_mm[1]) / 1000.0;
    query.method = method;
    query.seed = 1;
    results.emplace_back(method, planner.plan(query));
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
  out << "### " << move.name << ": " << start_goal << (move.obstacles ? ", obstacles of deploy/obstacles/move4.yaml" : "") << "\n\n";
  out << "| method | ours (s) | thesis (s) | gain over straight line | gain over NLP | planning time (s) | modes |\n";
  out << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [method, outcome] : results) {
    out << "| " << trajectory::to_string(method) << " | ";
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
  out << "\n";
  return out.str();
}

}  // namespace

void run_thesis_bench(const std::filesystem::path& out_dir, const std::filesystem::path& deploy_dir) {
  const model::RobotModel robot = model::dextar();
  const TrajectoryPlanner free_space(robot, {});
  workspace::MapOptions with_obstacles;
  try {
    with_obstacles.obstacles = workspace::load_obstacles(deploy_dir / "obstacles/move4.yaml");
  } catch (const std::exception& error) {
    throw UsageError(error.what());
  }
  const TrajectoryPlanner among_obstacles(robot, with_obstacles);

  std::ostringstream report;
  report << "## Thesis moves on DexTAR, our implementations (fivebar bench thesis)\n\n"
         << "Planning constraints of thesis table 7 (52 rad/s, 220 rad/s^2 without dynamics, "
         << "500 rad/s^2 with, 20 N m). Thesis figures from DESIGN.md §4. Every trajectory here "
         << "passed the validator (limits, torque from our dynamic model, the interference map "
         << "between samples).\n\n";
  for (const ThesisMove& move : kMoves) {
    report << table(move, move.obstacles ? among_obstacles : free_space);
  }
  std::filesystem::create_directories(out_dir);
  const auto path = out_dir / "thesis.md";
  std::ofstream(path) << report.str();
  std::cout << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
