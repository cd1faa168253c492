// Planning across the virtual lab (issue 20): envd and plannerd on pc1 (a second plannerd on pc3),
// the test as a client on pc4, each test with both lab templates. Domains 120-125.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "lab_mesh.hpp"

namespace fivebar::test::lab {
namespace {

using model::WorkingMode;

/// Thesis move 2 (DESIGN.md §4) straight in joint space, 1 ms samples (a 16 KB reply); request k
/// aims k * 0.1 mm lower (k < 50), so that each is planned anew.
struct Move2 {
  Joints start = ik({-0.150, 0.225}, WorkingMode::MinusMinus);
  Vec2 goal(int k) const { return {0.150, 0.225 - 1e-4 * (k % 50)}; }
  dds::Sample<fivebar_PlanRequest> request(int k) const {
    auto request = plan_request(start, goal(k), fivebar_METHOD_STRAIGHT_LINE);
    request->sample_period = 1e-3;
    return request;
  }
};

/// True when expect_valid_plan found nothing wrong with the answer (its failures are reported).
bool valid_plan(const fivebar_PlanResponse& response, const Joints& start, const Vec2& goal) {
  const auto* result = ::testing::UnitTest::GetInstance()->current_test_info()->result();
  const int before = result->total_part_count();
  expect_valid_plan(response, start, goal);
  return result->total_part_count() == before;
}

/// Round trips [s] of `calls` calls of move 2 (new requests) from the test's participant.
std::vector<double> round_trips(LabMesh& mesh, int calls, dds::Sample<fivebar_PlanResponse>& last) {
  const Move2 move;
  PlanClient client(mesh.participant(), plan_endpoints());
  EXPECT_TRUE(client.wait_for_server(DDS_SECS(20)));
  std::vector<double> seconds;
  for (int k = 0; k < calls; ++k) {
    auto request = move.request(0);
    const auto start = Clock::now();
    const dds::CallResult result = client.call(*request, last, {.attempt_timeout = DDS_SECS(5)});
    seconds.push_back(seconds_since(start));
    EXPECT_TRUE(result.ok()) << result.message;
  }
  return seconds;
}

class LabPlanning : public LabTest {};

// No fault: a plan from pc4 is answered by pc1's planner with the same trajectory as on loopback
// (the same services, all on one PC's loopback), at about the loopback's round trip.
TEST_P(LabPlanning, APlanFromTheClientPcIsTheLoopbackPlan) {
  LabMesh mesh(GetParam(), 120 + GetParam().index);
  constexpr int kCalls = 20;
  dds::Sample<fivebar_PlanResponse> on_loopback;
  std::vector<double> loopback_trips;
  {
    mesh.use_config("loopback.xml");
    auto envd = mesh.ready("pc4", "fivebar-envd", {}, "envd-loopback");
    auto plannerd = mesh.ready("pc4", "fivebar-plannerd", {}, "plannerd-loopback");
    loopback_trips = round_trips(mesh, kCalls, on_loopback);
    mesh.drop_participant();
  }
  mesh.use_config(GetParam().file);
  auto envd = mesh.ready("pc1", "fivebar-envd", {}, "envd");
  auto plannerd = mesh.ready("pc1", "fivebar-plannerd", {}, "plannerd");
  dds::Sample<fivebar_PlanResponse> across;
  const std::vector<double> lab_trips = round_trips(mesh, kCalls, across);

  const Move2 move;
  expect_valid_plan(*across, move.start, move.goal(0));
  ASSERT_EQ(across->points._length, on_loopback->points._length);
  EXPECT_EQ(across->duration, on_loopback->duration);
  for (std::uint32_t i = 0; i < across->points._length; ++i) {
    for (int k = 0; k < 2; ++k) {
      ASSERT_EQ(across->points._buffer[i].position[k], on_loopback->points._buffer[i].position[k])
          << i;
      ASSERT_EQ(across->points._buffer[i].effort[k], on_loopback->points._buffer[i].effort[k]) << i;
    }
  }
  Figures()
      .add("calls", kCalls)
      .add("round_trip_median_s", median(lab_trips))
      .add("round_trip_max_s", maximum(lab_trips))
      .add("loopback_round_trip_median_s", median(loopback_trips))
      .add("lab_over_loopback", median(lab_trips) / median(loopback_trips))
      .add("planning_time_s", across->planning_time)
      .print(GetParam().name);
}

/// What a client saw of one call.
struct CallRecord {
  Clock::time_point sent;
  Clock::time_point ended;
  bool answered = false;
  std::string message;  ///< the failure's, or the planner_id of the answer
  std::uint64_t request_id = 0;
  dds::Sample<fivebar_PlanResponse> response;
};

/// Every reply to one client, as a second reader of the reply topic sees them: two different
/// answers to a request would be a wrong answer the client itself never shows.
class ReplyWitness {
 public:
  ReplyWitness(const dds::Participant& participant, std::string client_id)
      : client_id_(std::move(client_id)),
        topic_(participant, fivebar_topic_names_PLAN_RESPONSE),
        reader_(participant, topic_, dds::reader_qos(dds::Profile::command)) {}

