// fivebar-envd and fivebar-plannerd as real processes on loopback (DESIGN.md §7). Domains 190-199,
// 222, 144-145, 147.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <fstream>
#include <functional>
#include <latch>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <thread>

#include "mesh_fixture.hpp"
#include "sanitizers.hpp"

namespace fivebar::test {
namespace {

using model::WorkingMode;

constexpr double kMm = 1e-3;

/// Durable samples of a topic as a late joiner sees them (waits for the first, up to 10 s).
template <class T>
std::vector<dds::Sample<T>> durable_samples(const dds::Participant& participant,
                                            const char* topic_name, std::size_t at_least = 1) {
  dds::Topic<T> topic(participant, topic_name);
  dds::Reader<T> reader(participant, topic, dds::reader_qos(dds::Profile::Durable));
  dds::SampleBuffer<T> buffer(8);
  std::vector<dds::Sample<T>> samples;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (samples.size() < at_least && std::chrono::steady_clock::now() < deadline) {
    if (!reader.wait_for_data(DDS_MSECS(100))) continue;
    while (reader.take(buffer).count > 0) {
      for (std::size_t i = 0; i < buffer.size(); ++i) {
        if (!buffer.valid(i)) continue;
        samples.emplace_back();
        samples.back().swap(buffer[i]);
      }
    }
  }
  return samples;
}

dds::Sample<fivebar_PlanResponse> call(PlanClient& client,
                                       dds::Sample<fivebar_PlanRequest>& request) {
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult result = client.call(*request, response, {.attempt_timeout = DDS_SECS(20)});
  EXPECT_TRUE(result.ok()) << result.message;
  return response;
}

/// Runs body(c) for c = 0 .. count-1, each on a thread of its own, and joins them.
void on_threads(int count, const std::function<void(int)>& body) {
  std::vector<std::thread> threads;
  for (int c = 0; c < count; ++c) threads.emplace_back(body, c);
  for (std::thread& thread : threads) thread.join();
}

struct ThesisMove {
  Vec2 start_tool;
  WorkingMode start_mode;  // free at the start
  Vec2 goal;
};

// Moves 1-3 of DESIGN.md §4; straight lines cannot do move 3 (thesis), the other methods can.
const std::vector<ThesisMove> kMoves{
    {{-20 * kMm, 40 * kMm}, WorkingMode::PlusPlus, {280 * kMm, -70 * kMm}},
    {{-150 * kMm, 225 * kMm}, WorkingMode::MinusMinus, {150 * kMm, 225 * kMm}},
    {{-308 * kMm, -55 * kMm}, WorkingMode::MinusPlus, {308 * kMm, -55 * kMm}},
};

TEST(Services, PlansThesisMovesEndToEnd) {
  Mesh mesh(190);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd();
  PlanClient client(mesh.participant(), plan_endpoints());
  int planned = 0;
  for (std::size_t m = 0; m < kMoves.size(); ++m) {
    const Joints start = ik(kMoves[m].start_tool, kMoves[m].start_mode);
    auto request = plan_request(start, kMoves[m].goal);
    const auto response = call(client, request);
    SCOPED_TRACE("move " + std::to_string(m + 1) + ": " +
                 std::string(dds::view(response->message)));
    EXPECT_EQ(response->environment_version, 1u);
    EXPECT_EQ(dds::view(response->planner_id).empty(), false);
    if (m == 2 && response->status == fivebar_PLAN_NO_PATH) continue;  // straight lines only so far
    expect_valid_plan(*response, start, kMoves[m].goal);
    ++planned;
  }
  EXPECT_GE(planned, 2);
  // Issue 24: per-joint limits on the wire. Move 2 with motor 2 alone held to 5 rad/s (motor 1
  // at the robot's default, 0): motor 2 keeps to its own limit.
  const Joints start = ik(kMoves[1].start_tool, kMoves[1].start_mode);
  auto slow_motor2 = plan_request(start, kMoves[1].goal, fivebar_METHOD_TIME_OPTIMAL);
  slow_motor2->limits.max_velocity[1] = 5.0;  // [rad/s]
  const auto limited = call(client, slow_motor2);
  expect_valid_plan(*limited, start, kMoves[1].goal);
  double peak = 0.0;  // motor 2 [rad/s]
  for (std::uint32_t i = 0; i < limited->points._length; ++i)
    peak = std::max(peak, std::abs(limited->points._buffer[i].velocity[1]));
  EXPECT_LE(peak, 5.0 * (1 + 1e-6));
  EXPECT_GT(peak, 5.0 * 0.9);
  EXPECT_EQ(plannerd->stop(), 0);
  EXPECT_EQ(envd->stop(), 0);
}

TEST(Services, ARequestSentWhilePlannerdSettlesIsAnsweredOnceItIsReady) {
  Mesh mesh(197);
  auto envd = mesh.envd();
  auto plannerd = mesh.start("fivebar-plannerd", {"--settle", "5"}, "plannerd");
  PlanClient client(mesh.participant(), plan_endpoints());
  ASSERT_TRUE(client.wait_for_server(DDS_SECS(20)));
  ASSERT_EQ(plannerd->log_text().find("ready: instance"), std::string::npos)
      << "plannerd was ready already";
  const Joints start = ik({0.0, 0.33}, WorkingMode::MinusPlus);
  auto request = plan_request(start, {0.05, 0.30});
  dds::Sample<fivebar_PlanResponse> response;
  // One attempt: the request waits in plannerd's reader until it is ready, it is not dropped.
  const dds::CallResult result =
      client.call(*request, response, {.attempt_timeout = DDS_SECS(30), .attempts = 1});
  ASSERT_TRUE(result.ok()) << result.message << "\n" << plannerd->log_text();
  EXPECT_NE(plannerd->log_text().find("ready: instance"), std::string::npos);
  expect_valid_plan(*response, start, {0.05, 0.30});
}

TEST(Services, EightConcurrentClientsGetTheirOwnAnswers) {
  Mesh mesh(191);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--workers", "2", "--queue", "64"});
  constexpr int kClients = 8;
  constexpr int kRequests = 50;
  const Joints start = ik({0.0, 0.33}, WorkingMode::MinusPlus);
  std::atomic<int> valid{0};
  on_threads(kClients, [&](int c) {
    PlanClient client(mesh.participant(), plan_endpoints(), "client-" + std::to_string(c));
    for (int k = 0; k < kRequests; ++k) {
      // A goal of its own per request: a crossed answer would reach another goal.
      const Vec2 goal{-0.06 + 0.12 * k / (kRequests - 1), 0.30 + 0.008 * c};
      auto request = plan_request(start, goal, fivebar_METHOD_STRAIGHT_LINE);
      const auto response = call(client, request);
      EXPECT_EQ(dds::view(response->client_id), client.client_id());
      EXPECT_EQ(response->request_id, request->request_id);
      expect_valid_plan(*response, start, goal);
      if (!::testing::Test::HasFailure()) ++valid;
    }
  });
  EXPECT_EQ(valid.load(), kClients * kRequests);
}

/// Resident memory of a process [bytes] (VmRSS in /proc/PID/status), 0 if unreadable.
std::size_t resident_bytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      std::size_t kib = 0;
      status >> kib;
      return kib * 1024;
    }
  }
  return 0;
}

