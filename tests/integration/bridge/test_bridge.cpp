// fivebar-bridge as a process, checked with Foxglove's own client and IDL libraries: a node script
// (tests/bridge/check_bridge.mjs, npm packages from tests/bridge/package-lock.json) connects with
// both subprotocol names while execd runs a motion; what it decoded must equal the joint states
// this test takes from DDS itself; its service calls get what the panel gets. Domains 60-62, 74.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "bridge_process.hpp"
#include "fivebar/contract/catalog.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/execution.h"
#include "node_support.hpp"
#include "run_command.hpp"

namespace fivebar::test {
namespace {

using nlohmann::json;

/// check_bridge.mjs against the bridge for `seconds`, then its service calls (SERVICE=JSON), as a
/// process.
std::unique_ptr<ServiceProcess> start_checker(const Mesh& mesh, int port, double seconds,
                                              bool slow_client,
                                              const std::vector<std::string>& calls = {}) {
  std::vector<std::string> args{
      kJsDir + "/check_bridge.mjs", "--url", "ws://127.0.0.1:" + std::to_string(port), "--seconds",
      std::to_string(seconds),      "--out", (mesh.dir() / "decoded.jsonl").string()};
  if (slow_client) args.push_back("--slow");
  for (const std::string& call : calls) args.insert(args.end(), {"--call", call});
  return std::make_unique<ServiceProcess>(kNode, args, mesh.dir() / "checker.log");
}

TEST(BridgeService, FoxgloveClientsDecodeTheJointStatesOfAMotion) {
  skip_without_node();
  BridgedMesh served(60);
  const Mesh& mesh = served.mesh;
  ServiceProcess& bridge = *served.bridge;
  ASSERT_GT(served.port, 0) << bridge.log_text();
  auto checker = start_checker(mesh, served.port, 4.0, false);
  ASSERT_TRUE(checker->wait_for_log("subscribed")) << checker->log_text();
  std::map<std::uint64_t, Stamped> dds_samples;
  std::thread reader([&] { dds_samples = joint_states_for(mesh.participant(), 3.0); });
  const CommandResult motion = run_command(mesh.cli("execute --goal 50,300 --mm --json"), 60);
  reader.join();
  EXPECT_EQ(motion.exit_code, 0) << motion.out << motion.err;
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["faults"].empty()) << summary["faults"].dump();

  // Every topic of the contract and every derived channel advertised, to both clients.
  std::set<std::string> expected;
  for (const dds::TopicEntry& entry : contract::topic_catalog()) expected.emplace(entry.name);
  for (const char* derived :
       {"fivebar/bridge/robot_2d", "fivebar/bridge/tracking_error", "fivebar/bridge/service_health",
        "fivebar/bridge/status", "fivebar/bridge/execution", "fivebar/bridge/environment",
        "fivebar/bridge/joint_map"}) {
    expected.emplace(derived);
  }
  ASSERT_EQ(summary["clients"].size(), 2u);
  for (const json& client : summary["clients"]) {
    std::set<std::string> advertised;
    for (const json& channel : client["advertised"]) advertised.insert(channel["topic"]);
    EXPECT_EQ(advertised, expected) << client["subprotocol"];
    EXPECT_GT(client["joint_states"].get<int>(), 1000) << client["subprotocol"];
    EXPECT_EQ(client["gaps"], 0) << client["subprotocol"];
  }

