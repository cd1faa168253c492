#include "fivebar/limit_bench.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>

#include "fivebar/cli_support.hpp"
#include "fivebar/collocation/collocation.hpp"
#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/time_optimal.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::cli {
namespace {

using kinematics::Joints;
using trajectory::Method;
using trajectory::PlanStatus;
using trajectory::TrajectoryPlanner;

constexpr int kCoarse = 40;
constexpr int kFine = 80;

/// Collocation on two grids and the Richardson extrapolation of the pair: the error of constant
/// accelerations over steps h is first order in h, so 2 T(h/2) - T(h) estimates T(0).
struct Estimate {
  collocation::Result coarse;
  collocation::Result fine;

  bool converged() const { return coarse.converged && fine.converged; }
  double extrapolated() const { return 2.0 * fine.duration - coarse.duration; }
};

/// Velocities of an initial guess at N + 1 equal times.
using Guess = std::function<std::vector<Eigen::VectorXd>(int intervals)>;

/// Coarse collocation from a guess; the fine one from the coarse solution and from the guess,
/// the faster kept (SLSQP may stall at the coarse solution).
Estimate solve_refined(const collocation::Problem& problem, double duration, const Guess& guess) {
  Estimate estimate;
  estimate.coarse = collocation::solve(problem, kCoarse, duration, guess(kCoarse));
  estimate.fine = collocation::solve(problem, kFine, duration, guess(kFine));
  if (estimate.coarse.converged) {
    collocation::Result refined =
        collocation::solve(problem, kFine, estimate.coarse.duration,
                           trajectory::with_midpoints(estimate.coarse.velocities));
    if (refined.converged &&
        (!estimate.fine.converged || refined.duration < estimate.fine.duration)) {
      estimate.fine = std::move(refined);
    }
  }
  return estimate;
}

/// "T(40) / T(80) / extrapolated" [s], or why not.
std::string seconds(const Estimate& estimate) {
  if (!estimate.converged()) {
    return "not converged (" +
           (estimate.coarse.converged ? estimate.fine : estimate.coarse).message + ")";
  }
  char text[96];
  std::snprintf(text, sizeof text, "%.4f / %.4f / %.4f", estimate.coarse.duration,
                estimate.fine.duration, estimate.extrapolated());
  return text;
}

std::string row(const ThesisMove& move, const TrajectoryPlanner& planner,
                const workspace::ObstacleSet& obstacles) {
  const trajectory::PlanOutcome outcome = planner.plan(move.query(Method::TimeOptimal));
  if (outcome.status != PlanStatus::Ok)
    return "| " + std::string(move.label) + " | " + outcome.message + " |\n";
  const auto& points = outcome.trajectory.points;
  const Joints start = points.front().position, goal = points.back().position;
  const model::ConstraintSet& limits = planner.dynamics().robot().planning;

  // The parameterization on one path: TOPP against collocation along the same path.
  const std::vector<planning::GoalCandidate> goals{{outcome.goal_mode, {0, 0}, goal}};
  const trajectory::TimeOptimalResult found =
      trajectory::plan_time_optimal(planner.dynamics(), planner.paths(), {start}, goals, limits,
                                    false, trajectory::Termination::after(1.0));
  collocation::Problem problem{&planner.dynamics(), limits, {}, start, goal, nullptr};
  std::optional<trajectory::JointPath> path;
  Estimate fixed;
  double topp = 0.0;
  if (!found.ranked.empty()) {
    const trajectory::TimeOptimalCandidate& best = found.ranked.front();
    topp = best.timing.duration;
    path.emplace(best.points);
    problem.path = &*path;
    fixed = solve_refined(problem, topp, [&](int intervals) {
      std::vector<Eigen::VectorXd> velocities;
      for (int k = 0; k <= intervals; ++k) {
        velocities.push_back(
            Eigen::VectorXd::Constant(1, best.timing.motion->path_state(topp * k / intervals).sd));
      }
      return velocities;
    });
  }

  // The free path, from the planner's trajectory and from the straight line in joint space.
  problem.path = nullptr;
  problem.obstacles = obstacles;
  Estimate free = solve_refined(problem, outcome.trajectory.duration(), [&](int intervals) {
    return collocation::velocity_guess(outcome.trajectory, intervals);
  });
  const trajectory::StraightLine line(
      start, goal, {limits.max_velocity, limits.max_acceleration_dynamic, limits.max_jerk},
      trajectory::StraightLine::Shape::Trapezoid);
  const trajectory::SampleResult straight =
      trajectory::sample(line, Method::StraightLine, 1e-3, planner.dynamics());
  if (straight.ok) {
    const Estimate other = solve_refined(problem, line.duration(), [&](int intervals) {
      return collocation::velocity_guess(straight.trajectory, intervals);
    });
    if (other.converged() && (!free.converged() || other.extrapolated() < free.extrapolated()))
      free = other;
  }

  std::ostringstream out;
  char text[256];
  std::snprintf(text, sizeof text, "| %s | %s to %s | %.4f | %.4f | ", move.label,
                std::string(model::to_string(outcome.start_mode)).c_str(),
                std::string(model::to_string(outcome.goal_mode)).c_str(),
                outcome.trajectory.duration(), topp);
  out << text << seconds(fixed) << " | " << seconds(free) << " | ";
  if (free.converged()) {
    std::snprintf(
        text, sizeof text, "%+.2f %% | %.3f |",
        100.0 * (outcome.trajectory.duration() - free.extrapolated()) / free.extrapolated(),
        free.fine.torque_between);
    out << text;
  } else {
    out << "- | - |";
  }
  out << "\n";
  return out.str();
}

}  // namespace

void run_limit_bench(const std::filesystem::path& out_dir,
                     const std::filesystem::path& deploy_dir) {
  const ThesisPlanners planners(deploy_dir);
  std::ostringstream report;
  report << "## Time-optimal planner against an independent optimum (fivebar bench limit)\n\n"
         << "DexTAR, planning constraints (52 rad/s, 500 rad/s^2, 20 N m). Collocation: direct "
         << "single shooting, " << kCoarse << " then " << kFine << " time steps of constant "
         << "acceleration (joint, or along the path), SLSQP, limits at both ends of every step, "
         << "exact interference at the nodes (distal angle, proximal gap, tool disc clear of the "
         << "obstacles; no joint-space map), the planner's start and goal configurations; free "
         << "path from the planner's trajectory and from the straight line, the better kept. "
         << "Durations T(" << kCoarse << ") / T(" << kFine << ") / extrapolated 2 T(" << kFine
         << ") - T(" << kCoarse << "). Gap = (time-optimal - extrapolated free optimum) / "
         << "extrapolated free optimum. Last column: largest torque / limit between the nodes of "
         << "the free solution.\n\n"
         << "| move | modes | time-optimal (s) | TOPP on its path (s) | collocation, same path (s) "
         << "| collocation, free path (s) | gap | torque between nodes |\n"
         << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ThesisMove& move : kThesisMoves) {
    const std::string line = row(move, planners.planner(move), planners.obstacles(move));
    std::cout << line << std::flush;
    report << line;
  }
  std::filesystem::create_directories(out_dir);
  const auto path = out_dir / "limit.md";
  std::ofstream(path) << report.str();
  std::cout << "\n" << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
