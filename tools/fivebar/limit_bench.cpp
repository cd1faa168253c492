#include "fivebar/limit_bench.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "fivebar/cli_support.hpp"
#include "fivebar/collocation.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/time_optimal.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::cli {
namespace {

using trajectory::Method;
using trajectory::PlanStatus;
using trajectory::TrajectoryPlanner;

struct LimitMove {
  const char* name;
  std::array<double, 2> start_mm;
  std::array<double, 2> goal_mm;
  bool obstacles;
};

const std::array<LimitMove, 4> kLimitMoves{{
    {"1", {-20, 40}, {280, -70}, false},
    {"2", {-150, 225}, {150, 225}, false},
    {"3", {-308, -55}, {308, -55}, false},
    {"4, obstacles", {-180, 300}, {180, 300}, true},
}};

constexpr int kCoarse = 40;
constexpr int kFine = 80;

/// Velocities at 2N + 1 nodes from those at N + 1 (linear between nodes, as the motion is).
std::vector<Eigen::VectorXd> doubled(const std::vector<Eigen::VectorXd>& velocities) {
  std::vector<Eigen::VectorXd> dense;
  for (std::size_t k = 0; k + 1 < velocities.size(); ++k) {
    dense.push_back(velocities[k]);
    dense.push_back(0.5 * (velocities[k] + velocities[k + 1]));
  }
  dense.push_back(velocities.back());
  return dense;
}

/// Coarse then fine collocation from a guess; the fine result.
CollocationResult solve_refined(const CollocationProblem& problem, double duration,
                                const std::vector<Eigen::VectorXd>& coarse_guess) {
  const CollocationResult coarse = solve_collocation(problem, kCoarse, duration, coarse_guess);
  if (coarse.velocities.size() != static_cast<std::size_t>(kCoarse) + 1) return coarse;
  return solve_collocation(problem, kFine, coarse.duration, doubled(coarse.velocities));
}

std::string seconds(const CollocationResult& result) {
  if (!result.converged) return "not converged (" + result.message + ")";
  char text[64];
  std::snprintf(text, sizeof text, "%.4f", result.duration);
  return text;
}

std::string row(const LimitMove& move, const TrajectoryPlanner& planner, const workspace::ObstacleSet& obstacles) {
  trajectory::PlanQuery query;
  query.start_tool = kinematics::Vec2(move.start_mm[0], move.start_mm[1]) / 1000.0;
  query.goal = kinematics::Vec2(move.goal_mm[0], move.goal_mm[1]) / 1000.0;
  query.method = Method::TimeOptimal;
  const trajectory::PlanOutcome outcome = planner.plan(query);
  if (outcome.status != PlanStatus::Ok) return "| " + std::string(move.name) + " | " + outcome.message + " |\n";
  const auto& points = outcome.trajectory.points;
  const Joints start = points.front().position, goal = points.back().position;
  const model::ConstraintSet& limits = planner.dynamics().robot().planning;

  // The parameterization on one path: TOPP against collocation along the same path.
  const std::vector<planning::GoalCandidate> goals{{outcome.goal_mode, {0, 0}, goal}};
  const trajectory::TimeOptimalResult found = trajectory::plan_time_optimal(
      planner.dynamics(), planner.paths(), {start}, goals, limits, false);
  CollocationProblem problem{&planner.dynamics(), limits, {}, start, goal, nullptr};
  std::optional<trajectory::JointPath> path;
  CollocationResult fixed;
  double topp = 0.0;
  if (!found.ranked.empty()) {
    const trajectory::TimeOptimalCandidate& best = found.ranked.front();
    topp = best.timing.duration;
    path.emplace(best.points);
    problem.path = &*path;
    std::vector<Eigen::VectorXd> guess;
    for (int k = 0; k <= kCoarse; ++k) {
      guess.push_back(Eigen::VectorXd::Constant(1, best.timing.motion->path_state(topp * k / kCoarse).sd));
    }
    fixed = solve_refined(problem, topp, guess);
  }

  // The free path, from the planner's trajectory and from the straight line in joint space.
  problem.path = nullptr;
  problem.obstacles = obstacles;
  CollocationResult free = solve_refined(problem, outcome.trajectory.duration(),
                                         velocity_guess(outcome.trajectory, kCoarse));
  const trajectory::StraightLine line(start, goal, {limits.max_velocity, limits.max_acceleration_dynamic, limits.max_jerk},
                                      trajectory::StraightLine::Shape::Trapezoid);
  const trajectory::SampleResult straight = trajectory::sample(line, Method::StraightLine, 1e-3, planner.dynamics());
  if (straight.ok) {
    const CollocationResult other =
        solve_refined(problem, line.duration(), velocity_guess(straight.trajectory, kCoarse));
    if (other.converged && (!free.converged || other.duration < free.duration)) free = other;
  }

  std::ostringstream out;
  char text[256];
  std::snprintf(text, sizeof text, "| %s | %s to %s | %.4f | %.4f | ", move.name,
                std::string(model::to_string(outcome.start_mode)).c_str(),
                std::string(model::to_string(outcome.goal_mode)).c_str(), outcome.trajectory.duration(), topp);
  out << text << seconds(fixed) << " | " << seconds(free) << " | ";
  if (free.converged) {
    std::snprintf(text, sizeof text, "%+.2f %% | %.3f |", 100.0 * (outcome.trajectory.duration() - free.duration) / free.duration,
                  free.torque_between);
    out << text;
  } else {
    out << "- | - |";
  }
  out << "\n";
  return out.str();
}

}  // namespace

void run_limit_bench(const std::filesystem::path& out_dir, const std::filesystem::path& deploy_dir) {
  const workspace::ObstacleSet move4 = load_obstacles_option(deploy_dir / "obstacles/move4.yaml");
  const TrajectoryPlanner free_space(model::dextar(), {});
  workspace::MapOptions environment;
  environment.obstacles = move4;
  const TrajectoryPlanner among_obstacles(model::dextar(), environment);
  std::ostringstream report;
  report << "## Time-optimal planner against an independent optimum (fivebar bench limit)\n\n"
         << "DexTAR, planning constraints (52 rad/s, 500 rad/s^2, 20 N m). Collocation: direct "
         << "single shooting, " << kFine << " intervals of constant joint acceleration, SLSQP, "
         << "constraints at the nodes (exact interference: distal angle, proximal gap, tool disc "
         << "clear of the obstacles; no joint-space map), same start and goal configurations as "
         << "the planner's trajectory; free path from the planner's trajectory and from the "
         << "straight line, the better kept. Gap = (time-optimal - free optimum) / free optimum. "
         << "The last column is the largest torque / limit between the collocation nodes.\n\n"
         << "| move | modes | time-optimal (s) | TOPP on its path (s) | collocation, same path (s) "
         << "| collocation, free path (s) | gap | torque between nodes |\n"
         << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const LimitMove& move : kLimitMoves) {
    const std::string line = move.obstacles ? row(move, among_obstacles, move4) : row(move, free_space, {});
    std::cout << line << std::flush;
    report << line;
  }
  std::filesystem::create_directories(out_dir);
  const auto path = out_dir / "limit.md";
  std::ofstream(path) << report.str();
  std::cout << "\n" << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