  // Each decoded sample equals the one DDS delivered here, with the same sequence number.
  std::ifstream decoded(mesh.dir() / "decoded.jsonl");
  std::map<std::string, std::uint64_t> compared;
  bool moved = false;
  for (std::string line; std::getline(decoded, line);) {
    const json message = json::parse(line);
    const std::uint64_t sequence = std::stoull(message["sequence_number"].get<std::string>());
    const auto sample = dds_samples.find(sequence);
    if (sample == dds_samples.end()) continue;  // outside this test's reading window
    ++compared[message["subprotocol"]];
    EXPECT_EQ(std::stoll(message["timestamp"].get<std::string>()), sample->second.source_timestamp)
        << "not stamped with the DDS source timestamp";
    const fivebar_JointState& state = sample->second.state;
    EXPECT_EQ(message["robot_id"], dds::view(state.robot_id));
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(message["position"][k].get<double>(), state.position[k], 1e-12);
      EXPECT_NEAR(message["velocity"][k].get<double>(), state.velocity[k], 1e-12);
      EXPECT_NEAR(message["desired_position"][k].get<double>(), state.desired_position[k], 1e-12);
      moved = moved || std::abs(state.velocity[k]) > 0.1;
    }
  }
  EXPECT_TRUE(moved) << "no motion while the clients were subscribed";
  for (const char* subprotocol : {"foxglove.websocket.v1", "foxglove.sdk.v1"}) {
    EXPECT_GT(compared[subprotocol], 1000u) << subprotocol;
  }

  // The derived channels: the robot drawn where execd's kinematics put it, the bridge's status.
  const json& drawing = summary["robot_2d"];
  ASSERT_TRUE(drawing.is_object()) << summary.dump();
  EXPECT_EQ(drawing["robot_id"], "dextar");
  EXPECT_NEAR(drawing["tool"]["x"].get<double>(), 0.050, 1e-3) << drawing.dump();
  EXPECT_NEAR(drawing["tool"]["y"].get<double>(), 0.300, 1e-3) << drawing.dump();
  EXPECT_EQ(drawing["working_mode"], "-+");
  EXPECT_TRUE(summary["tracking_error"].is_object()) << summary.dump();
  std::set<std::string> services;
  for (const json& s : summary["service_health"]["services"]) services.insert(s["service_name"]);
  for (const char* name : {"fivebar-envd", "fivebar-plannerd", "fivebar-execd", "fivebar-bridge"}) {
    EXPECT_TRUE(services.contains(name)) << name << ": " << summary["service_health"].dump();
  }
  EXPECT_EQ(summary["status"]["clients"].size(), 2u) << summary["status"].dump();
  EXPECT_EQ(bridge.stop(), 0) << bridge.log_text();
}

// A client that never reads fills its own queue and loses its messages (counted in the bridge's
// status); the clients that read still get every joint state.
TEST(BridgeService, ClientThatNeverReadsLosesOnlyItsOwnMessages) {
  skip_without_node();
  Mesh mesh(61);
  auto execd = mesh.execd();
  // Room for 1.5 s of joint states: the clients that read never come near it, the one that does
  // not fills it (and its socket buffers, about 1 MB in all) within a few seconds.
  auto bridge = start_bridge(mesh, {"--client-queue-kb", "256"});
  const int port = logged_port(*bridge);
  ASSERT_GT(port, 0) << bridge->log_text();
  auto checker = start_checker(mesh, port, 8.0, true);
  ASSERT_TRUE(checker->wait_for_log("subscribed")) << checker->log_text();
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["faults"].empty()) << summary["faults"].dump();
  for (const json& client : summary["clients"]) {
    EXPECT_GT(client["joint_states"].get<int>(), 6000) << client["subprotocol"];
    EXPECT_EQ(client["gaps"], 0) << client["subprotocol"];
  }
  const json& status = summary["status"];
  ASSERT_EQ(status["clients"].size(), 3u) << status.dump();
  std::uint64_t readers_dropped = 0;
  std::uint64_t slow_dropped = 0;
  for (const json& client : status["clients"]) {
    (client["id"] == 3 ? slow_dropped : readers_dropped) += client["dropped"].get<std::uint64_t>();
  }
  EXPECT_EQ(readers_dropped, 0u) << status.dump();
  EXPECT_GT(slow_dropped, 0u) << status.dump();
  EXPECT_EQ(status["dropped"], slow_dropped);
  EXPECT_TRUE(bridge->wait_for_log("too slow")) << bridge->log_text();
}

