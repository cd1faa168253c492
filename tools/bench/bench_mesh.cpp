// Suite "mesh": a plan request through the real services (fivebar-envd and fivebar-plannerd
// started from the CLI's directory, domain 231, loopback via CYCLONEDDS_URI): round trip versus
// the planner's compute time for replies of 16 KB and 72 KB, a request rejected before planning
// (the request path alone), throughput with 1, 2, 4 and 8 clients (thesis move 2 on a straight
// line, and a mix of thesis and seeded random moves planned time-optimal), and ddsperf's ping round
// trip for payloads of the same sizes in the same run. Each round-trip benchmark runs ddsperf right
// after its calls, in the pattern of the calls (ping at the calls' rate, pong in a listener as
// plannerd takes requests, ping waiting in a waitset as our client does) and reports the ratio of
// its overhead to ddsperf's round trip (twice the latency ddsperf prints, which is half its round
// trip: DdsperfRun); the ddsperf rows give ddsperf's own fastest mode (listeners on both sides,
// back to back) for reference.
#include <benchmark/benchmark.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_processes.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/thesis_moves.hpp"
#include "fivebar/topics.h"
#include "fivebar/trajectory/trajectory_planner.hpp"

namespace {

namespace contract = fivebar::contract;

namespace dds = fivebar::dds;
using fivebar::bench::Child;
using fivebar::bench::cpu_seconds;
using fivebar::bench::median;
using fivebar::bench::sibling;

constexpr dds_domainid_t kMeshDomain = 231;
const std::string kDomainArg = std::to_string(kMeshDomain);

/// envd and plannerd running, and a participant of the bench.
struct Mesh {
  Mesh()
      : state_dir{std::filesystem::temp_directory_path() /
                  ("fivebar-bench-mesh-" + std::to_string(::getpid()))},
        envd({sibling("fivebar-envd"), "--domain", kDomainArg, "--log-level", "warn", "--state-dir",
              state_dir.path}),
        plannerd({sibling("fivebar-plannerd"), "--domain", kDomainArg, "--workers", "2", "--queue",
                  "64", "--settle", "0.2", "--log-level", "warn"}),
        participant(kMeshDomain),
        monitor(participant) {
    // plannerd claims requests once READY (it has a map and has settled), not when first seen.
    const std::string_view services[] = {"fivebar-envd", "fivebar-plannerd"};
    if (!monitor.wait_ready(services, DDS_SECS(20)))
      throw std::runtime_error("bench mesh: services did not start");
  }
  /// envd's state directory, removed once envd has stopped (members end in reverse order).
  struct StateDir {
    std::string path;
    ~StateDir() { std::filesystem::remove_all(path); }
  } state_dir;
  Child envd;
  Child plannerd;
  dds::Participant participant;
  contract::ServiceMonitor monitor;
};

using PlanClient = dds::Client<fivebar_PlanRequest, fivebar_PlanResponse>;
using Clock = std::chrono::steady_clock;

/// Thesis move 2 (-150, 225) -> (150, 225) mm from `--`, straight line, sampled every `period`:
/// 222 points (16 KB) at 1 ms, 1003 points (72 KB) at 0.22 ms.
void move2(fivebar_PlanRequest& request, double period) {
  request.start_position[0] = 2.6851336860202;
  request.start_position[1] = 3.131564468392616;
  request.goal = {0.150, 0.225};
  request.method = fivebar_METHOD_STRAIGHT_LINE;
  request.goal_mode = fivebar_WM_ANY;
  request.sample_period = period;
}

/// New requests are planned; a repeated one (same request id) is answered from plannerd's reply
/// cache on its receiving thread: the mesh's transport alone, with the plan's payload.
enum class Calls { Fresh, Repeated };

/// One call, a new request id each time unless repeated; false (and the benchmark skipped) unless
/// the reply has `expected` status.
bool call_once(benchmark::State& state, PlanClient& client,
               dds::Sample<fivebar_PlanRequest>& request,
               dds::Sample<fivebar_PlanResponse>& response,
               fivebar_PlanStatus expected = fivebar_PLAN_OK, Calls calls = Calls::Fresh) {
  if (calls == Calls::Fresh) request->request_id = 0;
  const dds::CallResult result = client.call(*request, response, {.attempt_timeout = DDS_SECS(10)});
  if (!result.ok() || response->status != expected) {
    state.SkipWithError(result.ok() ? dds::view(response->message).data() : result.message.c_str());
    return false;
  }
  return true;
}

/// ddsperf's figures for one run: its ping round trip [us], the median of its per-second medians
/// doubled (its ping prints half the round trip as a one-way latency: (the pong's arrival - the
/// ping's source timestamp) / 2, ddsperf.c of Cyclone 0.10.2); when back to back, the round trip
/// again from its count of round trips per second (median over the seconds of 1 s / count: a check
/// of the doubling that does not use its latencies); and its pong's CPU time per round trip [us]
/// (start-up included). NAN when ddsperf gave none.
struct DdsperfRun {
  double round_trip_us = NAN;
  double counted_round_trip_us = NAN;
  double pong_cpu_us = NAN;
};

/// ddsperf for 4 s, ping at rate_hz (0: back to back) with size-byte payloads, pong and ping taking
/// samples in the given modes ("listener" or "waitset").
DdsperfRun run_ddsperf(std::size_t size, double rate_hz, const char* pong_mode,
                       const char* ping_mode) {
  Child pong({"ddsperf", "-D", "6", "-i", kDomainArg, "pong", pong_mode});
  char rate[32] = "";
  if (rate_hz > 0) std::snprintf(rate, sizeof rate, "%.0fHz ", rate_hz);
  const std::string command = "ddsperf -D 5 -i " + kDomainArg + " ping " + rate + "size " +
                              std::to_string(size) + " " + ping_mode + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return {};
  const std::regex per_second(
      R"(size \d+ mean [0-9.]+us min [0-9.]+us 50% ([0-9.]+)us.* cnt (\d+))");
  std::vector<double> round_trips_us;
  std::vector<double> counted_us;
  double round_trips = 0;
  char line[512];
  while (std::fgets(line, sizeof line, pipe.get()) != nullptr) {
    std::cmatch match;
    if (!std::regex_search(line, match, per_second)) continue;
    const double count = std::stod(match[2].str());
    round_trips_us.push_back(2.0 * std::stod(match[1].str()));
    if (count > 0) counted_us.push_back(1e6 / count);
    round_trips += count;
  }
  const double pong_cpu_s = cpu_seconds(pong.pid());
  return {median(round_trips_us), rate_hz > 0 ? NAN : median(counted_us),
          round_trips > 0 ? 1e6 * pong_cpu_s / round_trips : NAN};
}

/// Google Benchmark runs each benchmark with growing iteration counts until one run lasts its
/// minimum time [s], and reports that run only: ddsperf (several seconds) runs after that one
/// alone.
constexpr double kPlanMinTime = 2.0;
constexpr double kShortMinTime = 1.0;
/// Calls before each timed run [s].
constexpr double kWarmUpTime = 1.5;

/// Round trip of a request through the mesh and its overhead (round trip minus the planner's
/// planning_time: its compute for the request, validation and building the reply included), per
/// call, as medians (the machine is shared: means carry its hiccups); reply_leg: from the reply's
/// write (its source timestamp, same host clock) to call() returning; client_cpu_us and
/// plannerd_cpu_us: CPU time per call of this process (the calling and receiving threads) and of
/// plannerd (planning included for new requests), steadier than times on a shared machine, with
/// ddsperf_pong_cpu_us, its pong's per round trip, to compare plannerd with. Then ddsperf in the
/// same pattern (header comment) for the reply's payload (72 B per point, at least 256 B), and
/// overhead / ddsperf as ratio_to_ddsperf: only after a run of min_time_s, the one that is
/// reported.
void time_calls(benchmark::State& state, const Mesh& mesh, PlanClient& client,
                dds::Sample<fivebar_PlanRequest>& request, fivebar_PlanStatus expected,
                double min_time_s, Calls calls = Calls::Fresh) {
  dds::Sample<fivebar_PlanResponse> response;
  // Warm up: the first call matches and plans; the calls after it reach the steady state that
  // ddsperf's figures describe (a fresh plannerd's first thousands of back-to-back calls
  // took 1.5-2x longer: heaps and writer caches growing).
  const auto warm_up_end = Clock::now() + std::chrono::duration<double>(kWarmUpTime);
  do {
    if (!call_once(state, client, request, response, expected, calls)) return;
  } while (Clock::now() < warm_up_end);
  std::vector<double> trips;
  std::vector<double> overheads;
  std::vector<double> planning;
  std::vector<double> reply_legs;
  const auto loop_start = Clock::now();
  const double bench_cpu_start = cpu_seconds(::getpid());
  const double plannerd_cpu_start = cpu_seconds(mesh.plannerd.pid());
  for (auto _ : state) {
    const auto sent = Clock::now();
    if (!call_once(state, client, request, response, expected, calls)) return;
    const double trip = std::chrono::duration<double>(Clock::now() - sent).count();
    const double compute = calls == Calls::Fresh ? response->planning_time : 0.0;
    reply_legs.push_back(1e-9 *
                         static_cast<double>(dds_time() - client.reply_info().source_timestamp));
    trips.push_back(trip);
    planning.push_back(compute);
    overheads.push_back(trip - compute);
  }
  const double per_call_us = 1e6 / static_cast<double>(trips.size());
  state.counters["client_cpu_us"] = per_call_us * (cpu_seconds(::getpid()) - bench_cpu_start);
  state.counters["plannerd_cpu_us"] =
      per_call_us * (cpu_seconds(mesh.plannerd.pid()) - plannerd_cpu_start);
  const double round_trip = median(trips);
  const double overhead_us = 1e6 * median(overheads);
  state.counters["round_trip_median_us"] = 1e6 * round_trip;
  state.counters["planning_median_us"] = 1e6 * median(planning);
  state.counters["overhead_median_us"] = overhead_us;
  state.counters["reply_leg_median_us"] = 1e6 * median(reply_legs);
  state.counters["points"] = response->points._length;
  const std::size_t payload_bytes =
      std::max<std::size_t>(256, 72 * std::size_t{response->points._length});
  state.counters["payload_bytes"] = static_cast<double>(payload_bytes);
  if (std::chrono::duration<double>(Clock::now() - loop_start).count() < 0.95 * min_time_s) return;
  // The calls' rate when they are paced by planning; back to back (0) when they are not.
  const double rate_hz = round_trip > 2e-3 ? 1.0 / round_trip : 0.0;
  const DdsperfRun ddsperf = run_ddsperf(payload_bytes, rate_hz, "listener", "waitset");
  const double ddsperf_us = ddsperf.round_trip_us;
  state.counters["ddsperf_us"] = ddsperf_us;
  state.counters["ddsperf_counted_us"] = ddsperf.counted_round_trip_us;
  state.counters["ddsperf_pong_cpu_us"] = ddsperf.pong_cpu_us;
  state.counters["ddsperf_hz"] = rate_hz;
  state.counters["ratio_to_ddsperf"] = overhead_us / ddsperf_us;
}

/// A plan of move 2; the argument is the sample period [us].
void plan_round_trip(benchmark::State& state) {
  Mesh mesh;
  PlanClient client(mesh.participant,
                    {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}});
  dds::Sample<fivebar_PlanRequest> request;
  move2(*request, static_cast<double>(state.range(0)) * 1e-6);
  time_calls(state, mesh, client, request, fivebar_PLAN_OK, kPlanMinTime);
}
BENCHMARK(plan_round_trip)
    ->Name("mesh/plan_round_trip")
    ->ArgName("period_us")
    ->Arg(1000)
    ->Arg(220)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(kPlanMinTime);