  void take() {
    while (reader_.take(buffer_).count > 0) {
      for (std::size_t i = 0; i < buffer_.size(); ++i) {
        if (!buffer_.valid(i) || dds::view(buffer_[i].client_id) != client_id_) continue;
        const fivebar_PlanResponse& reply = buffer_[i];
        Seen& seen = seen_[reply.request_id];
        seen.planners.insert(std::string(dds::view(reply.planner_id)));
        seen.answers.insert(std::to_string(static_cast<int>(reply.status)) + "/" +
                            std::to_string(reply.duration) + "/" +
                            std::to_string(reply.points._length));
      }
    }
  }
  /// Requests with two or more different answers (status, duration, points).
  int requests_answered_differently() const {
    return count([](const Seen& seen) { return seen.answers.size() > 1; });
  }
  /// Requests answered by two or more planners (idl/README.md: each is answered once).
  int requests_answered_by_two_planners() const {
    return count([](const Seen& seen) { return seen.planners.size() > 1; });
  }

 private:
  struct Seen {
    std::set<std::string> planners;
    std::set<std::string> answers;
  };
  template <class Pred>
  int count(Pred pred) const {
    return static_cast<int>(std::count_if(seen_.begin(), seen_.end(),
                                          [&](const auto& entry) { return pred(entry.second); }));
  }

