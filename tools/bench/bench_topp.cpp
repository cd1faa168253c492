// Suite "topp": the time-optimal parameterization of one path (straight line and a curved spline
// in joint space, 100 and 1000 intervals), and whole plans of thesis move 1 on DexTAR by AUTO,
// time-optimal and the random splines side by side (planning time is the benchmark's time; the
// trajectory durations are counters), and AUTO on thesis moves 2-4 and on the move through the
// restricted band, (0, 330) to (0, 18) mm, and the 150 mm circle of thesis 7.2.6 (move 5); AUTO
// with the quick search beside the thorough one on moves 1-4, the band and 10 mm jog steps. Run
// with -- --benchmark_repetitions=N for medians.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "fivebar/thesis_moves.hpp"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/topp.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace {

using fivebar::trajectory::JointPath;
using fivebar::trajectory::Joints;
using fivebar::trajectory::Method;
using fivebar::trajectory::ShapeSearch;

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
void plan_move_1(benchmark::State& state, std::optional<Method> method,
                 ShapeSearch search = ShapeSearch::Thorough) {
  fivebar::trajectory::PlanQuery query;
  query.start_tool = fivebar::kinematics::Vec2(-0.020, 0.040);
  query.goal = fivebar::kinematics::Vec2(0.280, -0.070);
  query.method = method;
  query.search = search;
  time_plans(state, dextar_planner(), query);
}
BENCHMARK_CAPTURE(plan_move_1, auto, std::nullopt) -> Name("topp/plan_move_1/auto")
    -> Unit(benchmark::kMillisecond) -> MinTime(1.0);
BENCHMARK_CAPTURE(plan_move_1, quick, std::nullopt, ShapeSearch::Quick)
    ->Name("topp/plan_move_1/quick")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(plan_move_1, time_optimal, Method::TimeOptimal)
    ->Name("topp/plan_move_1/time_optimal")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK_CAPTURE(plan_move_1, splines, Method::RandomSplines)
    ->Name("topp/plan_move_1/splines")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

/// The search of argument `quick` (0: thorough, 1: quick).
ShapeSearch search_of(std::int64_t quick) {
  return quick != 0 ? ShapeSearch::Quick : ShapeSearch::Thorough;
}

/// AUTO on one case (arguments: thesis move 2-4, or 0 for the restricted-band move, seed 1; the
/// quick search or not).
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
  query.search = search_of(state.range(1));
  time_plans(
      state,
      move == 0 ? planners.free_space : planners.planner(fivebar::cli::kThesisMoves[move - 1]),
      query);
}
BENCHMARK(plan_auto)
    ->Name("topp/plan_auto")
    ->ArgNames({"thesis_move", "quick"})
    ->ArgsProduct({{2, 3, 4, 0}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

/// AUTO on jog steps (argument: the quick search or not): 10 mm from 24 seeded random free
/// configurations of DexTAR, in a random direction, one step per iteration in turn; the mean
/// duration of the steps as a counter [s].
void plan_steps(benchmark::State& state) {
  static const std::vector<fivebar::trajectory::PlanQuery> steps = [] {
    const auto& planner = dextar_planner();
    std::mt19937_64 random(2428);
    std::uniform_real_distribution<double> direction(-M_PI, M_PI);
    std::vector<fivebar::trajectory::PlanQuery> queries;
    while (queries.size() < 24) {
      fivebar::trajectory::PlanQuery query;
      query.start_joints = fivebar::cli::random_free_configuration(planner, random);
      const double angle = direction(random);
      query.goal = *planner.dynamics().kinematics().direct(*query.start_joints) +
                   0.010 * fivebar::kinematics::Vec2(std::cos(angle), std::sin(angle));
      if (planner.plan(query).status == fivebar::trajectory::PlanStatus::Ok)
        queries.push_back(query);
    }
    return queries;
  }();
  std::vector<fivebar::trajectory::PlanQuery> queries = steps;
  for (auto& query : queries) query.search = search_of(state.range(0));
  std::size_t next = 0;
  for (auto _ : state) {
    auto outcome = dextar_planner().plan(queries[next]);
    benchmark::DoNotOptimize(outcome);
    next = (next + 1) % queries.size();
  }
  double durations = 0.0;
  for (const auto& query : queries) durations += dextar_planner().plan(query).trajectory.duration();
  state.counters["duration_s"] = durations / static_cast<double>(queries.size());
}
BENCHMARK(plan_steps)
    ->Name("topp/plan_steps")
    ->ArgName("quick")
    ->Arg(0)
    ->Arg(1)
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
