// Planning across the virtual lab (issue 20): envd and plannerd on pc1 (a second plannerd on pc3),
// the test as a client on pc4, each test with both lab templates. Domains 120-125.
#include <gtest/gtest.h>

#include <array>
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
        reader_(participant, topic_, dds::reader_qos(dds::Profile::Command)) {}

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

/// Cycles of a fault test: FIVEBAR_LAB_CYCLES (`fivebar bench lab` sets 20), else `fallback`.
int lab_cycles(int fallback) {
  const char* text = std::getenv("FIVEBAR_LAB_CYCLES");
  const int cycles = text == nullptr ? 0 : std::atoi(text);
  return cycles > 0 ? cycles : fallback;
}

/// A client on pc4 calling move 2 every 50 ms (new requests) from a thread of its own until
/// finish(); what it saw of every call, and a witness of its replies.
class SteadyCaller {
 public:
  SteadyCaller(const dds::Participant& participant, const std::string& client_id)
      : client_(participant, plan_endpoints(), client_id),
        witness_(participant, client_.client_id()) {
    EXPECT_TRUE(client_.wait_for_server(DDS_SECS(20)));
    thread_ = std::thread([this] { run(); });
  }
  SteadyCaller(const SteadyCaller&) = delete;
  SteadyCaller& operator=(const SteadyCaller&) = delete;
  ~SteadyCaller() { finish(); }

  /// Seconds from `since` to the end of this client's first call that `planner` answered after
  /// it; negative when there is none yet.
  double answered_by(const std::string& planner, Clock::time_point since) const {
    std::scoped_lock lock(mutex_);
    for (const CallRecord& call : calls_) {
      if (call.answered && call.ended > since && call.message == planner)
        return std::chrono::duration<double>(call.ended - since).count();
    }
    return -1.0;
  }
  /// Stops calling; then the late replies are taken by the witness.
  void finish() {
    if (!thread_.joinable()) return;
    calling_ = false;
    thread_.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // late second answers
    witness_.take();
  }
  const std::vector<CallRecord>& calls() const { return calls_; }  ///< after finish()
  const ReplyWitness& witness() const { return witness_; }

 private:
  void run() {
    constexpr auto kPace = std::chrono::milliseconds(50);
    const dds::CallOptions options{.attempt_timeout = DDS_MSECS(500), .attempts = 6};
    const Move2 move;
    for (int k = 0; calling_; ++k) {
      CallRecord record;
      auto request = move.request(k);
      const auto sent = Clock::now();
      record.sent = sent;
      const dds::CallResult result = client_.call(*request, record.response, options);
      record.ended = Clock::now();
      record.answered = result.ok();
      record.request_id = request->request_id;
      record.message =
          result.ok() ? std::string(dds::view(record.response->planner_id)) : result.message;
      {
        std::scoped_lock lock(mutex_);
        calls_.push_back(std::move(record));
      }
      witness_.take();
      std::this_thread::sleep_until(sent + kPace);
    }
  }

  PlanClient client_;
  ReplyWitness witness_;
  mutable std::mutex mutex_;
  std::vector<CallRecord> calls_;  // guarded by mutex_ while the thread runs
  std::atomic<bool> calling_{true};
  std::thread thread_;
};

/// One plannerd of the failover test, restarted under the same instance id.
struct LabPlanner {
  std::string pc;
  std::string instance;
  std::unique_ptr<ServiceProcess> process;

  void start(const LabMesh& mesh, int restarts) {
    process = mesh.start(pc, "fivebar-plannerd", {"--instance-id", instance},
                         instance + "-" + std::to_string(restarts));
  }
};