/// The same plan request again and again, answered from plannerd's cache (argument: sample period
/// [us]).
void cached_round_trip(benchmark::State& state) {
  Mesh mesh;
  PlanClient client(mesh.participant,
                    {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}});
  dds::Sample<fivebar_PlanRequest> request;
  move2(*request, static_cast<double>(state.range(0)) * 1e-6);
  time_calls(state, mesh, client, request, fivebar_PLAN_OK, kShortMinTime, Calls::Repeated);
}
BENCHMARK(cached_round_trip)
    ->Name("mesh/cached_round_trip")
    ->ArgName("period_us")
    ->Arg(1000)
    ->Arg(220)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(kShortMinTime);

/// A request the planner rejects before planning (sample period out of range): the request path
/// alone, back to back, with a reply of about 200 bytes.
void rejected_round_trip(benchmark::State& state) {
  Mesh mesh;
  PlanClient client(mesh.participant,
                    {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}});
  dds::Sample<fivebar_PlanRequest> request;
  move2(*request, 1.0);
  time_calls(state, mesh, client, request, fivebar_PLAN_INVALID_REQUEST, kShortMinTime);
}
BENCHMARK(rejected_round_trip)
    ->Name("mesh/rejected_round_trip")
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(kShortMinTime);

/// Sets the request of a client's k-th call.
using FillRequest = std::function<void(fivebar_PlanRequest& request, int client, int call)>;

