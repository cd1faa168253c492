// Suite "workspace": joint-space map, paving and graph, A* queries, and in the same run a bare DK
// loop over the same grid so that the map's overhead reads as a ratio (target: map + paving +
// graph at 1 deg within 5x of the bare DK loop). Wall-clock times (the map uses every core).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fivebar/planning/search.hpp"
#include "fivebar/workspace/joint_map.hpp"
#include "fivebar/workspace/paving.hpp"

namespace {

using fivebar::kinematics::FiveBar;
using fivebar::kinematics::Joints;
using fivebar::workspace::GridSpec;
using fivebar::workspace::JointMap;
using fivebar::workspace::MapOptions;
using fivebar::workspace::Paving;

const FiveBar& dextar() {
  static const FiveBar five_bar{fivebar::model::dextar()};
  return five_bar;
}

MapOptions options_for(benchmark::State& state, unsigned threads = 0) {
  MapOptions options;
  options.grid = GridSpec{static_cast<int>(state.range(0))};
  options.threads = threads;
  return options;
}

void bare_dk_loop(benchmark::State& state) {
  const GridSpec grid{static_cast<int>(state.range(0))};
  for (auto _ : state) {
    int assembled = 0;
    for (int i1 = 0; i1 < grid.cells_per_turn; ++i1) {
      for (int i3 = 0; i3 < grid.cells_per_turn; ++i3) {
        assembled += dextar().direct(Joints(grid.centre(i1), grid.centre(i3))) ? 1 : 0;
      }
    }
    benchmark::DoNotOptimize(assembled);
  }
}
BENCHMARK(bare_dk_loop)
    ->Name("workspace/bare_dk_loop")
    ->Arg(360)
    ->Arg(720)
    ->Arg(1440)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void map_build(benchmark::State& state) {
  const MapOptions options = options_for(state);
  for (auto _ : state) benchmark::DoNotOptimize(JointMap::build(dextar(), options));
}
BENCHMARK(map_build)
    ->Name("workspace/map")
    ->Arg(360)
    ->Arg(720)
    ->Arg(1440)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void map_build_one_thread(benchmark::State& state) {
  const MapOptions options = options_for(state, 1);
  for (auto _ : state) benchmark::DoNotOptimize(JointMap::build(dextar(), options));
}
BENCHMARK(map_build_one_thread)
    ->Name("workspace/map_1_thread")
    ->Arg(360)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void paving_and_graph(benchmark::State& state) {
  const JointMap map = JointMap::build(dextar(), options_for(state));
  std::size_t boxes = 0;
  std::size_t edges = 0;
  for (auto _ : state) {
    const Paving paving = Paving::build(map, false);
    boxes = paving.boxes().size();
    edges = paving.edge_count();
  }
  state.counters["boxes"] = static_cast<double>(boxes);
  state.counters["edges"] = static_cast<double>(edges);
}
BENCHMARK(paving_and_graph)
    ->Name("workspace/paving_graph")
    ->Arg(360)
    ->Arg(720)
    ->Arg(1440)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void map_paving_graph(benchmark::State& state) {
  const MapOptions options = options_for(state);
  for (auto _ : state) {
    const JointMap map = JointMap::build(dextar(), options);
    benchmark::DoNotOptimize(Paving::build(map, false));
  }
}
BENCHMARK(map_paving_graph)
    ->Name("workspace/map_paving_graph")
    ->Arg(360)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// 64 seeded start and goal pairs in free cells of the 1 deg map, anywhere in the 3 x 3 tiles.
struct Queries {
  JointMap map = JointMap::build(dextar(), {});
  Paving paving = Paving::build(map, false);
  std::vector<std::pair<Joints, Joints>> pairs;
  Queries() {
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> angle(-3.0 * 3.14159, 3.0 * 3.14159);
    const auto free_point = [&] {
      for (;;) {
        const Joints q(angle(random), angle(random));
        const auto [i1, i3] = map.cell_of(q);
        if (map.passable(i1, i3, false)) return q;
      }
    };
    while (pairs.size() < 64) pairs.emplace_back(free_point(), free_point());
  }
};

const Queries& queries() {
  static const Queries instance;
  return instance;
}

void astar_graph(benchmark::State& state) {
  const Queries& q = queries();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [start, goal] = q.pairs[i++ % q.pairs.size()];
    benchmark::DoNotOptimize(fivebar::planning::graph_astar(q.paving, start, goal));
  }
}
BENCHMARK(astar_graph)->Name("workspace/astar_graph")->Unit(benchmark::kMicrosecond);

void astar_grid(benchmark::State& state) {
  const Queries& q = queries();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [start, goal] = q.pairs[i++ % q.pairs.size()];
    benchmark::DoNotOptimize(fivebar::planning::grid_astar(q.map, start, goal, false));
  }
}
BENCHMARK(astar_grid)->Name("workspace/astar_grid")->Unit(benchmark::kMicrosecond);

}  // namespace