// Two planners (pc1, pc3) and two clients on pc4 calling every 50 ms; each planner in turn is
// killed with SIGKILL and restarted, lab_cycles(3) times: pc1's, the one that claims (lowest
// instance id), then pc3's. Every call is answered or fails with a message; none gets a wrong
// answer (a trajectory that fails the checks, or two different answers to one request).
TEST_P(LabPlanning, PlannerFailoverAnswersEveryCallRightOrSaysWhy) {
  LabMesh mesh(GetParam(), 122 + GetParam().index);
  const int cycles = lab_cycles(3);
  auto envd = mesh.ready("pc1", "fivebar-envd", {}, "envd");
  std::array<LabPlanner, 2> planners{LabPlanner{"pc1", "pc1-plannerd", nullptr},
                                     LabPlanner{"pc3", "pc3-plannerd", nullptr}};
  for (LabPlanner& planner : planners) {
    planner.start(mesh, 0);
    ASSERT_TRUE(planner.process->wait_for_log("ready: instance")) << planner.process->log_text();
  }
  std::array<std::unique_ptr<SteadyCaller>, 2> callers{
      std::make_unique<SteadyCaller>(mesh.participant(), "lab-failover-1"),
      std::make_unique<SteadyCaller>(mesh.participant(), "lab-failover-2")};
  // Waits (up to 15 s) for the first call of any client that `planner` answered and that ended
  // after `since`; returns the seconds from `since` to its end, or a negative value.
  const auto answered_by = [&](const std::string& planner, Clock::time_point since) {
    const auto deadline = since + std::chrono::seconds(15);
    while (Clock::now() < deadline) {
      double first = -1.0;
      for (const auto& caller : callers) {
        const double seconds = caller->answered_by(planner, since);
        if (seconds >= 0.0 && (first < 0.0 || seconds < first)) first = seconds;
      }
      if (first >= 0.0) return first;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1.0;
  };
  std::vector<double> failover;      // kill of pc1's planner -> first answer by pc3's [s]
  std::vector<double> comeback;      // restart of pc1's planner -> its first answer [s]
  std::vector<double> other_killed;  // kill of pc3's planner -> next answer by pc1's [s]
  std::vector<double> other_ready;   // restart of pc3's planner -> it is ready [s]
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (int cycle = 1; cycle <= cycles; ++cycle) {
    for (std::size_t which = 0; which < planners.size(); ++which) {
      LabPlanner& planner = planners[which];
      const LabPlanner& other = planners[1 - which];
      const auto killed = Clock::now();
      planner.process->kill();
      (which == 0 ? failover : other_killed).push_back(answered_by(other.instance, killed));
      EXPECT_GE((which == 0 ? failover : other_killed).back(), 0.0)
          << "cycle " << cycle << ": " << other.instance << " never answered";
      const auto restarted = Clock::now();
      planner.start(mesh, cycle);
      if (which == 0) {
        comeback.push_back(answered_by(planner.instance, restarted));
      } else {
        const bool ready = planner.process->wait_for_log("ready: instance");
        other_ready.push_back(ready ? seconds_since(restarted) : -1.0);
      }
      EXPECT_GE((which == 0 ? comeback : other_ready).back(), 0.0)
          << "cycle " << cycle << ": the restarted " << planner.instance << " never answered\n"
          << planner.process->log_text();
    }
  }
  for (auto& caller : callers) caller->finish();

  const Move2 move;
  int calls = 0;
  int answered = 0;
  int failed = 0;
  int wrong = 0;
  int answered_by_two_planners = 0;
  for (const auto& caller : callers) {
    for (std::size_t k = 0; k < caller->calls().size(); ++k) {
      const CallRecord& call = caller->calls()[k];
      ++calls;
      if (!call.answered || call.response->status != fivebar_PLAN_OK) {
        ++failed;  // no answer, or a refusal (e.g. PLAN_BUSY): both say why
        EXPECT_FALSE(call.answered ? dds::view(call.response->message).empty()
                                   : call.message.empty());
        continue;
      }
      ++answered;
      if (!valid_plan(*call.response, move.start, move.goal(static_cast<int>(k)))) ++wrong;
    }
    wrong += caller->witness().requests_answered_differently();
    answered_by_two_planners += caller->witness().requests_answered_by_two_planners();
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(answered, 0);
  const double per_1000 = 1000.0 / static_cast<double>(calls);
  Figures()
      .add("cycles", cycles)
      .add("clients", static_cast<double>(callers.size()))
      .add("calls", calls)
      .add("answered", answered)
      .add("failed", failed)
      .add("wrong", wrong)
      .add("answered_by_two_planners", answered_by_two_planners)
      .add("answered_per_1000", answered * per_1000)
      .add("failed_per_1000", failed * per_1000)
      .add("wrong_per_1000", wrong * per_1000)
      .add("failover_median_s", median(failover))
      .add("failover_max_s", maximum(failover))
      .add("restart_median_s", median(comeback))
      .add("restart_max_s", maximum(comeback))
      .add("other_killed_median_s", median(other_killed))
      .add("other_killed_max_s", maximum(other_killed))
      .add("other_ready_median_s", median(other_ready))
      .add("other_ready_max_s", maximum(other_ready))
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