/// Thesis move 2, straight, to one of 50 goals 0.1 mm apart (k), 1 ms samples: 16 KB replies.
dds::Sample<fivebar_PlanRequest> move2_request(const Joints& start, int k) {
  auto request =
      plan_request(start, {0.150, 0.225 - 0.0001 * (k % 50)}, fivebar_METHOD_STRAIGHT_LINE);
  request->sample_period = 1e-3;
  return request;
}

// Calls back to back, as a script planning many moves makes them: every reply (16 KB, an instance
// of its own) must be freed once its reader has it. With keep-last writers, Cyclone 0.10 asked for
// acknowledgements only after 80 ms without a write, and plannerd kept every reply of the stream.
TEST(Services, AStreamOfPlansLeavesNoRepliesBehindInPlannerd) {
  Mesh mesh(198);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--workers", "2"});
  const Joints start = ik({-0.150, 0.225}, WorkingMode::MinusMinus);
  constexpr int kClients = 2;
  constexpr int kWarmUp = 30;     // per client: allocator arenas and caches settle
  constexpr int kMeasured = 500;  // per client: 1000 replies of 16 KB, 16 MB, after warm-up
  std::latch warmed_up(kClients + 1);
  std::latch measured_start(kClients + 1);
  std::atomic<int> valid{0};
  std::atomic<std::size_t> reply_bytes{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      PlanClient client(mesh.participant(), plan_endpoints(), "stream-" + std::to_string(c));
      const auto plan = [&](int k) {
        auto request = move2_request(start, k);
        const auto response = call(client, request);
        if (response->status == fivebar_PLAN_OK) ++valid;
        reply_bytes += 72 * response->points._length;
      };
      for (int k = 0; k < kWarmUp; ++k) plan(k);
      warmed_up.arrive_and_wait();
      measured_start.arrive_and_wait();
      for (int k = 0; k < kMeasured; ++k) plan(k);
    });
  }
  warmed_up.arrive_and_wait();
  const std::size_t before = resident_bytes(plannerd->pid());
  reply_bytes = 0;
  measured_start.arrive_and_wait();
  for (std::thread& thread : threads) thread.join();
  const std::size_t after = resident_bytes(plannerd->pid());
  ASSERT_GT(before, 0u);
  EXPECT_EQ(valid.load(), kClients * (kWarmUp + kMeasured));
  const double growth = static_cast<double>(after) - static_cast<double>(before);
  SCOPED_TRACE("plannerd resident " + std::to_string(before >> 10) + " KiB -> " +
               std::to_string(after >> 10) + " KiB over " +
               std::to_string(reply_bytes.load() >> 10) + " KiB of replies");
  EXPECT_GT(reply_bytes.load(), 12u << 20);
  // Kept replies would add their 16 MB (measured: 18 MB). The writer may hold 4 MB before it asks
  // for acknowledgements (deploy/cyclonedds/loopback.xml); measured: 4.4 to 6.7 MB with the
  // allocator's.
  EXPECT_LT(growth, 0.6 * static_cast<double>(reply_bytes.load()));
}