/// Plans per second of `clients` threads, each making kPerClient calls filled by `fill` and waiting
/// for each reply; every client is matched and served once before the timing.
void time_throughput(benchmark::State& state, const FillRequest& fill) {
  const auto clients = static_cast<int>(state.range(0));
  constexpr int kPerClient = 12;
  Mesh mesh;
  std::vector<std::unique_ptr<PlanClient>> pool;
  dds::Sample<fivebar_PlanRequest> warm_up_request;
  dds::Sample<fivebar_PlanResponse> warm_up;
  for (int c = 0; c < clients; ++c) {
    pool.push_back(std::make_unique<PlanClient>(
        mesh.participant,
        dds::Endpoints{fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}}));
    for (int k = 0; k < kPerClient; ++k) {
      fill(*warm_up_request, c, k);
      if (!call_once(state, *pool.back(), warm_up_request, warm_up)) return;
    }
  }
  for (auto _ : state) {
    std::vector<std::thread> threads;
    std::atomic<int> failures{0};
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        dds::Sample<fivebar_PlanRequest> request;
        dds::Sample<fivebar_PlanResponse> response;
        for (int k = 0; k < kPerClient; ++k) {
          fill(*request, c, k);
          request->request_id = 0;
          if (!pool[c]->call(*request, response, {.attempt_timeout = DDS_SECS(10)}).ok() ||
              response->status != fivebar_PLAN_OK) {
            ++failures;
          }
        }
      });
    }
    for (std::thread& thread : threads) thread.join();
    if (failures > 0) {
      state.SkipWithError("a plan failed");
      return;
    }
  }
  state.SetItemsProcessed(state.iterations() * clients * kPerClient);
}

