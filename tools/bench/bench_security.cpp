// Suite "security": the cost of DDS Security (Cyclone's builtin plugins, labs made by `fivebar
// security` in a scratch directory), each benchmark plain (`.../plain`, domain 226, the loopback
// config) and secured with each governance protection of `fivebar security init --protection`
// (`.../payload` ..., domain 227, every process with its identity's config on the same transport)
// side by side in one run; each secured row also gives its ratio to the plain one.
// - discovery: from a new participant to its plan client matched with plannerd (the handshake);
// - plan_overhead: a plan's round trip minus the planner's planning_time (as `bench mesh`);
// - joint_state: CPU per 1 kHz joint state sample at the writer (fivebar-execd, the whole
//   process: its control loop included in every row) and at a reader (this process, every
//   sample taken), and the control loop's lateness p99 (execd's LoopTiming in ExecutionStatus).
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_processes.hpp"
#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/security_commands.hpp"
#include "fivebar/topics.h"

namespace {

namespace contract = fivebar::contract;

namespace dds = fivebar::dds;
namespace fs = std::filesystem;
using fivebar::bench::Child;
using fivebar::bench::cpu_seconds;
using fivebar::bench::median;
using fivebar::bench::sibling;
using Clock = std::chrono::steady_clock;
using PlanClient = dds::Client<fivebar_PlanRequest, fivebar_PlanResponse>;

constexpr dds_domainid_t kPlainDomain = 226;
constexpr dds_domainid_t kSecuredDomain = 227;

/// 0: plain; k >= 1: secured with the (k-1)-th governance protection of `fivebar security init`.
using Mode = int;
constexpr Mode kPlain = 0;

/// The labs of the run, one per protection, made once; the plain mode keeps the transport config
/// of CYCLONEDDS_URI (`fivebar bench` sets the loopback one), each secured one has the same
/// transport plus the `<Security>` of each identity.
class Lab {
 public:
  static Lab& get() {
    static Lab lab;
    return lab;
  }
  static const std::vector<std::string>& protections() {
    static const std::vector<std::string> names = fivebar::cli::governance_protections();
    return names;
  }
  static int modes() { return 1 + static_cast<int>(protections().size()); }
  static std::string mode_name(Mode mode) {
    return mode == kPlain ? "plain" : protections().at(static_cast<std::size_t>(mode - 1));
  }
  dds_domainid_t domain(Mode mode) const { return mode == kPlain ? kPlainDomain : kSecuredDomain; }
  /// CYCLONEDDS_URI of an identity (envd, plannerd, execd, operator) in a mode.
  std::string uri(Mode mode, const std::string& identity) const {
    return mode == kPlain
               ? base_uri_
               : "file://" +
                     (dir_ / mode_name(mode) / "identities" / identity / "cyclonedds.xml").string();
  }
  std::vector<std::string> environment(Mode mode, const std::string& identity) const {
    return {"CYCLONEDDS_URI=" + uri(mode, identity)};
  }
  /// envd's state directory in a mode, in the run's scratch directory.
  std::string envd_state(Mode mode) const { return (dir_ / ("envd-" + mode_name(mode))).string(); }
  ~Lab() { fs::remove_all(dir_); }

 private:
  Lab()
      : dir_(fs::temp_directory_path() / ("fivebar_bench_security_" + std::to_string(::getpid()))) {
    const char* environment_uri = ::getenv("CYCLONEDDS_URI");
    base_uri_ = environment_uri != nullptr ? environment_uri : "";
    if (base_uri_.rfind("file://", 0) != 0 || base_uri_.find(',') != std::string::npos) {
      throw std::runtime_error(
          "bench security: CYCLONEDDS_URI must name one file:// config, got '" + base_uri_ + "'");
    }
    fs::remove_all(dir_);
    const std::string cli = sibling("fivebar") + " security ";
    const std::string domains = std::to_string(kPlainDomain) + "-" + std::to_string(kSecuredDomain);
    for (const std::string& protection : protections()) {
      const std::string lab = (dir_ / protection).string();
      run(cli + "init " + lab + " --lab bench --days 2 --domains " + domains + " --protection " +
          protection);
      for (const char* identity : {"envd", "plannerd", "execd", "operator"}) {
        run(cli + "add " + lab + " " + identity + " --role " + identity + " --days 2 --base " +
            base_uri_.substr(7));
      }
    }
  }
  static void run(const std::string& command) {
    if (std::system((command + " >/dev/null").c_str()) != 0)
      throw std::runtime_error("bench security: " + command + " failed");
  }

  fs::path dir_;
  std::string base_uri_;
};

/// The domain of a mode with the operator's config, for this process's participants: made before
/// them, deleted after them (the secured modes share one domain id, one after the other).
class ModeDomain {
 public:
  explicit ModeDomain(Mode mode)
      : handle_(
            dds_create_domain(Lab::get().domain(mode), Lab::get().uri(mode, "operator").c_str())) {
    if (handle_ < 0)
      throw std::runtime_error("bench security: cannot create the domain of " +
                               Lab::get().uri(mode, "operator"));
  }
  ModeDomain(const ModeDomain&) = delete;
  ModeDomain& operator=(const ModeDomain&) = delete;
  ~ModeDomain() { dds_delete(handle_); }