// A client killed while it waits leaves its reply reader matched until its lease ends (Cyclone's
// default: 10 s) and acknowledging nothing: the keep-all reply writer must go on answering the
// others at once (deploy/cyclonedds/loopback.xml gives it 8 MB before a write would block; with
// Cyclone's default of 30 kB growing in steps, some replies were lost to writes that timed out).
TEST(Services, AClientKilledWhileWaitingDoesNotHoldUpTheOthers) {
  Mesh mesh(199);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--workers", "2"});
  dds::Topic<fivebar_PlanResponse> replies(mesh.participant(), fivebar_topic_names_PLAN_RESPONSE);
  const dds::Writer<fivebar_PlanResponse> watcher(mesh.participant(), replies,
                                                  dds::writer_qos(dds::Profile::Command));
  // Its request names a planner that does not exist: it waits for a reply that never comes.
  const Joints start = ik({-0.150, 0.225}, WorkingMode::MinusMinus);
  const std::string joints = std::to_string(start[0]) + "," + std::to_string(start[1]);
  const auto waiting = mesh.start(
      "fivebar", {"plan", "--start", joints, "--goal", "0.15,0.225", "--planner", "nobody"},
      "waiting_client");
  ASSERT_TRUE(watcher.wait_for_readers(1, DDS_SECS(10))) << waiting->log_text();
  waiting->kill();
  constexpr int kClients = 2;
  // Per client: 300 replies of 16 KB in all, 4.7 MB the killed reader never acknowledges.
  constexpr int kPlans = 150;
  std::atomic<int> answered_first_time{0};
  on_threads(kClients, [&](int c) {
    PlanClient client(mesh.participant(), plan_endpoints(), "survivor-" + std::to_string(c));
    for (int k = 0; k < kPlans; ++k) {
      auto request = move2_request(start, k);
      dds::Sample<fivebar_PlanResponse> response;
      // A reply lost to a blocked write would come on the second attempt only.
      const dds::CallResult result =
          client.call(*request, response, {.attempt_timeout = DDS_SECS(5)});
      if (result.ok() && result.attempts == 1 && response->status == fivebar_PLAN_OK)
        ++answered_first_time;
    }
  });
  EXPECT_EQ(answered_first_time.load(), kClients * kPlans) << plannerd->log_text();
}

// Issue 18: max_velocity = max_acceleration = 1e-4 and the straight line gave a reply of 8,285,946
// points (8286 s), 583 MB more in plannerd; at 1e-3, 829,496 points a reply. Both are refused
// before they are planned, and plannerd neither grows nor stops answering.
TEST(Services, APlanOfEightMillionPointsIsRefusedBeforeItIsPlanned) {
  Mesh mesh(147);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd();
  PlanClient client(mesh.participant(), plan_endpoints());
  const Joints start = ik({-0.150, 0.225}, WorkingMode::MinusMinus);
  const Vec2 goal{0.150, 0.225};
  auto warm_up = plan_request(start, goal, fivebar_METHOD_STRAIGHT_LINE);
  expect_valid_plan(*call(client, warm_up), start, goal);
  const std::size_t before = resident_bytes(plannerd->pid());
  for (const double limit : {1e-4, 1e-3}) {
    SCOPED_TRACE("limits " + std::to_string(limit));
    auto request = plan_request(start, goal, fivebar_METHOD_STRAIGHT_LINE);
    for (int j = 0; j < 2; ++j)
      request->limits.max_velocity[j] = request->limits.max_acceleration[j] = limit;
    const auto response = call(client, request);
    EXPECT_EQ(response->status, fivebar_PLAN_INVALID_REQUEST) << dds::view(response->message);
    const std::string_view message = dds::view(response->message);
    EXPECT_NE(message.find("with these limits the motion lasts at least"), std::string_view::npos)
        << message;
    EXPECT_NE(message.find("above the cap of 120 s (MAX_PLAN_DURATION)"), std::string_view::npos)
        << message;
    EXPECT_EQ(response->points._length, 0u);
  }
  // A reply of 8 M points is 600 MB: a generous bound that a kept reply would break.
  EXPECT_LT(resident_bytes(plannerd->pid()), before + (32u << 20));
  auto again = plan_request(start, goal, fivebar_METHOD_STRAIGHT_LINE);
  expect_valid_plan(*call(client, again), start, goal);
  EXPECT_TRUE(plannerd->running());
}

