// Suite "kinematics": direct and inverse kinematics per call, on seeded random reachable points.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fivebar/kinematics/five_bar.hpp"

namespace {

using fivebar::kinematics::FiveBar;
using fivebar::kinematics::Joints;
using fivebar::kinematics::Vec2;

/// 4096 seeded configurations that DexTAR can assemble, and their tool points.
struct Samples {
  FiveBar five_bar{fivebar::model::dextar()};
  std::vector<Joints> joints;
  std::vector<Vec2> points;

  Samples() {
    std::mt19937_64 random(42);
    std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
    while (joints.size() < 4096) {
      const Joints q(angle(random), angle(random));
      if (const auto c = five_bar.direct(q)) {
        joints.push_back(q);
        points.push_back(*c);
      }
    }
  }
};

const Samples& samples() {
  static const Samples instance;
  return instance;
}

void direct_kinematics(benchmark::State& state) {
  const Samples& s = samples();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.five_bar.direct(s.joints[i++ & 4095]));
  }
}
BENCHMARK(direct_kinematics)->Name("kinematics/dk");

void inverse_kinematics_one_mode(benchmark::State& state) {
  const Samples& s = samples();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        s.five_bar.inverse(s.points[i++ & 4095], fivebar::model::WorkingMode::MinusPlus));
  }
}
BENCHMARK(inverse_kinematics_one_mode)->Name("kinematics/ik_one_mode");

void inverse_kinematics_all_modes(benchmark::State& state) {
  const Samples& s = samples();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.five_bar.inverse_all(s.points[i++ & 4095]));
  }
}
BENCHMARK(inverse_kinematics_all_modes)->Name("kinematics/ik_all_modes_checked");

void interference_verdict(benchmark::State& state) {
  const Samples& s = samples();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.five_bar.interference(s.joints[i++ & 4095]));
  }
}
BENCHMARK(interference_verdict)->Name("kinematics/interference");

}  // namespace
