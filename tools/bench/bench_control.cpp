// Suite "control": the cyclic calls of the executor and the check before a trajectory runs.
// controller_step: one computed-torque PID period; supervisor_step: one full loop step (decode,
// setpoint, PID, checks) executing a looping trajectory; supervisor_check_1s: prepare() of a 1 s
// trajectory sampled at 1 ms (copy, limits, continuity, dense interference, offset);
// plant_step_1ms: 1 ms of simulated robot (10 RK4 steps of 0.1 ms, 40 forward dynamics).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "fivebar/control/supervisor.hpp"
#include "fivebar/sim/plant.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/trajectory.hpp"

namespace {

using namespace fivebar;
using control::Joints;
using control::Vec2;

constexpr double kDeg = std::numbers::pi / 180.0;
const Joints kHome(106.378 * kDeg, 73.622 * kDeg);  // (0, 330) mm, -+
const Joints kAway = kHome + Joints(0.5, 0.5);

/// kHome to kAway and back, smoothed straight lines at `acceleration`, sampled at 1 ms; empty
/// when the model is undefined somewhere on them.
trajectory::Trajectory out_and_back(const dynamics::DynamicModel& model, double acceleration) {
  const trajectory::JointLimits limits{52.0, acceleration, 60000.0};
  const auto shape = trajectory::StraightLine::Shape::Smoothed;
  const auto method = trajectory::Method::StraightLineSmooth;
  trajectory::SampleResult out = trajectory::sample(
      trajectory::StraightLine(kHome, kAway, limits, shape), method, 1e-3, model);
  const trajectory::SampleResult back = trajectory::sample(
      trajectory::StraightLine(kAway, kHome, limits, shape), method, 1e-3, model);
  if (!out.ok || !back.ok) return {};
  trajectory::Trajectory& t = out.trajectory;
  for (std::size_t i = 1; i < back.trajectory.points.size(); ++i) {
    trajectory::TrajectoryPoint p = back.trajectory.points[i];
    p.time += t.points.back().time;
    t.points.push_back(p);
  }
  return t;
}

std::array<control::EncoderConfig, 2> encoders() {
  return {control::EncoderConfig{}, control::EncoderConfig{}};
}

void controller_step(benchmark::State& state) {
  const dynamics::DynamicModel model(model::dextar());
  control::ComputedTorque controller(model, control::ControllerOptions{});
  std::mt19937_64 random(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<trajectory::JointState> setpoints;
  std::vector<Joints> measured;
  for (int i = 0; i < 1024; ++i) {
    const Joints q = kHome + 0.3 * Joints(normal(random), normal(random));
    setpoints.push_back({q, 10.0 * Vec2(normal(random), normal(random)),
                         100.0 * Vec2(normal(random), normal(random))});
    measured.push_back(q + 1e-4 * Joints(normal(random), normal(random)));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    benchmark::DoNotOptimize(
        controller.compute(setpoints[k], measured[k], setpoints[k].velocity, 1e-3));
  }
}
BENCHMARK(controller_step)->Name("control/controller_step");

void supervisor_step(benchmark::State& state) {
  const dynamics::DynamicModel model(model::dextar());
  control::SupervisorConfig config;
  config.watchdog_timeout = 0.0;
  control::Supervisor supervisor(model, control::ControllerOptions{}, config, encoders());
  const double counts_per_radian =
      static_cast<double>(control::EncoderConfig{}.counts_per_turn) / (2.0 * std::numbers::pi);
  const auto counts = [&](const Joints& q) {
    return std::array<std::uint32_t, 2>{
        static_cast<std::uint32_t>(std::llround(q[0] * counts_per_radian)),
        static_cast<std::uint32_t>(std::llround(q[1] * counts_per_radian))};
  };
  double now = 0.0;
  supervisor.step(now, counts(kHome));
  control::PreparedTrajectory prepared;
  if (!supervisor.prepare(out_and_back(model, 100.0), kHome, true, prepared).ok() ||
      !supervisor.execute(prepared, now).ok()) {
    state.SkipWithError("trajectory rejected");
    return;
  }
  Joints q = kHome;
  for (auto _ : state) {
    now += 1e-3;
    const control::StepOutput out = supervisor.step(now, counts(q));
    q = out.desired.position;  // a perfect plant
    benchmark::DoNotOptimize(out);
  }
  if (supervisor.state() != control::SupervisorState::Executing) {
    state.SkipWithError("the supervisor left EXECUTING");
  }
}
BENCHMARK(supervisor_step)->Name("control/supervisor_step");

void supervisor_check(benchmark::State& state) {
  const dynamics::DynamicModel model(model::dextar());
  const control::Supervisor supervisor(model, control::ControllerOptions{},
                                       control::SupervisorConfig{}, encoders());
  // Out and back at 8 rad/s^2: 1 s.
  const trajectory::Trajectory path = out_and_back(model, 8.0);
  state.counters["samples"] = static_cast<double>(path.points.size());
  for (auto _ : state) {
    control::PreparedTrajectory prepared;
    const auto result = supervisor.prepare(path, kHome, false, prepared);
    if (!result.ok()) {
      state.SkipWithError("trajectory rejected");
      break;
    }
    benchmark::DoNotOptimize(prepared);
  }
}
BENCHMARK(supervisor_check)->Name("control/supervisor_check_1s")->Unit(benchmark::kMicrosecond);

void plant_step(benchmark::State& state) {
  sim::PlantOptions options;
  options.friction.viscous = Vec2(0.05, 0.05);
  sim::Plant plant(model::dextar(), options, kHome);
  plant.enable();
  // A PD pull towards an oscillating target keeps the plant moving near home.
  int k = 0;
  for (auto _ : state) {
    const Joints target = kHome + 0.05 * Joints(std::sin(0.01 * k), std::cos(0.013 * k));
    ++k;
    plant.write_torque(200.0 * (target - plant.position()) - 5.0 * plant.velocity());
    if (plant.advance(1e-3) != sim::PlantStatus::Ok) {
      state.SkipWithError("the plant left the regular workspace");
      break;
    }
  }
}
BENCHMARK(plant_step)->Name("control/plant_step_1ms")->Unit(benchmark::kMicrosecond);

}  // namespace
