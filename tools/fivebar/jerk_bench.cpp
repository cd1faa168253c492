#include "fivebar/jerk_bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace fivebar::cli {
namespace {

using trajectory::Method;
using trajectory::PlanOutcome;
using trajectory::PlanQuery;
using trajectory::PlanStatus;
using trajectory::TrajectoryPlanner;

constexpr std::uint64_t kSeed = 2026;

/// One query planned without and with the robot's jerk limit.
struct Pair {
  PlanOutcome free;
  PlanOutcome bounded;

  bool ok() const { return free.status == PlanStatus::Ok && bounded.status == PlanStatus::Ok; }
  double ratio() const { return bounded.trajectory.duration() / free.trajectory.duration(); }
};

Pair plan_pair(const TrajectoryPlanner& planner, PlanQuery query) {
  query.method = Method::TimeOptimal;
  Pair pair;
  pair.free = planner.plan(query);
  query.limits.max_jerk.setConstant(planner.dynamics().robot().planning.max_jerk);
  pair.bounded = planner.plan(query);
  return pair;
}

std::string row(const std::string& label, const Pair& pair) {
  if (!pair.ok()) {
    return "| " + label + " | " +
           (pair.free.status == PlanStatus::Ok ? pair.bounded : pair.free).message + " |\n";
  }
  char text[256];
  std::snprintf(text, sizeof text, "| %s | %.4f | %.4f | %+.1f %% | %.1f | %.1f |\n", label.c_str(),
                pair.free.trajectory.duration(), pair.bounded.trajectory.duration(),
                100.0 * (pair.ratio() - 1.0), 1e3 * pair.free.planning_time,
                1e3 * pair.bounded.planning_time);
  return text;
}

}  // namespace

void run_jerk_bench(const std::filesystem::path& out_dir, const std::filesystem::path& deploy_dir,
                    int random_moves) {
  const ThesisPlanners planners(deploy_dir);
  const double jerk = planners.free_space.dynamics().robot().planning.max_jerk;
  std::ostringstream report;
  report << "## Jerk-limited time-optimal motions (fivebar bench jerk)\n\n"
         << "DexTAR, planning constraints, time-optimal method: without a jerk bound and with "
         << jerk << " rad/s^3 (every sample within it, checked by the validator at 1 ms). "
         << "Planning times as the planner reports them.\n\n"
         << "| move | unbounded (s) | jerk-limited (s) | longer by | planned in (ms) | "
         << "jerk-limited planned in (ms) |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const ThesisMove& move : kThesisMoves) {
    const std::string line = row(move.label, plan_pair(planners.planner(move), move.query({})));
    std::cout << line << std::flush;
    report << line;
  }
  std::mt19937_64 random(kSeed);
  std::vector<double> ratios;
  int refused = 0;
  const TrajectoryPlanner& planner = planners.free_space;
  for (int i = 0; i < random_moves; ++i) {
    PlanQuery query;
    query.start_joints = random_free_configuration(planner, random);
    query.goal =
        *planner.dynamics().kinematics().direct(random_free_configuration(planner, random));
    query.seed = 1;
    const Pair pair = plan_pair(planner, query);
    if (!pair.ok()) {
      ++refused;
      continue;
    }
    ratios.push_back(pair.ratio());
  }
  if (!ratios.empty()) {
    std::sort(ratios.begin(), ratios.end());
    const auto within =
        std::count_if(ratios.begin(), ratios.end(), [](double r) { return r <= 1.05; });
    char text[256];
    std::snprintf(text, sizeof text,
                  "| %zu random moves (seed %llu) | | median %+.1f %%, 90th percentile %+.1f %%, "
                  "largest %+.1f %% | %lld within 5 %% | |\n",
                  ratios.size(), static_cast<unsigned long long>(kSeed),
                  100.0 * (ratios[ratios.size() / 2] - 1.0),
                  100.0 * (ratios[ratios.size() * 9 / 10] - 1.0), 100.0 * (ratios.back() - 1.0),
                  static_cast<long long>(within));
    std::cout << text;
    report << text;
  }
  if (refused > 0) report << "\n" << refused << " random moves had no time-optimal plan.\n";
  std::filesystem::create_directories(out_dir);
  const auto path = out_dir / "jerk.md";
  std::ofstream(path) << report.str();
  std::cout << "\n" << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
