// Suite "nlp": NLP timing of fixed paths of 5, 10 and 20 waypoints (seeded, A*-like steps), the
// 150 mm diameter circle in mode -+, and the cubic spline's evaluation per call. Each timing
// benchmark reports the durations found: equal steps, NLP, and their ratio.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/trajectory/nlp_timing.hpp"

namespace {

using fivebar::trajectory::JointLimits;
using fivebar::trajectory::Joints;

const JointLimits& limits() {
  static const JointLimits instance =
      fivebar::trajectory::kinematic_limits(fivebar::model::dextar().planning);
  return instance;
}

/// Seeded path of `intervals` steps of up to 1.5 rad per joint.
std::vector<Joints> random_path(int intervals) {
  std::mt19937_64 random(100 + static_cast<unsigned>(intervals));
  std::uniform_real_distribution<double> step(-1.5, 1.5);
  std::vector<Joints> waypoints{Joints(0.0, 0.0)};
  for (int i = 0; i < intervals; ++i) {
    waypoints.push_back(waypoints.back() + Joints(step(random), step(random)));
  }
  return waypoints;
}

void report(benchmark::State& state, const fivebar::trajectory::TimingResult& result) {
  state.counters["equal_steps_s"] = result.equal_steps_duration;
  state.counters["nlp_s"] = result.motion ? result.motion->duration() : -1.0;
  state.counters["nlp_over_equal"] =
      result.motion ? result.motion->duration() / result.equal_steps_duration : -1.0;
  state.counters["evaluations"] = result.iterations;
}

void nlp_timing(benchmark::State& state) {
  const auto waypoints = random_path(static_cast<int>(state.range(0)) - 1);
  fivebar::trajectory::TimingResult result;
  for (auto _ : state) {
    result = fivebar::trajectory::time_fixed_path(waypoints, limits());
    benchmark::DoNotOptimize(result);
  }
  report(state, result);
}
BENCHMARK(nlp_timing)
    ->Name("nlp/time_fixed_path")
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond);

void equal_steps(benchmark::State& state) {
  const auto waypoints = random_path(static_cast<int>(state.range(0)) - 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fivebar::trajectory::time_equal_steps(waypoints, limits()));
  }
}
BENCHMARK(equal_steps)
    ->Name("nlp/time_equal_steps")
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMicrosecond);

void circle(benchmark::State& state) {
  const fivebar::kinematics::FiveBar five_bar(fivebar::model::dextar());
  const auto points =
      fivebar::trajectory::circle_points({-0.23, -0.07}, 0.075, static_cast<int>(state.range(0)));
  fivebar::trajectory::CartesianPathResult result;
  for (auto _ : state) {
    result = fivebar::trajectory::follow_cartesian_path(
        five_bar, points, fivebar::model::WorkingMode::MinusPlus, limits());
    benchmark::DoNotOptimize(result);
  }
  report(state, result.nlp);
}
BENCHMARK(circle)
    ->Name("nlp/circle_150mm_diameter_minus_plus")
    ->Arg(12)
    ->Arg(24)
    ->Arg(48)
    ->Unit(benchmark::kMillisecond);

void spline_evaluation(benchmark::State& state) {
  const auto waypoints = random_path(19);
  const std::vector<double> durations(waypoints.size() - 1, 0.05);
  const fivebar::trajectory::CubicSplineMotion spline(waypoints, durations);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> when(0.0, spline.duration());
  std::vector<double> times(4096);
  for (double& t : times) t = when(random);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(spline.at(times[i++ & 4095]));
}
BENCHMARK(spline_evaluation)->Name("nlp/spline_at_20_waypoints");

}  // namespace