// Issue 18: 100,000 obstacles cost the CLI 468 MB and 4 s before the rejection. The file is
// rejected while it is read (the CLI's peak memory stays small), before anything is sent.
TEST(Services, AnObstacleFileOfAHundredThousandObstaclesIsRejectedWhileReading) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("fivebar_obstacles_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream file(path);
    file << "tool_radius: 0.01\nobstacles:\n";
    for (int i = 0; i < 100'000; ++i)
      file << "  - {name: p" << i << ", circle: {centre: [0.0, 0.3], radius: 0.001}}\n";
  }
  const CommandResult refused = run_command(std::string(FIVEBAR_CLI) + " obstacles set " +
                                            path.string() + " --domain 147 --wait 1");
  std::filesystem::remove(path);
  EXPECT_EQ(refused.exit_code, 2) << refused.out << refused.err;
  EXPECT_NE(refused.err.find(":259: obstacles[256]: at least 257 obstacles: above the cap of 256 "
                             "obstacles (MAX_OBSTACLES)"),
            std::string::npos)
      << refused.err;
  rusage children{};
  ASSERT_EQ(::getrusage(RUSAGE_CHILDREN, &children), 0);
  EXPECT_LT(children.ru_maxrss, 100 * 1024 + kExtraResidentKiB)  // 468 MB before
      << "peak resident KiB of the CLI";
}

