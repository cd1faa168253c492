// Suite "dynamics": reduced dynamic model per call on seeded random states, beside direct
// kinematics. Each dynamics benchmark also times as many DK calls right after its own loop and
// reports the ratio in the counter x_dk (its CPU time per call / DK CPU time per call, same run).
#include <benchmark/benchmark.h>

#include <time.h>

#include <cmath>
#include <random>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"

namespace {

using fivebar::dynamics::DynamicModel;
using fivebar::kinematics::Joints;
using Vec2 = Eigen::Vector2d;

constexpr std::size_t kCount = 4096;

/// CPU time of this thread [s]: the ratio should not count time other processes take.
double thread_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// 4096 seeded states of DexTAR away from type-2 singularities.
struct States {
  DynamicModel model{fivebar::model::dextar()};
  std::vector<Joints> q;
  std::vector<Vec2> qd, qdd, tau;

  States() {
    std::mt19937_64 random(42);
    std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
    std::normal_distribution<double> normal(0.0, 1.0);
    while (q.size() < kCount) {
      const Joints candidate(angle(random), angle(random));
      const auto measure = model.kinematics().type2_measure(candidate);
      if (!measure || std::abs(*measure) < 0.05) continue;
      q.push_back(candidate);
      qd.push_back(20.0 * Vec2(normal(random), normal(random)));
      qdd.push_back(300.0 * Vec2(normal(random), normal(random)));
      tau.push_back(model.inverse(q.back(), qd.back(), qdd.back()).value);
    }
  }
};

const States& states() {
  static const States instance;
  return instance;
}

/// Runs `call(i)` in the benchmark loop, then as many DK calls, and sets the x_dk counter.
template <class Call>
void run_beside_dk(benchmark::State& state, const Call& call) {
  const States& s = states();
  std::size_t i = 0;
  const double start = thread_seconds();
  for (auto _ : state) benchmark::DoNotOptimize(call(s, i++ & (kCount - 1)));
  const double own = thread_seconds() - start;
  const double dk_start = thread_seconds();
  for (std::size_t n = 0; n < i; ++n) {
    benchmark::DoNotOptimize(s.model.kinematics().direct(s.q[n & (kCount - 1)]));
  }
  const double dk = thread_seconds() - dk_start;
  if (dk > 0.0) state.counters["x_dk"] = own / dk;
}

void direct_kinematics(benchmark::State& state) {
  const States& s = states();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(s.model.kinematics().direct(s.q[i++ & (kCount - 1)]));
}
BENCHMARK(direct_kinematics)->Name("dynamics/dk");

void mass_matrix(benchmark::State& state) {
  run_beside_dk(state, [](const States& s, std::size_t i) { return s.model.mass_matrix(s.q[i]); });
}
BENCHMARK(mass_matrix)->Name("dynamics/mass_matrix");

void inverse_dynamics(benchmark::State& state) {
  run_beside_dk(state, [](const States& s, std::size_t i) {
    return s.model.inverse(s.q[i], s.qd[i], s.qdd[i]);
  });
}
BENCHMARK(inverse_dynamics)->Name("dynamics/inverse");

void forward_dynamics(benchmark::State& state) {
  run_beside_dk(state, [](const States& s, std::size_t i) {
    return s.model.forward(s.q[i], s.qd[i], s.tau[i]);
  });
}
BENCHMARK(forward_dynamics)->Name("dynamics/forward");

}  // namespace
