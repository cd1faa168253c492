// Suite "topp": the time-optimal parameterization of one path (straight line and a curved spline
// in joint space, 100 and 1000 intervals), and whole plans of thesis move 1 on DexTAR by AUTO,
// time-optimal and the random splines side by side (planning time is the benchmark's time; the
// trajectory durations are counters), and AUTO on thesis moves 2-4 and on the move through the
// restricted band, (0, 330) to (0, 18) mm, and the 150 mm circle of thesis 7.2.6 (move 5). Run with
// -- --benchmark_repetitions=N for medians.
#include <benchmark/benchmark.h>

#include <memory>

#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/topp.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace {

using fivebar::trajectory::JointPath;
using fivebar::trajectory::Joints;
using fivebar::trajectory::Method;

const fivebar::dynamics::DynamicModel& dextar_model() {
  static const fivebar::dynamics::DynamicModel model(fivebar::model::dextar());
  return model;
}

const fivebar::trajectory::TrajectoryPlanner& dextar_planner() {
  static const auto planner = std::make_unique<fivebar::trajectory::TrajectoryPlanner>(
      fivebar::model::dextar(), fivebar::workspace::MapOptions{});
  return *planner;
}

/// Thesis move 1 from "++" to "-+": the straight line between its joint configurations, or the
/// path the time-optimal planner finds [rad].
JointPath bench_path(bool curved) {
  const Joints start(-0.9695, 1.6831), goal(0.2359, -1.6750);
  if (!curved) return JointPath({start, goal});
  return JointPath(
      {start, Joints(-0.5737, 1.1599), Joints(-0.1913, -0.2413), Joints(0.0384, -1.0192), goal});
}

void topp_parameterize(benchmark::State& state) {
  const JointPath path = bench_path(state.range(1) != 0);
  fivebar::trajectory::ToppOptions options;
  options.intervals = static_cast<int>(state.range(0));
  options.sample_period = 0.0;
  options.build_motion = false;
  const auto limits = fivebar::trajectory::topp_limits(fivebar::model::dextar().planning);
  for (auto _ : state) {
    auto result = fivebar::trajectory::parameterize(path, dextar_model(), limits, options);
    benchmark::DoNotOptimize(result);
  }
  state.counters["duration_s"] =
      fivebar::trajectory::parameterize(path, dextar_model(), limits, options).duration;
}
BENCHMARK(topp_parameterize)
    ->Name("topp/parameterize")
    ->ArgNames({"intervals", "curved"})
    ->ArgsProduct({{40, 100, 1000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

/// The query planned in each iteration; the trajectory's duration as a counter [s] (-1: none).
void time_plans(benchmark::State& state, const fivebar::trajectory::TrajectoryPlanner& planner,
                const fivebar::trajectory::PlanQuery& query) {
  fivebar::trajectory::PlanOutcome outcome;
  for (auto _ : state) {
    outcome = planner.plan(query);
    benchmark::DoNotOptimize(outcome);
  }
  state.counters["duration_s"] =
      outcome.status == fivebar::trajectory::PlanStatus::Ok ? outcome.trajectory.duration() : -1.0;
}

/// Thesis move 1 planned by one method (or AUTO): the planning time, the trajectory's duration.
void plan_move_1(benchmark::State& state, std::optional<Method> method) {
  fivebar::trajectory::PlanQuery query;
  query.start_tool = fivebar::kinematics::Vec2(-0.020, 0.040);
  query.goal = fivebar::kinematics::Vec2(0.280, -0.070);
  query.method = method;
  time_plans(state, dextar_planner(), query);
}
BENCHMARK_CAPTURE(plan_move_1, auto, std::nullopt) -> Name("topp/plan_move_1/auto")
    -> Unit(benchmark::kMillisecond) -> MinTime(1.0);
BENCHMARK_CAPTURE(plan_move_1, time_optimal, Method::TimeOptimal)
    ->Name("topp/plan_move_1/time_optimal")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(plan_move_1, splines, Method::RandomSplines)
    ->Name("topp/plan_move_1/splines")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

/// AUTO on one case (argument: thesis move 2-4, or 0 for the restricted-band move, seed 1).
void plan_auto(benchmark::State& state) {
  static const fivebar::cli::ThesisPlanners planners(FIVEBAR_DEPLOY_DIR);
  const auto move = static_cast<std::size_t>(state.range(0));
  fivebar::trajectory::PlanQuery query;
  if (move == 0) {
    query.start_tool = fivebar::kinematics::Vec2(0.0, 0.330);
    query.goal = fivebar::kinematics::Vec2(0.0, 0.018);
    query.seed = 1;
  } else {
    query = fivebar::cli::kThesisMoves[move - 1].query(std::nullopt);
  }
  time_plans(
      state,
      move == 0 ? planners.free_space : planners.planner(fivebar::cli::kThesisMoves[move - 1]),
      query);
}
BENCHMARK(plan_auto)
    ->Name("topp/plan_auto")
    ->ArgName("thesis_move")
    ->Arg(2)
    ->Arg(3)
    ->Arg(4)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

/// Thesis move 5 (7.2.6), as `fivebar bench thesis` plans it: the 150 mm circle centred at
/// (-230, -70) mm, 48 points, followed in "-+" from its first point, jerk-limited.
void plan_circle(benchmark::State& state) {
  fivebar::trajectory::PlanQuery query;
  query.cartesian_path =
      fivebar::trajectory::circle_points(fivebar::kinematics::Vec2(-0.230, -0.070), 0.075, 48);
  query.start_tool = query.cartesian_path.front();
  query.start_mode = fivebar::model::WorkingMode::MinusPlus;
  time_plans(state, dextar_planner(), query);
}
BENCHMARK(plan_circle)->Name("topp/plan_circle")->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