 private:
  dds_entity_t handle_;
};

/// Medians of the plain rows by benchmark, for the secured rows' ratios.
std::map<std::string, double>& plain_medians() {
  static std::map<std::string, double> medians;
  return medians;
}

/// Reports `value` under `name`, and for the secured row its ratio to the plain row's (same
/// benchmark `bench`).
void report(benchmark::State& state, Mode mode, const char* bench, const std::string& name,
            double value) {
  state.counters[name] = value;
  const std::string key = std::string(bench) + "/" + name;
  if (mode == kPlain) {
    plain_medians()[key] = value;
  } else if (const auto found = plain_medians().find(key); found != plain_medians().end()) {
    state.counters[name + "_ratio"] = value / found->second;
  }
}

/// envd, plannerd (and execd) of a mode, and a participant of the bench, the services ready.
struct Mesh {
  Mesh(Mode mode, bool with_execd)
      : domain(mode),
        envd({sibling("fivebar-envd"), "--domain", domain_arg(mode), "--log-level", "warn",
              "--state-dir", Lab::get().envd_state(mode)},
             Lab::get().environment(mode, "envd")),
        plannerd({sibling("fivebar-plannerd"), "--domain", domain_arg(mode), "--workers", "2",
                  "--settle", "0.2", "--log-level", "warn"},
                 Lab::get().environment(mode, "plannerd")),
        participant(Lab::get().domain(mode)),
        monitor(participant) {
    if (with_execd) {
      execd = std::make_unique<Child>(
          std::vector<std::string>{sibling("fivebar-execd"), "--domain", domain_arg(mode),
                                   "--robot", "dextar", "--log-level", "warn"},
          Lab::get().environment(mode, "execd"));
    }
    const std::string_view services[] = {"fivebar-envd", "fivebar-plannerd", "fivebar-execd"};
    if (!monitor.wait_ready(std::span(services, with_execd ? 3 : 2), DDS_SECS(30)))
      throw std::runtime_error("bench security: services did not start");
  }
  static std::string domain_arg(Mode mode) { return std::to_string(Lab::get().domain(mode)); }
  ModeDomain domain;
  Child envd;
  Child plannerd;
  std::unique_ptr<Child> execd;
  dds::Participant participant;
  contract::ServiceMonitor monitor;
};

const dds::Endpoints kPlanEndpoints{
    fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}};

/// Thesis move 2, straight line, 1 ms samples (222 points, 16 KB), as `bench mesh`.
dds::Sample<fivebar_PlanRequest> move2() {
  dds::Sample<fivebar_PlanRequest> request;
  request->start_position[0] = 2.6851336860202;
  request->start_position[1] = 3.131564468392616;
  request->goal = {0.150, 0.225};
  request->method = fivebar_METHOD_STRAIGHT_LINE;
  request->goal_mode = fivebar_WM_ANY;
  request->sample_period = 1e-3;
  return request;
}

/// A new participant until its plan client is matched with plannerd both ways (iteration time).
void discovery(benchmark::State& state, Mode mode) {
  Mesh mesh(mode, false);
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = Clock::now();
    const dds::Participant participant(Lab::get().domain(mode));
    PlanClient client(participant, kPlanEndpoints);
    if (!client.wait_for_server(DDS_SECS(10))) {
      state.SkipWithError("no plannerd matched within 10 s");
      return;
    }
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    state.SetIterationTime(times.back());
  }
  report(state, mode, "discovery", "matched_median_ms", 1e3 * median(times));
}

/// Plans of move 2 back to back: round trip minus plannerd's planning_time, medians.
void plan_overhead(benchmark::State& state, Mode mode) {
  Mesh mesh(mode, false);
  PlanClient client(mesh.participant, kPlanEndpoints);
  dds::Sample<fivebar_PlanRequest> request = move2();
  dds::Sample<fivebar_PlanResponse> response;
  std::vector<double> overheads;
  std::vector<double> trips;
  const auto call = [&] {
    request->request_id = 0;
    const auto sent = Clock::now();
    const dds::CallResult result =
        client.call(*request, response, {.attempt_timeout = DDS_SECS(10)});
    if (!result.ok() || response->status != fivebar_PLAN_OK) {
      state.SkipWithError(result.ok() ? dds::view(response->message).data()
                                      : result.message.c_str());
      return false;
    }
    trips.push_back(std::chrono::duration<double>(Clock::now() - sent).count());
    overheads.push_back(trips.back() - response->planning_time);
    return true;
  };
  // Warm up for 1.5 s as `bench mesh` does: a fresh plannerd's first calls are slower.
  for (const auto warm_up_end = Clock::now() + std::chrono::milliseconds(1500);
       Clock::now() < warm_up_end;) {
    if (!call()) return;
  }
  overheads.clear();
  trips.clear();
  for (auto _ : state) {
    if (!call()) return;
  }
  report(state, mode, "plan", "overhead_median_us", 1e6 * median(overheads));
  report(state, mode, "plan", "round_trip_median_us", 1e6 * median(trips));
}

