#include "fivebar/plan_offline.hpp"

#include <cstdio>

#include "fivebar/plan_json.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::cli {

void run_offline_plan(const OfflinePlan& plan) {
  workspace::MapOptions environment;
  if (!plan.obstacles_file.empty())
    environment.obstacles = load_obstacles_option(plan.obstacles_file);
  const trajectory::TrajectoryPlanner planner(load_robot_option(plan.robot), environment);
  const trajectory::PlanOutcome outcome = planner.plan(plan.query);
  const bool ok = outcome.status == trajectory::PlanStatus::Ok;
  const PlanSummary summary{std::string(trajectory::to_string(outcome.status)),
                            outcome.message,
                            ok ? std::string(trajectory::to_string(outcome.method))
                            : plan.query.method
                                ? std::string(trajectory::to_string(*plan.query.method))
                                : "auto",
                            ok ? std::string(model::to_string(outcome.start_mode)) : "any",
                            ok ? std::string(model::to_string(outcome.goal_mode)) : "any",
                            outcome.trajectory.duration(),
                            outcome.planning_time,
                            outcome.trajectory.points};
  if (plan.json) {
    print_json(plan_outcome_json(summary));
  } else if (ok) {
    std::printf(
        "ok: %s, duration %.4f s, modes %s -> %s, planned in %.4f s (offline), %zu points%s\n",
        summary.method.c_str(), summary.duration, summary.start_mode.c_str(),
        summary.goal_mode.c_str(), summary.planning_time, summary.points.size(),
        outcome.validation.enters_restricted ? ", through the restricted band" : "");
  } else {
    std::printf("%s: %s\n", summary.status.c_str(), summary.message.c_str());
  }
  if (!ok) throw CommandFailed("");
}

}  // namespace fivebar::cli