// A Foxglove client's service calls with bad requests (fivebar/plan, fivebar/execute) fail with
// what is wrong in each, and the robot does not move; a good one gets the planner's answer with
// the search it asked for. Before, an unknown search, method or mode got one message for all, and
// a number for a text field nlohmann's type error.
TEST(BridgeService, BadServiceCallsFailSayingWhatIsWrongAndMoveNothing) {
  skip_without_node();
  BridgedMesh served(74);
  ASSERT_GT(served.port, 0) << served.bridge->log_text();
  const std::vector<std::pair<std::string, std::string>> refused{
      {R"(fivebar/plan={"goal":[0.05]})", "goal must be [x, y] in metres"},
      {R"(fivebar/plan={"goal":[0.05,0.3],"method":"fastest"})", "unknown method 'fastest'"},
      {R"(fivebar/plan={"goal":[0.05,0.3],"goal_mode":"+"})", "unknown goal mode '+'"},
      {R"(fivebar/plan={"goal":[0.05,0.3],"search":"fast"})",
       "unknown search 'fast': thorough or quick"},
      {R"(fivebar/plan={"goal":[0.05,0.3],"method":3})", "method must be a string"},
      {R"(fivebar/plan={"goal":[0.05,0.3],"limits":{"max_speed":1}})",
       "limits.max_speed: not max_velocity, max_acceleration, max_jerk or max_torque"},
      {R"(fivebar/execute={"plan_id":"12x"})",
       "plan_id must be the decimal text fivebar/plan answered"},
      {R"(fivebar/execute={"plan_id":"999"})", "no plan 999 here (plan again)"},
  };
  std::vector<std::string> calls;
  for (const auto& [call, message] : refused) calls.push_back(call);
  calls.push_back(R"(fivebar/plan={"goal":[0.05,0.3],"search":"quick"})");
  const fivebar_JointState before = last_joint_state(served.mesh.participant());
  auto checker = start_checker(served.mesh, served.port, 1.0, false, calls);
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["faults"].empty()) << summary["faults"].dump();
  const json& answers = summary["calls"];
  ASSERT_EQ(answers.size(), calls.size()) << summary.dump();
  for (std::size_t i = 0; i < refused.size(); ++i) {
    EXPECT_FALSE(answers[i]["ok"]) << answers[i].dump();
    EXPECT_EQ(answers[i]["message"], refused[i].second) << answers[i].dump();
  }
  const json& planned = answers.back();
  ASSERT_TRUE(planned["ok"]) << planned.dump();
  EXPECT_EQ(planned["response"]["status"], "ok") << planned.dump();
  EXPECT_EQ(planned["response"]["search"], "quick") << planned.dump();
  const fivebar_JointState after = last_joint_state(served.mesh.participant());
  for (int k = 0; k < 2; ++k) EXPECT_EQ(after.position[k], before.position[k]);
  EXPECT_EQ(after.state, fivebar_STATE_IDLE);
}

// The port is taken: the bridge says so and exits with the setup failure status (1).
TEST(BridgeService, PortTakenIsASetupFailure) {
  Mesh mesh(62);
  const int holder = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(holder, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(holder, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(holder, 1), 0);
  socklen_t length = sizeof address;
  ::getsockname(holder, reinterpret_cast<sockaddr*>(&address), &length);
  const std::string port = std::to_string(ntohs(address.sin_port));
  auto bridge = mesh.start("fivebar-bridge", {"--port", port}, "bridge");
  for (int i = 0; i < 200 && bridge->running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(bridge->stop(), 1) << bridge->log_text();
  EXPECT_NE(bridge->log_text().find("cannot listen on 127.0.0.1:" + port), std::string::npos)
      << bridge->log_text();
  ::close(holder);
}

}  // namespace
}  // namespace fivebar::test
