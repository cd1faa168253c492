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
  double jerk = 0.0;  ///< the limit [rad/s^3]

  bool ok() const { return free.status == PlanStatus::Ok && bounded.status == PlanStatus::Ok; }
  double ratio() const { return bounded.trajectory.duration() / free.trajectory.duration(); }
  /// What ramping the unbounded motion's acceleration from rest and back to rest costs, to first
  /// order: half of each end's peak joint acceleration (at the samples next to the ends, where
  /// the samples at rest hold none) over the jerk limit, a / j in all (any jerk-limited motion
  /// from rest to rest at that acceleration loses it), over its duration.
  double ramps() const {
    const auto& points = free.trajectory.points;
    const double ends = points[1].acceleration.cwiseAbs().maxCoeff() +
                        points[points.size() - 2].acceleration.cwiseAbs().maxCoeff();
    return ends / (2.0 * jerk) / free.trajectory.duration();
  }
};

Pair plan_pair(const TrajectoryPlanner& planner, PlanQuery query) {
  query.method = Method::TimeOptimal;
  Pair pair;
  pair.free = planner.plan(query);
  pair.jerk = planner.dynamics().robot().planning.max_jerk;
  query.limits.max_jerk.setConstant(pair.jerk);
  pair.bounded = planner.plan(query);
  return pair;
}

std::string row(const std::string& label, const Pair& pair) {
  if (!pair.ok()) {
    return "| " + label + " | " +
           (pair.free.status == PlanStatus::Ok ? pair.bounded : pair.free).message + " |\n";
  }
  char text[256];
  std::snprintf(text, sizeof text,
                "| %s | %.4f | %.4f | %+.1f %% | %+.1f %% | %+.1f %% | %.1f | %.1f |\n",
                label.c_str(), pair.free.trajectory.duration(), pair.bounded.trajectory.duration(),
                100.0 * (pair.ratio() - 1.0), 100.0 * pair.ramps(),
                100.0 * (pair.ratio() - 1.0 - pair.ramps()), 1e3 * pair.free.planning_time,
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
         << "Planning times as the planner reports them. The ramps from and to rest: half of each "
         << "end's peak joint acceleration of the unbounded motion over the jerk limit, what any "
         << "jerk-limited motion from rest to rest at that acceleration loses (to first order); "
         << "beyond them: what the jerk limit costs on top.\n\n"
         << "| move | unbounded (s) | jerk-limited (s) | longer by | ramps from and to rest | "
         << "beyond them | planned in (ms) | jerk-limited planned in (ms) |\n"
         << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ThesisMove& move : kThesisMoves) {
    const std::string line = row(move.label, plan_pair(planners.planner(move), move.query({})));
    std::cout << line << std::flush;
    report << line;
  }
  std::mt19937_64 random(kSeed);
  std::vector<double> longer, ramps, beyond;  // over the unbounded durations [-]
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
    longer.push_back(pair.ratio() - 1.0);
    ramps.push_back(pair.ramps());
    beyond.push_back(pair.ratio() - 1.0 - pair.ramps());
  }
  if (!longer.empty()) {
    const auto within = [](const std::vector<double>& values) {
      return static_cast<long long>(
          std::count_if(values.begin(), values.end(), [](double v) { return v <= 0.05; }));
    };
    const long long reachable = within(ramps), met = within(longer);
    // Median, 90th percentile and largest of each column [%].
    const auto spread = [](std::vector<double> values) {
      std::sort(values.begin(), values.end());
      char text[96];
      std::snprintf(text, sizeof text,
                    "median %+.1f %%, 90th percentile %+.1f %%, largest %+.1f %%",
                    100.0 * values[values.size() / 2], 100.0 * values[values.size() * 9 / 10],
                    100.0 * values.back());
      return std::string(text);
    };
    char text[128];
    std::snprintf(text, sizeof text, "| %zu random moves (seed %llu) | | ", longer.size(),
                  static_cast<unsigned long long>(kSeed));
    const std::string line =
        text + spread(longer) + " | " + spread(ramps) + " | " + spread(beyond) + " | | |\n";
    std::ostringstream counts;
    counts << "\n"
           << met << " of the random moves are within 5 % with the jerk limit; on "
           << static_cast<long long>(longer.size()) - reachable
           << " the ramps from and to rest alone cost more than 5 %.\n";
    std::cout << line << counts.str();
    report << line << counts.str();
  }
  if (refused > 0) report << "\n" << refused << " random moves had no time-optimal plan.\n";
  std::filesystem::create_directories(out_dir);
  const auto path = out_dir / "jerk.md";
  std::ofstream(path) << report.str();
  std::cout << "\n" << report.str() << "report written to " << path.string() << "\n";
}

}  // namespace fivebar::cli