/// fivebar-execd's 1 kHz joint states read here for 3 s per iteration, every sample taken (a
/// reader keeping 1 s of them): CPU time per sample of execd (the writer, its loop included) and
/// of this process (the reader: Cyclone's receive thread and the taking thread); and the control
/// loop's lateness p99 (over execd's window, median of its 10 Hz status in the timed seconds).
void joint_state(benchmark::State& state, Mode mode) {
  Mesh mesh(mode, true);
  const dds::Topic<fivebar_JointState> topic(mesh.participant, fivebar_topic_names_JOINT_STATE);
  dds::Reader<fivebar_JointState> reader(mesh.participant, topic,
                                         dds::reader_qos(dds::Profile::State).keep_last(1000));
  dds::SampleBuffer<fivebar_JointState> samples(256);
  const dds::Topic<fivebar_ExecutionStatus> status_topic(mesh.participant,
                                                         fivebar_topic_names_EXECUTION_STATUS);
  dds::Reader<fivebar_ExecutionStatus> status_reader(mesh.participant, status_topic,
                                                     dds::reader_qos(dds::Profile::State));
  dds::SampleBuffer<fivebar_ExecutionStatus> statuses(16);
  std::uint64_t taken = 0;
  std::uint64_t first_sequence = 0;
  std::uint64_t last_sequence = 0;
  std::vector<double> lateness_p99;
  const auto take_for = [&](std::chrono::milliseconds how_long) {
    for (const auto end = Clock::now() + how_long; Clock::now() < end;) {
      while (reader.take(samples).count > 0) {
        for (std::size_t i = 0; i < samples.size(); ++i) {
          if (!samples.valid(i)) continue;
          if (taken++ == 0) first_sequence = samples[i].sequence_number;
          last_sequence = samples[i].sequence_number;
        }
      }
      while (status_reader.take(statuses).count > 0) {
        for (std::size_t i = 0; i < statuses.size(); ++i) {
          if (statuses.valid(i)) lateness_p99.push_back(statuses[i].timing.lateness_p99);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  take_for(std::chrono::milliseconds(500));  // matched and flowing
  double writer_cpu = 0.0;
  double reader_cpu = 0.0;
  std::uint64_t timed_samples = 0;
  taken = 0;
  lateness_p99.clear();
  for (auto _ : state) {
    const std::uint64_t taken_before = taken;
    const double writer_before = cpu_seconds(mesh.execd->pid());
    const double reader_before = cpu_seconds(::getpid());
    take_for(std::chrono::seconds(3));
    writer_cpu += cpu_seconds(mesh.execd->pid()) - writer_before;
    reader_cpu += cpu_seconds(::getpid()) - reader_before;
    timed_samples += taken - taken_before;
  }
  if (timed_samples == 0 || lateness_p99.empty()) {
    state.SkipWithError("no joint state or execution status arrived");
    return;
  }
  // Samples execd wrote in the timed seconds that this reader never took: per-sample figures
  // would be too high by as much (a keep-last 1 reader taking every 10 ms saw 1 in 10).
  const std::uint64_t lost = last_sequence - first_sequence + 1 - taken;
  if (lost > 0) {
    state.SkipWithError(("the reader missed " + std::to_string(lost) + " joint states").c_str());
    return;
  }
  report(state, mode, "joint_state", "writer_cpu_us_per_sample",
         1e6 * writer_cpu / static_cast<double>(timed_samples));
  report(state, mode, "joint_state", "reader_cpu_us_per_sample",
         1e6 * reader_cpu / static_cast<double>(timed_samples));
  report(state, mode, "joint_state", "loop_lateness_p99_us", 1e6 * median(lateness_p99));
  state.counters["samples"] = static_cast<double>(timed_samples);
  state.counters["samples_written"] = static_cast<double>(last_sequence - first_sequence + 1);
}

/// Registers `security/NAME/MODE` for every mode, plain first (the secured rows' ratios need its
/// figures); configure sets each one's timing.
template <class Configure>
void register_modes(const std::string& name, void (*body)(benchmark::State&, Mode),
                    Configure configure) {
  for (Mode mode = kPlain; mode < Lab::modes(); ++mode) {
    configure(benchmark::RegisterBenchmark(
        ("security/" + name + "/" + Lab::mode_name(mode)).c_str(), body, mode));
  }
}

[[maybe_unused]] const bool registered = [] {
  register_modes("discovery", discovery, [](benchmark::internal::Benchmark* bench) {
    bench->Iterations(15)->UseManualTime()->Unit(benchmark::kMillisecond);
  });
  register_modes("plan_overhead", plan_overhead, [](benchmark::internal::Benchmark* bench) {
    bench->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(2.0);
  });
  register_modes("joint_state", joint_state, [](benchmark::internal::Benchmark* bench) {
    bench->Iterations(2)->UseRealTime()->Unit(benchmark::kSecond);
  });
  return true;
}();

}  // namespace
