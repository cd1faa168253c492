// Suite "dds": round trip of a request/reply through fivebar::dds (Client/Server with matching
// checks, dedup cache) versus a raw write/take ping-pong of the same payload, both within one
// process on loopback; and the CDR of a PlanResponse, Cyclone's generic sertype against ours
// (plan_response_type.hpp). Domain 230 (out of the tests' way); CYCLONEDDS_URI should name
// deploy/cyclonedds/loopback.xml. Compare with `ddsperf` ping/pong in the same session.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/dds/serialized.hpp"

namespace {

namespace contract = fivebar::contract;

namespace dds = fivebar::dds;

constexpr dds_domainid_t kBenchDomain = 230;
constexpr dds_duration_t kWait = DDS_SECS(10);

/// Runs step() on a thread until destruction, then wake()s it out of its wait and joins it.
class Background {
 public:
  template <class Step, class Wake>
  Background(Step step, Wake wake)
      : wake_(wake), thread_([this, step] {
          while (!stop_) step();
        }) {}
  ~Background() {
    stop_ = true;
    wake_();
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::function<void()> wake_;
  std::thread thread_;
};

/// A PlanResponse of n trajectory points (72 bytes each on the wire).
void fill_reply(fivebar_PlanResponse& reply, std::uint32_t n) {
  dds::resize(reply.points, n);
  for (std::uint32_t i = 0; i < n; ++i) reply.points._buffer[i].time_from_start = i * 1e-3;
  reply.duration = n * 1e-3;
}

void request_reply(benchmark::State& state) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  const dds::Endpoints endpoints{"fivebar/bench_plan_request", "fivebar/bench_plan_response", {}};
  dds::Participant participant(kBenchDomain);
  dds::Server<fivebar_PlanRequest, fivebar_PlanResponse> server(participant, endpoints);
  Background serving(
      [&] {
        server.serve(
            [n](const fivebar_PlanRequest&, fivebar_PlanResponse& reply) { fill_reply(reply, n); },
            DDS_MSECS(100));
      },
      [&] { server.wake(); });
  dds::Client<fivebar_PlanRequest, fivebar_PlanResponse> client(participant, endpoints);
  if (!client.wait_for_server(kWait)) throw std::runtime_error("bench: server not matched");
  dds::Sample<fivebar_PlanResponse> reply;
  for (auto _ : state) {
    fivebar_PlanRequest request{};
    const dds::CallResult result = client.call(request, reply);
    if (!result.ok()) {
      state.SkipWithError(result.message.c_str());
      break;
    }
    benchmark::DoNotOptimize(reply->points._buffer);
  }
  state.counters["payload_bytes"] = 72.0 * n;
}
BENCHMARK(request_reply)
    ->Name("dds/request_reply")
    ->Arg(1)
    ->Arg(300)
    ->Arg(1000)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

/// The same exchange without the layer's request/reply: a PlanRequest out, a prebuilt PlanResponse
/// of n points back, plain write and take on both sides.
void raw_ping_pong(benchmark::State& state) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  dds::Participant participant(kBenchDomain);
  dds::Topic<fivebar_PlanRequest> ping_topic(participant, "fivebar/bench_ping");
  dds::Topic<fivebar_PlanResponse> pong_topic(participant, "fivebar/bench_pong");
  dds::Writer<fivebar_PlanRequest> ping(participant, ping_topic,
                                        dds::writer_qos(dds::Profile::Command));
  dds::Reader<fivebar_PlanRequest> ping_in(participant, ping_topic,
                                           dds::reader_qos(dds::Profile::Command));
  dds::Writer<fivebar_PlanResponse> pong(participant, pong_topic,
                                         dds::writer_qos(dds::Profile::Command));
  dds::Reader<fivebar_PlanResponse> pong_in(participant, pong_topic,
                                            dds::reader_qos(dds::Profile::Command));
  if (!ping.wait_for_readers(1, kWait) || !pong.wait_for_readers(1, kWait)) {
    throw std::runtime_error("bench: ping/pong not matched");
  }
  dds::SampleBuffer<fivebar_PlanRequest> requests(1);
  dds::Sample<fivebar_PlanResponse> reply;
  fill_reply(*reply, n);
  Background echo(
      [&] {
        if (ping_in.wait_for_data(DDS_MSECS(100)) && ping_in.take(requests).count == 1 &&
            requests.valid(0)) {
          reply->request_id = requests[0].request_id;
          static_cast<void>(pong.write(*reply));
        }
      },
      [&] { ping_in.wake(); });
  fivebar_PlanRequest request{};
  dds::SampleBuffer<fivebar_PlanResponse> buffer(1);
  for (auto _ : state) {
    ++request.request_id;
    if (ping.write(request) != dds::Retcode::Ok) {
      state.SkipWithError("ping write failed");
      break;
    }
    bool back = false;
    while (!back && pong_in.wait_for_data(kWait))
      back = pong_in.take(buffer).count == 1 && buffer.valid(0);
    if (!back) {
      state.SkipWithError("pong lost");
      break;
    }
  }
  state.counters["payload_bytes"] = 72.0 * n;
}
BENCHMARK(raw_ping_pong)
    ->Name("dds/raw_ping_pong")
    ->Arg(1)
    ->Arg(300)
    ->Arg(1000)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

