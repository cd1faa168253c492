// fivebar-envd restarts (issue 18, item 1): the obstacle set and its version survive, versions are
// never given twice, and a planner never trades its map for an older one; with envd gone the
// planners plan on and say so (issue 20); the same request after an obstacle change is planned on
// the new map (issue 24). Domains 100-103, 91 and 73.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "fivebar/workspace/obstacles.hpp"
#include "mesh_fixture.hpp"

namespace fivebar::test {
namespace {

const std::string kWall = FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml";
const Joints kStart{2.5633, 2.7034};  // left of the wall
const Vec2 kGoal{0.18, 0.30};         // right of it

/// The plan from kStart to kGoal, with the version of the map it was planned on.
dds::Sample<fivebar_PlanResponse> plan_past_the_wall(Mesh& mesh) {
  PlanClient client(mesh.participant(), plan_endpoints());
  auto request = plan_request(kStart, kGoal);
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult result = client.call(*request, response, {.attempt_timeout = DDS_SECS(20)});
  EXPECT_TRUE(result.ok()) << result.message;
  expect_valid_plan(*response, kStart, kGoal);
  return response;
}

/// Every sample's tool point clears the move-4 obstacles (exact check at each sample).
void expect_clear_of_the_wall(const fivebar_PlanResponse& response) {
  const workspace::ObstacleField field(workspace::load_obstacles(kWall));
  const kinematics::FiveBar five_bar(model::dextar());
  for (std::uint32_t i = 0; i < response.points._length; ++i) {
    const auto& point = response.points._buffer[i];
    const auto tool = five_bar.direct({point.position[0], point.position[1]});
    ASSERT_TRUE(tool.has_value()) << i;
    ASSERT_FALSE(field.tool_hit(*tool).has_value())
        << "sample " << i << " at t = " << point.time_from_start;
  }
}

nlohmann::json cli_json(const Mesh& mesh, const std::string& args) {
  const CommandResult result = run_command(mesh.cli(args + " --json"));
  EXPECT_EQ(result.exit_code, 0) << args << ": " << result.out << result.err;
  return result.exit_code == 0 ? nlohmann::json::parse(result.out) : nlohmann::json{};
}

/// envd and plannerd of the mesh, with the wall set as version 2 and planned on.
struct WallAtVersionTwo {
  explicit WallAtVersionTwo(Mesh& mesh) : envd(mesh.envd()), plannerd(mesh.plannerd()) {
    EXPECT_EQ(cli_json(mesh, "obstacles set " + kWall)["environment_version"], 2);
    EXPECT_TRUE(plannerd->wait_for_log("robot dextar version 2: planner ready"));
  }
  std::unique_ptr<ServiceProcess> envd;
  std::unique_ptr<ServiceProcess> plannerd;
};

TEST(EnvironmentRestart, AnEnvdRestartForgetsNoObstacleAndGivesNoVersionTwice) {
  Mesh mesh(100);
  auto [envd, plannerd] = WallAtVersionTwo(mesh);
  const auto before = plan_past_the_wall(mesh);
  EXPECT_EQ(before->environment_version, 2u);
  expect_clear_of_the_wall(*before);

  envd->kill();
  envd = mesh.envd({}, "envd-restarted");
  EXPECT_TRUE(envd->wait_for_log("restored version 2 with 2 obstacles")) << envd->log_text();
  const auto shown = cli_json(mesh, "obstacles show --robot dextar")["robots"][0];
  EXPECT_EQ(shown["environment_version"], 2);
  EXPECT_EQ(shown["obstacles"].size(), 2u);
  const auto after = plan_past_the_wall(mesh);
  EXPECT_EQ(after->environment_version, 2u);
  expect_clear_of_the_wall(*after);
  EXPECT_EQ(after->duration, before->duration);
  EXPECT_EQ(plannerd->log_text().find("refused"), std::string::npos) << plannerd->log_text();

  // The next set gets the next version, never one given before the restart.
  EXPECT_EQ(cli_json(mesh, "obstacles clear")["environment_version"], 3);
  envd->kill();
  envd = mesh.envd({}, "envd-cleared");
  EXPECT_TRUE(envd->wait_for_log("restored version 3 with 0 obstacles")) << envd->log_text();
}

/// Waits up to 10 s for plannerd's heartbeat in `state` with a message holding `text`.
bool planner_says(const Mesh& mesh, fivebar_ServiceState state, const std::string& text) {
  contract::ServiceMonitor monitor(mesh.participant());
  for (int attempt = 0; attempt < 100; ++attempt) {
    for (const contract::ServiceView& view : monitor.alive()) {
      if (view.service_name == "fivebar-plannerd" && view.state == state &&
          view.message.find(text) != std::string::npos)
        return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(EnvironmentRestart, APlannerWhoseEnvdIsGoneKeepsPlanningAndSaysSoInItsStatus) {
  Mesh mesh(91);
  auto [envd, plannerd] = WallAtVersionTwo(mesh);
  ASSERT_TRUE(planner_says(mesh, fivebar_SERVICE_READY, ""));

  envd->kill();
  EXPECT_TRUE(planner_says(mesh, fivebar_SERVICE_DEGRADED, "no fivebar-envd alive"))
      << "plannerd's heartbeat does not say envd is gone";
  const auto planned = plan_past_the_wall(mesh);
  EXPECT_EQ(planned->environment_version, 2u);
  expect_clear_of_the_wall(*planned);

  envd = mesh.envd({}, "envd-back");
  EXPECT_TRUE(planner_says(mesh, fivebar_SERVICE_READY, "")) << plannerd->log_text();
}

TEST(EnvironmentRestart, APlannerNeverTradesItsMapForAnOlderVersion) {
  Mesh mesh(101);
  auto [envd, plannerd] = WallAtVersionTwo(mesh);

  // An envd that lost its state comes back at version 1 without the wall.
  envd->kill();
  envd = mesh.envd({"--state-dir", (mesh.dir() / "lost-state").string()}, "envd-without-state");
  ASSERT_TRUE(plannerd->wait_for_log("map version 1")) << plannerd->log_text();
  EXPECT_NE(plannerd->log_text().find("refused: this planner plans on version 2"),
            std::string::npos)
      << plannerd->log_text();
  const auto response = plan_past_the_wall(mesh);
  EXPECT_EQ(response->environment_version, 2u);
  expect_clear_of_the_wall(*response);

  EXPECT_TRUE(planner_says(mesh, fivebar_SERVICE_DEGRADED, "never goes back to an older one"))
      << "plannerd's heartbeat does not say it refused the older map";
}

TEST(EnvironmentRestart, TheSameRequestAfterAnObstacleChangeIsPlannedOnTheNewMap) {
  Mesh mesh(73);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd();
  ASSERT_TRUE(plannerd->wait_for_log("robot dextar version 1: planner ready"));
  // One client, two requests alike but for their ids: the second is no repeat of the first.
  PlanClient client(mesh.participant(), plan_endpoints());
  const auto plan = [&] {
    auto request = plan_request(kStart, kGoal);
    dds::Sample<fivebar_PlanResponse> response;
    const dds::CallResult result =
        client.call(*request, response, {.attempt_timeout = DDS_SECS(20)});
    EXPECT_TRUE(result.ok()) << result.message;
    expect_valid_plan(*response, kStart, kGoal);
    return response;
  };
  const auto through = plan();
  EXPECT_EQ(through->environment_version, 1u);

  EXPECT_EQ(cli_json(mesh, "obstacles set " + kWall)["environment_version"], 2);
  ASSERT_TRUE(plannerd->wait_for_log("robot dextar version 2: planner ready"));
  const auto around = plan();
  EXPECT_EQ(around->environment_version, 2u);
  expect_clear_of_the_wall(*around);
  EXPECT_GT(around->duration, through->duration);  // the way around the wall is longer
}

TEST(EnvironmentRestart, AnEnvdWithAnUnreadableStateFileRefusesToStart) {
  Mesh mesh(102);
  const auto state = mesh.dir() / "state";
  {
    auto envd = mesh.envd({"--state-dir", state.string()});
    EXPECT_EQ(cli_json(mesh, "obstacles set " + kWall)["environment_version"], 2);
  }
  std::ofstream(state / "dextar.json", std::ios::trunc)
      << "{\"format\": 1, \"robot_id\": \"dextar\"";
  const CommandResult refused =
      run_command(kBin + "/fivebar-envd --domain 102 --state-dir " + state.string(), 60);
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find((state / "dextar.json").string() + " unusable"), std::string::npos)
      << refused.err;
}

TEST(EnvironmentRestart, TwoEnvdsDoNotShareAStateDirectory) {
  Mesh mesh(103);
  const auto state = (mesh.dir() / "state").string();
  auto envd = mesh.envd({"--state-dir", state});
  const CommandResult second =
      run_command(kBin + "/fivebar-envd --domain 103 --state-dir " + state, 60);
  EXPECT_EQ(second.exit_code, 1) << second.err;
  EXPECT_NE(second.err.find("is in use by another fivebar-envd"), std::string::npos) << second.err;
  EXPECT_TRUE(envd->running());
}

}  // namespace
}  // namespace fivebar::test