TEST(Services, LateJoinerGetsTheMapAndARestartedEnvdItsCache) {
  Mesh mesh(192);
  const std::string cache = (mesh.dir() / "cache").string();
  std::string first_hash;
  {
    auto envd = mesh.envd({"--cache-dir", cache}, "envd-first");
    const auto maps = durable_samples<fivebar_JointSpaceMap>(mesh.participant(),
                                                             fivebar_topic_names_JOINT_SPACE_MAP);
    ASSERT_EQ(maps.size(), 1u);
    EXPECT_GT(maps[0]->compute_time, 0.0);
    EXPECT_EQ(maps[0]->size[0], 360u);
    EXPECT_EQ(maps[0]->states._length, 360u * 360u);
    EXPECT_GT(maps[0]->boxes._length, 0u);
    first_hash = std::string(dds::view(maps[0]->content_hash));
    // A planner that starts after envd published gets the map at once and plans on it.
    auto plannerd = mesh.plannerd();
    PlanClient client(mesh.participant(), plan_endpoints());
    const Joints start = ik({0.0, 0.33}, WorkingMode::MinusPlus);
    auto request = plan_request(start, {0.05, 0.30});
    expect_valid_plan(*call(client, request), start, {0.05, 0.30});
  }
  ASSERT_TRUE(std::filesystem::exists(std::filesystem::path(cache) / (first_hash + ".fbmap")));
  {
    auto envd = mesh.envd({"--cache-dir", cache}, "envd-second");
    EXPECT_NE(envd->log_text().find("from the disk cache"), std::string::npos) << envd->log_text();
    const auto maps = durable_samples<fivebar_JointSpaceMap>(mesh.participant(),
                                                             fivebar_topic_names_JOINT_SPACE_MAP);
    ASSERT_EQ(maps.size(), 1u);
    EXPECT_EQ(maps[0]->compute_time, 0.0);
    EXPECT_EQ(dds::view(maps[0]->content_hash), first_hash);
  }
  {  // a corrupt cache file is ignored with a warning and the map computed again
    std::fstream file(std::filesystem::path(cache) / (first_hash + ".fbmap"),
                      std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    file.put('\x7f');
  }
  auto envd = mesh.envd({"--cache-dir", cache}, "envd-third");
  EXPECT_NE(envd->log_text().find("ignored: checksum mismatch"), std::string::npos)
      << envd->log_text();
  const auto maps = durable_samples<fivebar_JointSpaceMap>(mesh.participant(),
                                                           fivebar_topic_names_JOINT_SPACE_MAP);
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_GT(maps[0]->compute_time, 0.0);
}

TEST(Services, TwoPlannersAnswerEachRequestExactlyOnce) {
  Mesh mesh(193);
  auto envd = mesh.envd();
  auto first = mesh.plannerd({"--instance-id", "planner-a"}, "planner-a");
  auto second = mesh.plannerd({"--instance-id", "planner-b"}, "planner-b");
  // Every response on the topic, whoever it is for.
  dds::Topic<fivebar_PlanResponse> topic(mesh.participant(), fivebar_topic_names_PLAN_RESPONSE);
  dds::Reader<fivebar_PlanResponse> spy(mesh.participant(), topic,
                                        dds::reader_qos(dds::Profile::Command));
  PlanClient client(mesh.participant(), plan_endpoints());
  ASSERT_TRUE(client.wait_for_server(DDS_SECS(10)));
  const auto matched = [&] { return spy.match_counts().current >= 2; };
  for (int i = 0; i < 500 && !matched(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(matched());

  const Joints start = ik({0.0, 0.33}, WorkingMode::MinusPlus);
  std::map<std::uint64_t, std::string> expected;  // request id -> planner that must answer
  const auto send = [&](const std::string& target, int k) {
    auto request = plan_request(start, {-0.05 + 0.01 * k, 0.30}, fivebar_METHOD_STRAIGHT_LINE);
    ASSERT_TRUE(dds::set_string(request->planner_id, target));
    const auto response = call(client, request);
    EXPECT_EQ(response->status, fivebar_PLAN_OK) << dds::view(response->message);
    expected[request->request_id] = target.empty() ? "planner-a" : target;
    EXPECT_EQ(dds::view(response->planner_id), expected[request->request_id]);
  };
  for (int k = 0; k < 10; ++k) send("", k);          // the lowest live instance id claims them
  for (int k = 0; k < 5; ++k) send("planner-b", k);  // targeted
  first->kill();                                     // failover once its lease expires
  auto request = plan_request(start, {0.055, 0.30}, fivebar_METHOD_STRAIGHT_LINE);
  dds::Sample<fivebar_PlanResponse> response;
  ASSERT_TRUE(
      client.call(*request, response, {.attempt_timeout = DDS_SECS(2), .attempts = 5}).ok());
  EXPECT_EQ(dds::view(response->planner_id), "planner-b");
  expected[request->request_id] = "planner-b";

  std::this_thread::sleep_for(
      std::chrono::milliseconds(500));  // any late duplicate would be in by now
  std::map<std::uint64_t, int> answers;
  dds::SampleBuffer<fivebar_PlanResponse> buffer(16);
  while (spy.take(buffer).count > 0) {
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      if (!buffer.valid(i)) continue;
      ++answers[buffer[i].request_id];
      EXPECT_EQ(dds::view(buffer[i].planner_id), expected[buffer[i].request_id]);
    }
  }
  EXPECT_EQ(answers.size(), expected.size());
  for (const auto& [id, count] : answers) EXPECT_EQ(count, 1) << "request " << id;
}

/// A plan call during which `planner` dies: frozen, it has the request and never answers, then it
/// is killed (kill -9) and `replace` runs. Returns the call's result.
dds::CallResult call_across_a_planner_loss(Mesh& mesh, ServiceProcess& planner,
                                           const std::function<void()>& replace,
                                           dds::Sample<fivebar_PlanResponse>& response) {
  SentSpy<fivebar_PlanRequest> sent(mesh.participant(), fivebar_topic_names_PLAN_REQUEST);
  PlanClient client(mesh.participant(), plan_endpoints());
  EXPECT_TRUE(client.wait_for_server(DDS_SECS(10)));
  auto request = plan_request(ik({0.0, 0.33}, WorkingMode::MinusPlus), {0.05, 0.30},
                              fivebar_METHOD_STRAIGHT_LINE);
  freeze(planner);
  dds::CallResult result;
  std::thread calling([&] {
    result = client.call(*request, response, {.attempt_timeout = DDS_SECS(15), .attempts = 2});
  });
  EXPECT_TRUE(sent.wait_for_one());
  planner.kill();  // kill -9 in the middle of the call
  replace();
  calling.join();
  EXPECT_EQ(response->request_id, request->request_id);
  return result;
}

// A client waiting on a plan when its planner died recovered only after its attempt timeout (15 s
// in the CLI) although the restarted planner served within about a second (issue 18): the client
// resends the same request id once the planners change.
TEST(Services, ACallWhosePlannerIsKilledIsAnsweredByItsRestartBeforeTheAttemptTimeout) {
  Mesh mesh(144);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--settle", "0.2"});
  std::unique_ptr<ServiceProcess> restarted;
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult result = call_across_a_planner_loss(
      mesh, *plannerd,
      [&] {
        restarted = mesh.plannerd({"--settle", "0.2"}, "plannerd_restarted");
      },
      response);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.attempts, 1) << "answered after the 15 s attempt timeout";
  EXPECT_GE(result.resends, 1);
  EXPECT_EQ(response->status, fivebar_PLAN_OK) << dds::view(response->message);
  EXPECT_NE(restarted->log_text().find(std::string(dds::view(response->planner_id))),
            std::string::npos)
      << "answered by the restarted planner";
  EXPECT_EQ(restarted->stop(), 0);
}

TEST(Services, ACallWhosePlannerIsKilledIsAnsweredByTheOtherPlannerBeforeTheAttemptTimeout) {
  Mesh mesh(145);
  auto envd = mesh.envd();
  auto first =
      mesh.plannerd({"--instance-id", "planner-a"}, "planner-a");  // claims untargeted requests
  auto second = mesh.plannerd({"--instance-id", "planner-b"}, "planner-b");
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult result = call_across_a_planner_loss(
      mesh, *first, [] {}, response);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.attempts, 1) << "answered after the 15 s attempt timeout";
  EXPECT_GE(result.resends, 1);
  EXPECT_EQ(response->status, fivebar_PLAN_OK) << dds::view(response->message);
  EXPECT_EQ(dds::view(response->planner_id), "planner-b");
  EXPECT_EQ(second->stop(), 0);
}