  std::string client_id_;
  dds::Topic<fivebar_PlanResponse> topic_;
  dds::Reader<fivebar_PlanResponse> reader_;
  dds::SampleBuffer<fivebar_PlanResponse> buffer_{8};
  std::map<std::uint64_t, Seen> seen_;
};

// Two planners (pc1, pc3) and a client on pc4 calling every 50 ms; pc1's planner, the one that
// claims (lowest instance id), is killed with SIGKILL and restarted, kCycles times. Every call is
// answered or fails with a message; none gets a wrong answer (a trajectory that fails the checks,
// or two different answers to one request).
TEST_P(LabPlanning, PlannerFailoverAnswersEveryCallRightOrSaysWhy) {
  LabMesh mesh(GetParam(), 122 + GetParam().index);
  constexpr int kCycles = 5;
  constexpr auto kPace = std::chrono::milliseconds(50);
  const dds::CallOptions options{.attempt_timeout = DDS_MSECS(500), .attempts = 6};
  auto envd = mesh.ready("pc1", "fivebar-envd", {}, "envd");
  const std::vector<std::string> pc1_args{"--instance-id", "pc1-plannerd"};
  auto first = mesh.ready("pc1", "fivebar-plannerd", pc1_args, "plannerd-pc1-0");
  auto second =
      mesh.ready("pc3", "fivebar-plannerd", {"--instance-id", "pc3-plannerd"}, "plannerd-pc3");

  PlanClient client(mesh.participant(), plan_endpoints(), "lab-failover");
  ReplyWitness witness(mesh.participant(), client.client_id());
  ASSERT_TRUE(client.wait_for_server(DDS_SECS(20)));
  std::mutex mutex;
  std::vector<CallRecord> calls;  // guarded by mutex
  std::atomic<bool> calling{true};
  std::thread caller([&] {
    const Move2 move;
    for (int k = 0; calling; ++k) {
      CallRecord record;
      auto request = move.request(k);
      const auto sent = Clock::now();
      record.sent = sent;
      const dds::CallResult result = client.call(*request, record.response, options);
      record.ended = Clock::now();
      record.answered = result.ok();
      record.request_id = request->request_id;
      record.message =
          result.ok() ? std::string(dds::view(record.response->planner_id)) : result.message;
      {
        std::scoped_lock lock(mutex);
        calls.push_back(std::move(record));
      }
      witness.take();
      std::this_thread::sleep_until(sent + kPace);
    }
  });
  // Waits (up to 15 s) for the first call that `planner` answered and that ended after `since`;
  // returns the seconds from `since` to its end, or a negative value.
  const auto answered_by = [&](const std::string& planner, Clock::time_point since) {
    const auto deadline = since + std::chrono::seconds(15);
    while (Clock::now() < deadline) {
      {
        std::scoped_lock lock(mutex);
        for (const CallRecord& call : calls) {
          if (call.answered && call.ended > since && call.message == planner)
            return std::chrono::duration<double>(call.ended - since).count();
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1.0;
  };
  std::vector<double> failover;  // kill of pc1's planner -> first answer by pc3's [s]
  std::vector<double> comeback;  // restart of pc1's planner -> its first answer [s]
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (int cycle = 1; cycle <= kCycles; ++cycle) {
    const auto killed = Clock::now();
    first->kill();
    failover.push_back(answered_by("pc3-plannerd", killed));
    EXPECT_GE(failover.back(), 0.0) << "cycle " << cycle << ": pc3's planner never answered";
    const auto restarted = Clock::now();
    first =
        mesh.start("pc1", "fivebar-plannerd", pc1_args, "plannerd-pc1-" + std::to_string(cycle));
    comeback.push_back(answered_by("pc1-plannerd", restarted));
    EXPECT_GE(comeback.back(), 0.0)
        << "cycle " << cycle << ": the restarted planner never answered\n"
        << first->log_text();
  }
  calling = false;
  caller.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // late second answers
  witness.take();

  const Move2 move;
  int answered = 0;
  int failed = 0;
  int invalid = 0;
  for (std::size_t k = 0; k < calls.size(); ++k) {
    const CallRecord& call = calls[k];
    if (!call.answered || call.response->status != fivebar_PLAN_OK) {
      ++failed;  // no answer, or a refusal (e.g. PLAN_BUSY): both say why
      EXPECT_FALSE(call.answered ? dds::view(call.response->message).empty()
                                 : call.message.empty());
      continue;
    }
    ++answered;
    if (!valid_plan(*call.response, move.start, move.goal(static_cast<int>(k)))) ++invalid;
  }
  const int answered_differently = witness.requests_answered_differently();
  EXPECT_EQ(invalid, 0);
  EXPECT_EQ(answered_differently, 0);
  EXPECT_GT(answered, 0);
  const double per_1000 = 1000.0 / static_cast<double>(calls.size());
  Figures()
      .add("cycles", kCycles)
      .add("calls", static_cast<double>(calls.size()))
      .add("answered", answered)
      .add("failed", failed)
      .add("wrong", invalid + answered_differently)
      .add("answered_by_two_planners", witness.requests_answered_by_two_planners())
      .add("answered_per_1000", answered * per_1000)
      .add("failed_per_1000", failed * per_1000)
      .add("failover_median_s", median(failover))
      .add("failover_max_s", maximum(failover))
      .add("restart_median_s", median(comeback))
      .add("restart_max_s", maximum(comeback))
      .print(GetParam().name);
}

// 20 % of the UDP packets leaving and entering the client PC dropped (nftables in pc4): 10 calls,
// every one answered with a valid plan. The target is a median under 1 s (measured, not
// asserted).
TEST_P(LabPlanning, EveryCallIsAnsweredAtTwentyPercentUdpLossOnTheClientPc) {
  if (run_command("sh -c 'command -v nft'").exit_code != 0)
    GTEST_SKIP() << "nft (Debian package nftables) is missing: tools/setup.sh installs it";
  LabMesh mesh(GetParam(), 124 + GetParam().index);
  constexpr int kCalls = 10;
  auto envd = mesh.ready("pc1", "fivebar-envd", {}, "envd");
  auto plannerd = mesh.ready("pc1", "fivebar-plannerd", {}, "plannerd");
  PlanClient client(mesh.participant(), plan_endpoints());
  ASSERT_TRUE(client.wait_for_server(DDS_SECS(20)));
  mesh.net().drop_udp("pc4", 20);
  const Move2 move;
  std::vector<double> seconds;
  int valid = 0;
  for (int k = 0; k < kCalls; ++k) {
    auto request = move.request(k);
    dds::Sample<fivebar_PlanResponse> response;
    const auto start = Clock::now();
    const dds::CallResult result =
        client.call(*request, response, {.attempt_timeout = DDS_MSECS(500), .attempts = 60});
    seconds.push_back(seconds_since(start));
    ASSERT_TRUE(result.ok()) << "call " << k << ": " << result.message;
    if (valid_plan(*response, move.start, move.goal(k))) ++valid;
  }
  EXPECT_EQ(valid, kCalls);
  Figures()
      .add("loss_percent", 20)
      .add("calls", kCalls)
      .add("valid", valid)
      .add("latency_median_s", median(seconds))
      .add("latency_max_s", maximum(seconds))
      .print(GetParam().name);
}

INSTANTIATE_TEST_SUITE_P(Lab, LabPlanning, ::testing::ValuesIn(kLabConfigs), config_name);

}  // namespace
}  // namespace fivebar::test::lab
