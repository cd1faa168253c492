// `fivebar replay` beside a live mesh (envd, plannerd, execd as processes on loopback): a replay
// reaches no live service, CLI view or claim, whatever partition it is given. Domain 150.
#include <gtest/gtest.h>

#include <signal.h>

#include <nlohmann/json.hpp>
#include <set>

#include "fivebar/recorder/log_reader.hpp"
#include "mesh_fixture.hpp"
#include "run_logs.hpp"

namespace fivebar::test {
namespace {

/// `fivebar COMMAND --json` in the mesh's domain: its JSON, or null (with a failure) when it fails.
nlohmann::json cli_json(const Mesh& mesh, const std::string& command) {
  const CommandResult result = run_command(mesh.cli(command + " --json"), 60);
  EXPECT_EQ(result.exit_code, 0) << command << ": " << result.out << result.err;
  try {
    return nlohmann::json::parse(result.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << command << ": not JSON: " << result.out << result.err;
    return nullptr;
  }
}

/// What a live user sees of the mesh: the services alive and their states, the robots a monitor
/// shows, envd's obstacle sets, and who answers a plan on which map.
struct LiveView {
  std::set<std::string> services;  ///< "name instance state"
  std::set<std::string> robots;
  nlohmann::json obstacle_sets;
  std::string planner;
  std::uint64_t plan_version = 0;

  bool operator==(const LiveView&) const = default;
};

std::ostream& operator<<(std::ostream& out, const LiveView& view) {
  out << "services:";
  for (const auto& service : view.services) out << " [" << service << "]";
  out << "; robots:";
  for (const auto& robot : view.robots) out << " " << robot;
  return out << "; obstacles " << view.obstacle_sets.dump() << "; plan by " << view.planner
             << " on version " << view.plan_version;
}

/// The live view, the plan asked on the wire with one attempt of 5 s: a claim taken away from the
/// live planner leaves it unanswered.
LiveView look(const Mesh& mesh) {
  LiveView view;
  const nlohmann::json status = cli_json(mesh, "status");
  for (const auto& s : status["services"]) {
    view.services.insert(s["name"].get<std::string>() + " " + s["instance"].get<std::string>() +
                         " " + s["state"].get<std::string>());
  }
  const nlohmann::json monitor = cli_json(mesh, "monitor --once");
  for (const auto& robot : monitor["robots"]) view.robots.insert(robot["robot"]);
  view.obstacle_sets = cli_json(mesh, "obstacles show")["robots"];
  PlanClient client(mesh.participant(), plan_endpoints());
  auto request = plan_request(ik(Vec2(-0.15, 0.225), model::WorkingMode::MinusPlus),
                              Vec2(0.15, 0.225), fivebar_METHOD_STRAIGHT_LINE);
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult call =
      client.call(*request, response,
                  {.attempt_timeout = DDS_SECS(5), .attempts = 1, .match_timeout = DDS_SECS(5)});
  EXPECT_TRUE(call.ok()) << call.message;
  if (call.ok()) {
    view.planner = dds::view(response->planner_id);
    view.plan_version = response->environment_version;
  }
  return view;
}

/// A run log of another mesh, with every topic its services publish: an obstacle-free map of a
/// later version than the live one, a planner whose id claims before the live one, robot rp5ah.
std::filesystem::path record_another_mesh(Mesh& mesh) {
  const auto dir = mesh.dir() / "runs";
  std::filesystem::create_directories(dir);
  // Another mesh: its envd keeps its versions in a state directory of its own.
  auto envd =
      mesh.envd({"--state-dir", (mesh.dir() / "recorded-envd-state").string()}, "recorded-envd");
  auto plannerd = mesh.plannerd({"--instance-id", "a-recorded-planner"}, "recorded-plannerd");
  auto execd = mesh.execd({"--robot", "rp5ah"}, "recorded-execd");
  auto logd = mesh.start("fivebar-logd", {"--dir", dir.string()}, "recorded-logd");
  EXPECT_TRUE(logd->wait_for_log("ready: instance")) << logd->log_text();
  EXPECT_EQ(run_command(mesh.cli("obstacles set " + mesh.obstacle_file() + " --robot dextar"), 60)
                .exit_code,
            0);
  EXPECT_EQ(run_command(mesh.cli("obstacles clear --robot dextar"), 60).exit_code,
            0);  // version 3, no obstacles
  EXPECT_TRUE(plannerd->wait_for_log("robot dextar version 3: planner ready"))
      << plannerd->log_text();
  EXPECT_EQ(run_command(mesh.cli("plan --start=2.68513,3.13156 --goal 150,225 --mm --json"), 60)
                .exit_code,
            0);
  EXPECT_EQ(run_command(mesh.cli("hold"), 60).exit_code, 0);  // a command and its ack
  EXPECT_EQ(run_command(mesh.cli("reset"), 60).exit_code, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // logger status and heartbeats
  EXPECT_EQ(logd->stop(), 0) << logd->log_text();  // the log ends with every service alive
  return the_run_log(dir);
}

TEST(Replay, WithAWildcardPartitionReachesNoLiveService) {
  Mesh mesh(150);
  const std::filesystem::path log = record_another_mesh(mesh);
  ASSERT_FALSE(log.empty());
  {
    const recorder::LogReader recorded(log);
    std::set<std::string> topics;
    for (const auto& topic : recorded.topics()) topics.insert(topic.info.name);
    for (const char* topic :
         {fivebar_topic_names_JOINT_SPACE_MAP, fivebar_topic_names_OBSTACLE_SET,
          fivebar_topic_names_ROBOT_DESCRIPTION, fivebar_topic_names_SERVICE_STATUS,
          fivebar_topic_names_PLAN_RESPONSE, fivebar_topic_names_EXECUTION_ACK,
          fivebar_topic_names_EXECUTION_STATUS, fivebar_topic_names_JOINT_STATE,
          fivebar_topic_names_JOINT_STATE_MONITOR, fivebar_topic_names_OBSTACLE_REPLY,
          fivebar_topic_names_LOGGER_STATUS}) {
      EXPECT_TRUE(topics.contains(topic)) << topic << " not recorded";
    }
  }

  // The live mesh: obstacles set (version 2), a planner whose id sorts after the recorded one.
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--instance-id", "z-live-planner"});
  auto execd = mesh.execd();
  ASSERT_EQ(run_command(mesh.cli("obstacles set " + mesh.obstacle_file() + " --robot dextar"), 60)
                .exit_code,
            0);
  ASSERT_TRUE(plannerd->wait_for_log("robot dextar version 2: planner ready"))
      << plannerd->log_text();
  const LiveView before = look(mesh);
  ASSERT_EQ(before.planner, "z-live-planner") << before;
  ASSERT_EQ(before.plan_version, 2u) << before;
  ASSERT_EQ(before.robots, std::set<std::string>{"dextar"}) << before;
  // plannerd never builds the recorded map (version 3): it would log it.
  const auto recorded_map_unused = [&] {
    return plannerd->log_text().find("version 3") == std::string::npos;
  };

  // Every partition that is empty, a pattern or not a replay partition: refused before publishing.
  const std::string file = log.string();
  for (const std::string partition :
       {"'*'", "'?*'", "''", "'re*'", "'[r]eplay'", "'replay?'", "'\\replay'", "'**'", "default",
        "live", "' '", "replay-", "'replay x'", "Replay", "replayed"}) {
    SCOPED_TRACE(partition);
    const CommandResult refused = run_command(
        mesh.cli("replay " + file + " --rate max --delay 0 --partition " + partition), 60);
    EXPECT_EQ(refused.exit_code, 2) << refused.out << refused.err;
    EXPECT_NE(refused.err.find("--partition"), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("replay publishes only into 'replay' or 'replay-<name>'"),
              std::string::npos)
        << refused.err;
    EXPECT_TRUE(refused.out.empty()) << refused.out;
  }
  EXPECT_EQ(look(mesh), before);
  EXPECT_TRUE(recorded_map_unused());

  // Replay partitions: every topic of the log, looping, while the live mesh is looked at.
  for (const std::string partition : {"replay", "replay-bench_2.a"}) {
    SCOPED_TRACE(partition);
    ServiceProcess replay(FIVEBAR_CLI,
                          {"replay", file, "--loop", "--rate", "4", "--delay", "0", "--partition",
                           partition, "--json", "--domain", std::to_string(mesh.domain())},
                          mesh.dir() / ("replay-" + partition + ".log"));
    // The replay is there, in its partition: the recorded robot.
    const auto replayed = cli_json(mesh, "monitor --once --partition " + partition);
    ASSERT_TRUE(replayed.is_object()) << replay.log_text();
    ASSERT_EQ(replayed["robots"].size(), 1u) << replayed;
    EXPECT_EQ(replayed["robots"][0]["robot"], "rp5ah");
    EXPECT_EQ(look(mesh), before);
    EXPECT_TRUE(replay.running()) << replay.log_text();
    ::kill(replay.pid(), SIGINT);
    EXPECT_TRUE(replay.wait_for_log("\"stopped\":true", std::chrono::seconds(10)))
        << replay.log_text();
    EXPECT_EQ(replay.stop(), 0) << replay.log_text();
  }
  EXPECT_EQ(look(mesh), before);
  EXPECT_TRUE(recorded_map_unused()) << plannerd->log_text();
}

}  // namespace
}  // namespace fivebar::test