/// Cyclone's own sertype of PlanResponse (the one dds_create_topic makes from the descriptor): it
/// has no public getter, so it is read off a serdata that a reader of such a topic takes.
ddsi_sertype* generic_plan_response_sertype(const dds::Participant& participant) {
  dds::Topic<fivebar_PlanResponse> own_topic(participant, "fivebar/bench_cdr");
  dds::UntypedTopic generic_topic(participant, "fivebar/bench_cdr", &fivebar_PlanResponse_desc);
  dds::Writer<fivebar_PlanResponse> writer(participant, own_topic,
                                           dds::writer_qos(dds::Profile::Command));
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), generic_topic.handle(),
                        dds::reader_qos(dds::Profile::Command).get(), nullptr);
  if (reader < 0 || !writer.wait_for_readers(1, kWait))
    throw std::runtime_error("bench: cdr topic not matched");
  dds::Sample<fivebar_PlanResponse> sample;
  writer.write_or_throw(*sample);
  ddsi_serdata* taken = nullptr;
  dds_sample_info_t info{};
  for (int i = 0; i < 5000 && dds_takecdr(reader, &taken, 1, &info, DDS_ANY_STATE) != 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (taken == nullptr) throw std::runtime_error("bench: no sample of Cyclone's sertype");
  ddsi_sertype* type = ddsi_sertype_ref(taken->type);
  ddsi_serdata_unref(taken);
  dds_delete(reader);
  return type;
}

/// One reply's CDR as each end pays it, with the sertype of argument 0 (0 Cyclone's, 1 ours) and
/// argument 1 points: the writer's from_sample (serialize, key), the receiver's from_ser_iov (copy,
/// check, key) and the reader's to_sample (decode into a sample that holds the previous reply).
void plan_response_cdr(benchmark::State& state) {
  const bool own = state.range(0) == 1;
  const auto n = static_cast<std::uint32_t>(state.range(1));
  dds::Participant participant(kBenchDomain);
  ddsi_sertype* type =
      own ? contract::new_plan_response_sertype() : generic_plan_response_sertype(participant);
  dds::Sample<fivebar_PlanResponse> reply;
  fill_reply(*reply, n);
  dds::assign_string(reply->client_id, "host-1234-1", "client_id");
  dds::assign_string(reply->planner_id, "plannerd-1", "planner_id");
  std::vector<std::byte> bytes;
  dds::Sample<fivebar_PlanResponse> taken;
  for (auto _ : state) {
    ++reply->request_id;
    ddsi_serdata* written = ddsi_serdata_from_sample(type, SDK_DATA, reply.get());
    bytes.resize(ddsi_serdata_size(written));
    ddsi_serdata_to_ser(written, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(written);
    ddsrt_iovec_t iov{bytes.data(), static_cast<ddsrt_iov_len_t>(bytes.size())};
    ddsi_serdata* received = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
    if (received == nullptr || !ddsi_serdata_to_sample(received, taken.get(), nullptr, nullptr)) {
      state.SkipWithError("CDR rejected");
      break;
    }
    ddsi_serdata_unref(received);
    benchmark::DoNotOptimize(taken->points._buffer);
  }
  ddsi_sertype_unref(type);
  state.SetLabel(own ? "ours" : "Cyclone's");
  state.counters["payload_bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(plan_response_cdr)
    ->Name("dds/plan_response_cdr")
    ->ArgNames({"own", "points"})
    ->ArgsProduct({{0, 1}, {0, 222, 1004}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