/// Thesis move 2 on a straight line, every call.
void throughput(benchmark::State& state) {
  time_throughput(state, [](fivebar_PlanRequest& request, int, int) { move2(request, 1e-3); });
}
BENCHMARK(throughput)
    ->Name("mesh/throughput")
    ->ArgName("clients")
    ->RangeMultiplier(2)
    ->Range(1, 8)  // 1, 2, 4, 8
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

/// One move of the mix: start joints [rad] and goal [m].
struct MixMove {
  fivebar::kinematics::Joints start;
  fivebar::kinematics::Vec2 goal;
};

/// Thesis moves 1-3 and kRandomMoves seeded random moves of DexTAR between free configurations,
/// each one that the planner of this process plans with AUTO (the thesis moves' start joints are
/// those its plans start from).
std::vector<MixMove> mixed_moves() {
  constexpr int kRandomMoves = 9;
  constexpr std::uint64_t kSeed = 2026;
  const fivebar::trajectory::TrajectoryPlanner planner(fivebar::model::dextar(), {});
  std::vector<MixMove> moves;
  for (const fivebar::cli::ThesisMove& move : fivebar::cli::kThesisMoves) {
    if (move.obstacles) continue;
    const fivebar::trajectory::PlanOutcome outcome = planner.plan(move.query({}));
    if (outcome.status != fivebar::trajectory::PlanStatus::Ok)
      throw std::runtime_error(std::string("bench mesh: no plan of thesis ") + move.name);
    moves.push_back({outcome.trajectory.points.front().position, move.goal()});
  }
  std::mt19937_64 random(kSeed);
  for (int i = 0; i < kRandomMoves; ++i) {
    fivebar::trajectory::PlanQuery query;
    query.start_joints = fivebar::cli::random_free_configuration(planner, random);
    query.goal = *planner.dynamics().kinematics().direct(
        fivebar::cli::random_free_configuration(planner, random));
    query.seed = 1;
    if (planner.plan(query).status == fivebar::trajectory::PlanStatus::Ok)
      moves.push_back({*query.start_joints, query.goal});
  }
  return moves;
}