TEST(Services, AFloodGetsPlanBusyForSomeTheRestSucceedAndThePlannerStillServes) {
  Mesh mesh(222);
  auto envd = mesh.envd();
  // One worker and one queue slot: of requests that arrive while a plan runs, one waits, the rest
  // are busy.
  auto plannerd = mesh.plannerd({"--workers", "1", "--queue", "1"});
  constexpr int kClients = 8;
  std::vector<std::unique_ptr<PlanClient>> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.push_back(std::make_unique<PlanClient>(mesh.participant(), plan_endpoints(),
                                                   "flood-" + std::to_string(c)));
    ASSERT_TRUE(clients.back()->wait_for_server(DDS_SECS(10)));
  }
  // Thesis move 2 by random splines: long enough (tenths of a second) for the others to arrive.
  const Joints start = ik({-150 * kMm, 225 * kMm}, WorkingMode::MinusMinus);
  const Vec2 goal{150 * kMm, 225 * kMm};
  int busy = 0;
  int planned = 0;
  // Rounds until some request was busy (the first round is all but certain to have some).
  for (int round = 0; round < 3 && busy == 0; ++round) {
    std::vector<dds::Sample<fivebar_PlanResponse>> responses(kClients);
    std::vector<std::uint64_t> ids(kClients);
    std::latch go(kClients);
    on_threads(kClients, [&](int c) {
      auto request = plan_request(start, goal, fivebar_METHOD_RANDOM_SPLINES);
      go.arrive_and_wait();
      responses[c] = call(*clients[c], request);
      ids[c] = request->request_id;
    });
    int planned_now = 0;
    for (int c = 0; c < kClients; ++c) {
      const fivebar_PlanResponse& response = *responses[c];
      ASSERT_EQ(response.request_id, ids[c]) << "every client gets the answer to its own request";
      if (response.status == fivebar_PLAN_BUSY) {
        ++busy;
        EXPECT_NE(dds::view(response.message).find("is busy"), std::string_view::npos)
            << dds::view(response.message);
        EXPECT_FALSE(dds::view(response.planner_id).empty());
        EXPECT_EQ(response.points._length, 0u);
      } else {
        expect_valid_plan(response, start, goal);
        ++planned_now;
      }
    }
    EXPECT_GE(planned_now, 1) << "the request that found the worker free is planned";
    planned += planned_now;
  }
  EXPECT_GT(busy, 0);
  EXPECT_GT(planned, 0);
  RecordProperty("busy", busy);
  RecordProperty("planned", planned);
  // Afterwards every client is served again (a busy request is retried with a new id).
  for (auto& client : clients) {
    auto request = plan_request(start, goal, fivebar_METHOD_STRAIGHT_LINE);
    const auto response = call(*client, request);
    expect_valid_plan(*response, start, goal);
  }
  EXPECT_TRUE(plannerd->running());
  EXPECT_EQ(plannerd->stop(), 0);
}

struct BadRequest {
  std::string name;
  std::function<void(fivebar_PlanRequest&)> spoil;
  fivebar_PlanStatus status;
  std::string message;  // part of the message that says what is wrong
};

