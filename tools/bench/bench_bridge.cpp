// Suite "bridge": fivebar-bridge's added latency (issue 22). fivebar-execd publishes its 1 kHz
// fivebar/joint_state; fivebar-bridge forwards each sample to 1, 4 or 16 Foxglove WebSocket
// clients of this process, and a plain DDS reader here (its data listener, on Cyclone's receive
// thread) takes the same samples in the same run. Latency: arrival (wall clock) minus the DDS
// source timestamp the bridge puts on each Message Data frame. Also the bridge's CPU time per
// message it sent. Domain 189, loopback via CYCLONEDDS_URI, port 18765.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_processes.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/qos.hpp"
#include "fivebar/dds/topic.hpp"
#include "fivebar/topics.h"
#include "foxglove_clients.hpp"

namespace {

namespace contract = fivebar::contract;

namespace dds = fivebar::dds;
using fivebar::bench::Child;
using fivebar::bench::cpu_seconds;
using fivebar::bench::FoxgloveClients;
using fivebar::bench::quantile;
using fivebar::bench::sibling;
using Clock = std::chrono::steady_clock;

constexpr dds_domainid_t kBridgeDomain = 189;
constexpr int kPort = 18765;
constexpr auto kWindow = std::chrono::seconds(3);  ///< measured per iteration

/// Arrival minus source timestamp [s] of every joint state a plain reader takes, on Cyclone's
/// receive thread.
class PlainReader {
 public:
  explicit PlainReader(const dds::Participant& participant)
      : topic_(participant, fivebar_topic_names_JOINT_STATE),
        reader_(participant, topic_, dds::reader_qos(dds::Profile::State).keep_last(1000)),
        buffer_(64) {
    dds::set_data_listener(reader_.handle(), &PlainReader::on_data, this, "bench bridge reader");
  }
  ~PlainReader() { dds::clear_listener(reader_.handle(), this); }
  void clear() {
    std::scoped_lock lock(mutex_);
    latencies_.clear();
  }
  std::vector<double> latencies() const {
    std::scoped_lock lock(mutex_);
    return latencies_;
  }

 private:
  static void on_data(dds_entity_t, void* self) {
    const dds::CycloneCall call(self);
    auto& reader = *static_cast<PlainReader*>(self);
    while (reader.reader_.take(reader.buffer_).count > 0) {
      const dds_time_t now = dds_time();
      std::scoped_lock lock(reader.mutex_);
      for (std::size_t i = 0; i < reader.buffer_.size(); ++i) {
        if (!reader.buffer_.valid(i)) continue;
        reader.latencies_.push_back(
            1e-9 * static_cast<double>(now - reader.buffer_.info(i).source_timestamp));
      }
    }
  }

  dds::Topic<fivebar_JointState> topic_;
  dds::Reader<fivebar_JointState> reader_;
  dds::SampleBuffer<fivebar_JointState> buffer_;
  mutable std::mutex mutex_;
  std::vector<double> latencies_;
};

/// fivebar-execd and fivebar-bridge on the bench domain, both serving.
struct BridgeMesh {
  BridgeMesh()
      : execd({sibling("fivebar-execd"), "--domain", std::to_string(kBridgeDomain), "--robot",
               "dextar", "--log-level", "warn"}),
        bridge({sibling("fivebar-bridge"), "--domain", std::to_string(kBridgeDomain), "--port",
                std::to_string(kPort), "--log-level", "warn"}),
        participant(kBridgeDomain),
        monitor(participant) {
    const std::string_view services[] = {"fivebar-execd", "fivebar-bridge"};
    if (!monitor.wait_ready(services, DDS_SECS(30)))
      throw std::runtime_error("bench bridge: services did not start");
  }
  Child execd;
  Child bridge;
  dds::Participant participant;
  contract::ServiceMonitor monitor;
};

void latency(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  BridgeMesh mesh;
  PlainReader plain(mesh.participant);
  FoxgloveClients foxglove(kPort, clients, fivebar_topic_names_JOINT_STATE, 20.0);
  std::vector<double> bridged;
  std::vector<double> direct;
  double bridge_cpu = 0.0;
  for (auto _ : state) {
    foxglove.clear();
    plain.clear();
    const double cpu_before = cpu_seconds(mesh.bridge.pid());
    std::this_thread::sleep_for(kWindow);
    bridge_cpu += cpu_seconds(mesh.bridge.pid()) - cpu_before;
    const auto more_bridged = foxglove.latencies();
    const auto more_direct = plain.latencies();
    bridged.insert(bridged.end(), more_bridged.begin(), more_bridged.end());
    direct.insert(direct.end(), more_direct.begin(), more_direct.end());
  }
  if (bridged.empty() || direct.empty()) {
    state.SkipWithError("no joint state arrived");
    return;
  }
  const double bridge_p99 = quantile(bridged, 0.99);
  const double direct_p99 = quantile(direct, 0.99);
  state.counters["bridge_p50_us"] = 1e6 * quantile(bridged, 0.5);
  state.counters["bridge_p99_us"] = 1e6 * bridge_p99;
  state.counters["reader_p50_us"] = 1e6 * quantile(direct, 0.5);
  state.counters["reader_p99_us"] = 1e6 * direct_p99;
  state.counters["added_p99_us"] = 1e6 * (bridge_p99 - direct_p99);
  state.counters["bridge_cpu_us_per_message"] =
      1e6 * bridge_cpu / static_cast<double>(bridged.size());
  state.counters["messages"] = static_cast<double>(bridged.size());
}
BENCHMARK(latency)
    ->Name("bridge/latency/clients")
    ->Arg(1)
    ->Arg(4)
    ->Arg(16)
    ->Iterations(3)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