/// The mix above, time-optimal (AUTO), client c starting at its c-th move: every call is planned
/// anew (a new request id; plannerd keeps only its A* paths between map cells, filled by the warm
/// up); the second argument asks for the quick search.
void throughput_mix(benchmark::State& state) {
  static const std::vector<MixMove> moves = mixed_moves();
  state.counters["moves"] = static_cast<double>(moves.size());
  const fivebar_PlanSearch search =
      state.range(1) != 0 ? fivebar_SEARCH_QUICK : fivebar_SEARCH_THOROUGH;
  time_throughput(state, [search](fivebar_PlanRequest& request, int client, int call) {
    const MixMove& move = moves[static_cast<std::size_t>(client + call) % moves.size()];
    request.start_from_current = false;
    request.start_position[0] = move.start.x();
    request.start_position[1] = move.start.y();
    request.goal = {move.goal.x(), move.goal.y()};
    request.method = fivebar_METHOD_AUTO;
    request.goal_mode = fivebar_WM_ANY;
    request.search = search;
    request.sample_period = 1e-3;
  });
}
BENCHMARK(throughput_mix)
    ->Name("mesh/throughput_mix")
    ->ArgNames({"clients", "quick"})
    ->ArgsProduct({{1, 2, 4, 8}, {0, 1}})
    ->UseRealTime()
    ->MinTime(kPlanMinTime)
    ->Unit(benchmark::kMillisecond);

/// ddsperf's fastest mode (listeners on both sides, its default, back to back) for the payload
/// sizes above (argument: bytes); the iteration time is its round trip (manual time).
void ddsperf_ping(benchmark::State& state) {
  for (auto _ : state) {
    const DdsperfRun run =
        run_ddsperf(static_cast<std::size_t>(state.range(0)), 0.0, "listener", "listener");
    if (std::isnan(run.round_trip_us)) {
      state.SkipWithError("no round trip in ddsperf's output (is ddsperf installed?)");
      return;
    }
    state.SetIterationTime(run.round_trip_us * 1e-6);
    state.counters["ddsperf_counted_us"] = run.counted_round_trip_us;
  }
  state.counters["payload_bytes"] = static_cast<double>(state.range(0));
}
BENCHMARK(ddsperf_ping)
    ->Name("mesh/ddsperf_ping")
    ->ArgName("bytes")
    ->Arg(256)
    ->Arg(16000)
    ->Arg(72300)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