TEST(Services, EveryBadRequestGetsItsStatusAndThePlannerStillServes) {
  Mesh mesh(194);
  auto envd = mesh.envd();
  // The test's obstacles (a post at (0, 0.3) m among them).
  const auto set = run_command(mesh.cli("obstacles set " + mesh.obstacle_file()));
  ASSERT_EQ(set.exit_code, 0) << set.out << set.err;
  auto plannerd = mesh.plannerd({"--max-timeout", "60"});
  ASSERT_TRUE(plannerd->wait_for_log("robot dextar version 2: planner ready"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadRequest> cases{
      {"nan start", [&](auto& r) { r.start_position[0] = nan; }, fivebar_PLAN_INVALID_REQUEST,
       "start_position is not finite"},
      {"inf goal", [&](auto& r) { r.goal.y = inf; }, fivebar_PLAN_INVALID_REQUEST,
       "goal is not finite"},
      {"start off range", [&](auto& r) { r.start_position[1] = 20.0; },
       fivebar_PLAN_INVALID_REQUEST, "outside the multi-turn range"},
      {"unknown robot", [&](auto& r) { ASSERT_TRUE(dds::set_string(r.robot_id, "scara")); },
       fivebar_PLAN_INVALID_REQUEST, "unknown robot 'scara'"},
      {"unknown version", [&](auto& r) { r.environment_version = 7; }, fivebar_PLAN_INVALID_REQUEST,
       "environment_version 7 of robot dextar is unknown"},
      {"out of reach",
       [&](auto& r) {
         r.goal = {0.0, 0.5};
       },
       fivebar_PLAN_UNREACHABLE, "out of reach"},
      {"in an obstacle",
       [&](auto& r) {
         r.goal = {0.0, 0.3};
       },
       fivebar_PLAN_UNREACHABLE, "inside obstacle 'post'"},
      {"blocked start",
       [&](auto& r) {
         r.start_position[0] = 0.0;
         r.start_position[1] = std::numbers::pi;
       },
       fivebar_PLAN_INVALID_REQUEST, "is not a valid configuration"},
      {"negative limit", [&](auto& r) { r.limits.max_velocity[1] = -1.0; },
       fivebar_PLAN_INVALID_REQUEST, "limits.max_velocity of motor 2 is negative"},
      {"limit above the robot's",
       [&](auto& r) { r.limits.max_torque[0] = r.limits.max_torque[1] = 100.0; },
       fivebar_PLAN_INVALID_REQUEST, "limits.max_torque 100 N m is above the robot's limit 22"},
      {"nan limit", [&](auto& r) { r.limits.max_jerk[0] = nan; }, fivebar_PLAN_INVALID_REQUEST,
       "limits.max_jerk of motor 1 is not finite"},
      {"path too long", [&](auto& r) { dds::resize(r.cartesian_path, 10001); },
       fivebar_PLAN_INVALID_REQUEST, "cartesian_path has 10001 points, at most 10000"},
      {"nan path point",
       [&](auto& r) {
         dds::resize(r.cartesian_path, 2);
         r.cartesian_path._buffer[1].x = nan;
       },
       fivebar_PLAN_INVALID_REQUEST, "cartesian_path point 1 is not finite"},
      {"bad period", [&](auto& r) { r.sample_period = 1.0; }, fivebar_PLAN_INVALID_REQUEST,
       "sample_period 1 s is outside"},
      {"negative timeout", [&](auto& r) { r.timeout = -1.0; }, fivebar_PLAN_INVALID_REQUEST,
       "timeout -1 s"},
      {"timeout too long", [&](auto& r) { r.timeout = 1e6; }, fivebar_PLAN_INVALID_REQUEST,
       "above the planner's maximum"},
      {"from current, no executor", [&](auto& r) { r.start_from_current = true; },
       fivebar_PLAN_INVALID_REQUEST, "no live joint state of robot dextar"},
  };
  PlanClient client(mesh.participant(), plan_endpoints());
  // Clear of those obstacles: start, goal and the motion between them.
  const Joints start = ik({-0.06, 0.30}, WorkingMode::MinusPlus);
  const Vec2 goal{-0.06, 0.37};
  for (const BadRequest& bad : cases) {
    SCOPED_TRACE(bad.name);
    auto request = plan_request(start, goal);
    bad.spoil(*request);
    const auto response = call(client, request);
    EXPECT_EQ(response->status, bad.status) << dds::view(response->message);
    EXPECT_NE(dds::view(response->message).find(bad.message), std::string_view::npos)
        << dds::view(response->message);
    EXPECT_EQ(response->points._length, 0u);
  }
  auto good = plan_request(start, goal);
  const auto first = call(client, good);
  expect_valid_plan(*first, start, goal);
  // A repeated (client_id, request_id) is answered from the cache, not planned again.
  dds::Sample<fivebar_PlanResponse> again;
  ASSERT_TRUE(client.call(*good, again).ok());
  EXPECT_EQ(again->planning_time, first->planning_time);
  EXPECT_EQ(again->points._length, first->points._length);
  EXPECT_TRUE(plannerd->running());
}

TEST(Services, BadObstacleSetIsRejectedAndTheOldOneStays) {
  Mesh mesh(195);
  auto envd = mesh.envd();
  dds::Client<fivebar_ObstacleCommand, fivebar_ObstacleReply> client(
      mesh.participant(),
      {fivebar_topic_names_OBSTACLE_COMMAND, fivebar_topic_names_OBSTACLE_REPLY, {}});
  const auto send = [&](const std::function<void(fivebar_ObstacleCommand&)>& fill) {
    dds::Sample<fivebar_ObstacleCommand> command;
    fill(*command);
    dds::Sample<fivebar_ObstacleReply> reply;
    EXPECT_TRUE(client.call(*command, reply).ok());
    return reply;
  };
  const auto good = send([](fivebar_ObstacleCommand& c) {
    c.action = fivebar_OBSTACLES_REPLACE;
    dds::resize(c.obstacles, 1);
    ASSERT_TRUE(dds::set_string(c.obstacles._buffer[0].name, "post"));
    c.obstacles._buffer[0].shape = fivebar_SHAPE_CIRCLE;
    c.obstacles._buffer[0].center = {0.0, 0.3};
    c.obstacles._buffer[0].radius = 0.02;
  });
  ASSERT_TRUE(good->accepted) << dds::view(good->reason);
  EXPECT_EQ(good->environment_version, 2u);
  const auto bad = send([](fivebar_ObstacleCommand& c) {
    c.action = fivebar_OBSTACLES_REPLACE;
    dds::resize(c.obstacles, 1);
    ASSERT_TRUE(dds::set_string(c.obstacles._buffer[0].name, "hole"));
    c.obstacles._buffer[0].shape = fivebar_SHAPE_CIRCLE;
    c.obstacles._buffer[0].radius = -0.01;
  });
  EXPECT_FALSE(bad->accepted);
  EXPECT_NE(dds::view(bad->reason).find("hole"), std::string_view::npos) << dds::view(bad->reason);
  EXPECT_EQ(bad->environment_version, 2u);
  const auto unknown = send([](fivebar_ObstacleCommand& c) {
    ASSERT_TRUE(dds::set_string(c.robot_id, "scara"));
    c.action = fivebar_OBSTACLES_CLEAR;
  });
  EXPECT_FALSE(unknown->accepted);
  EXPECT_NE(dds::view(unknown->reason).find("unknown robot 'scara'"), std::string_view::npos);

  // envd publishes the accepted set after its reply: a reader may see version 1 first, then 2.
  std::vector<dds::Sample<fivebar_ObstacleSet>> sets;
  for (int attempt = 0; attempt < 100 && (sets.empty() || sets.back()->environment_version < 2);
       ++attempt) {
    sets =
        durable_samples<fivebar_ObstacleSet>(mesh.participant(), fivebar_topic_names_OBSTACLE_SET);
  }
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0]->environment_version, 2u);
  ASSERT_EQ(sets[0]->obstacles._length, 1u);
  EXPECT_EQ(dds::view(sets[0]->obstacles._buffer[0].name), "post");
}

TEST(Services, CliPlansSetsObstaclesAndListsServices) {
  Mesh mesh(196);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--instance-id", "cli-planner"});

  auto result = run_command(mesh.cli("status --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::set<std::string> names;
  const auto status = nlohmann::json::parse(result.out);
  for (const auto& service : status["services"]) {
    names.insert(service["name"].get<std::string>());
    EXPECT_EQ(service["state"], "READY");
    EXPECT_EQ(service["version"], "0.1.0");
  }
  EXPECT_EQ(names, (std::set<std::string>{"fivebar-envd", "fivebar-plannerd"}))
      << result.out << result.err;

  const Joints start = ik({-150 * kMm, 225 * kMm}, WorkingMode::MinusMinus);
  result = run_command(mesh.cli("plan --goal 150,225 --mm --method straight --json --start=" +
                                std::to_string(start[0]) + "," + std::to_string(start[1])));
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto plan = nlohmann::json::parse(result.out);
  EXPECT_EQ(plan["status"], "ok");
  EXPECT_EQ(plan["method"], "straight");
  ASSERT_GT(plan["points"].size(), 2u);
  EXPECT_NEAR(plan["points"].back()["t"].get<double>(), plan["duration"].get<double>(), 1e-12);
  EXPECT_EQ(plan["points"][0]["qd"], nlohmann::json({0.0, 0.0}));

  result = run_command(mesh.cli("plan --goal 0,500 --mm --json --start=0,1"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(result.out)["status"], "unreachable");
  // Without fivebar-execd there is no current position to start from.
  result = run_command(mesh.cli("plan --goal 0,0.2 --from-current --wait 1"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("no joint state from fivebar-execd"), std::string::npos) << result.err;

  result = run_command(mesh.cli("obstacles set " + mesh.obstacle_file() + " --json"));
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_EQ(nlohmann::json::parse(result.out)["environment_version"], 2);
  result = run_command(mesh.cli("obstacles show --robot dextar --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto shown = nlohmann::json::parse(result.out)["robots"][0];
  EXPECT_EQ(shown["environment_version"], 2);
  EXPECT_EQ(shown["obstacles"].size(), 3u);
  ASSERT_TRUE(plannerd->wait_for_log("robot dextar version 2: planner ready"));
  result = run_command(mesh.cli("plan --goal 0,300 --mm --json --start=0,1"));
  EXPECT_EQ(nlohmann::json::parse(result.out)["status"], "unreachable");
  EXPECT_NE(result.out.find("inside obstacle 'post'"), std::string::npos) << result.out;
  result = run_command(mesh.cli("obstacles clear"));
  EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("environment version 3"), std::string::npos) << result.out;
}

TEST(Services, PlannerdRefusesBadFlagsBeforeJoiningTheDomain) {
  for (const char* bad :
       {"--workers 0", "--queue 0", "--idle-spin-us -1", "--idle-spin-us 20000", "--workers two"}) {
    const CommandResult refused = run_command(kBin + "/fivebar-plannerd --domain 226 " + bad, 30);
    EXPECT_EQ(refused.exit_code, 2) << bad << ": " << refused.err;
    const std::string flag = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(refused.err.find(flag), std::string::npos) << bad << ": " << refused.err;
    EXPECT_EQ(refused.err.find("on domain"), std::string::npos)
        << bad << ": joined the domain: " << refused.err;
  }
}

}  // namespace
}  // namespace fivebar::test
