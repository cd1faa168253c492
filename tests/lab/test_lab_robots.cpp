// Several robots in the virtual lab (issue 20, idl/README.md "One executor per robot"): one
// executor per robot_id on a domain, and two robots planned by the same planners, each executed
// by the execd on its own PC. Both lab templates. Domains 63-66.
#include <gtest/gtest.h>

#include <future>
#include <nlohmann/json.hpp>
#include <set>

#include "fivebar/kinematics/five_bar.hpp"
#include "lab_mesh.hpp"

namespace fivebar::test::lab {
namespace {

using ExecutionClient = dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck>;

/// Waits until a service refused to start and exited; its exit status.
int refusal_status(ServiceProcess& process) {
  EXPECT_TRUE(process.wait_for_log("refusing to be a second executor of one robot"))
      << process.log_text();
  for (int i = 0; i < 500 && process.running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return process.stop();
}

class LabRobots : public LabTest {};

// Two execd for dextar started at once (pc2, pc3): the smaller instance id serves, the other
// exits with status 3 and says whose robot it is; a third started later on pc3 exits the same
// way. A command from pc4 is then answered by one executor only (one writer of its acks).
TEST_P(LabRobots, ASecondExecdForOneRobotExitsWithStatusThreeAndOneExecutorAnswers) {
  LabMesh mesh(GetParam(), 63 + GetParam().index);
  auto first = mesh.start("pc2", "fivebar-execd", {"--instance-id", "a-execd"}, "execd-a");
  auto twin = mesh.start("pc3", "fivebar-execd", {"--instance-id", "b-execd"}, "execd-b");
  ASSERT_TRUE(first->wait_for_log("ready: instance a-execd")) << first->log_text();
  EXPECT_EQ(refusal_status(*twin), 3) << twin->log_text();
  EXPECT_NE(
      twin->log_text().find("robot dextar is being claimed by fivebar-execd instance a-execd"),
      std::string::npos)
      << twin->log_text();
  auto late = mesh.start("pc3", "fivebar-execd", {"--instance-id", "0-execd"}, "execd-late");
  EXPECT_EQ(refusal_status(*late), 3) << late->log_text();
  EXPECT_NE(late->log_text().find("robot dextar is already served by fivebar-execd instance "
                                  "a-execd"),
            std::string::npos)
      << late->log_text();

  dds::Topic<fivebar_ExecutionAck> ack_topic(mesh.participant(), fivebar_topic_names_EXECUTION_ACK);
  dds::Reader<fivebar_ExecutionAck> acks(mesh.participant(), ack_topic,
                                         dds::reader_qos(dds::Profile::Command));
  ExecutionClient client(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}, "lab-twins");
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_HOLD;
  dds::Sample<fivebar_ExecutionAck> ack;
  const dds::CallResult sent =
      client.call(*command, ack, {.attempt_timeout = DDS_SECS(5), .match_timeout = DDS_SECS(20)});
  ASSERT_TRUE(sent.ok()) << sent.message;
  std::set<dds_instance_handle_t> ack_writers;
  dds::SampleBuffer<fivebar_ExecutionAck> buffer(16);
  const auto until = Clock::now() + std::chrono::seconds(1);  // late answers of a second executor
  while (Clock::now() < until) {
    if (!acks.wait_for_data(DDS_MSECS(50))) continue;
    acks.take(buffer);
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      if (buffer.valid(i) && buffer[i].command_id == command->command_id)
        ack_writers.insert(buffer.info(i).publication_handle);
    }
  }
  EXPECT_EQ(ack_writers.size(), 1u);
  EXPECT_TRUE(first->running()) << first->log_text();
}

// DexTAR (execd on pc2) and the RP-5AH model (execd on pc3), planned by one envd and plannerd on
// pc1: `fivebar execute --robot` from pc4 for both at once, each reaching its goal by its own
// kinematics, and `fivebar monitor --robot` showing each by its robot_id.
TEST_P(LabRobots, TwoRobotsArePlannedByTheSamePlannersAndExecutedEachOnItsPc) {
  LabMesh mesh(GetParam(), 65 + GetParam().index);
  auto envd = mesh.ready("pc1", "fivebar-envd", {"--robot", "dextar", "--robot", "rp5ah"}, "envd");
  auto plannerd = mesh.ready("pc1", "fivebar-plannerd", {}, "plannerd");
  auto dextar = mesh.ready("pc2", "fivebar-execd", {"--robot", "dextar"}, "execd-dextar");
  auto rp5ah = mesh.ready("pc3", "fivebar-execd", {"--robot", "rp5ah"}, "execd-rp5ah");
  const std::map<std::string, Vec2> goals{{"dextar", {0.050, 0.300}}, {"rp5ah", {-0.050, 0.300}}};
  std::map<std::string, std::future<CommandResult>> runs;
  for (const auto& [robot, goal] : goals) {
    runs[robot] = std::async(std::launch::async, [&mesh, robot = robot, goal = goal] {
      return mesh.cli("execute --robot " + robot + " --goal " + std::to_string(goal.x()) + "," +
                          std::to_string(goal.y()) + " --json",
                      120);
    });
  }
  for (auto& [robot, run] : runs) {
    const CommandResult done = run.get();
    ASSERT_EQ(done.exit_code, 0) << robot << ": " << done.out << done.err;
    const nlohmann::json result = nlohmann::json::parse(done.out);
    EXPECT_EQ(result["robot"], robot) << result;
    EXPECT_EQ(result["result"], "succeeded") << result;
  }
  for (const auto& [id, goal] : goals) {
    const CommandResult shown = mesh.cli("monitor --once --json --robot " + id, 60);
    ASSERT_EQ(shown.exit_code, 0) << shown.err;
    const nlohmann::json snapshot = nlohmann::json::parse(shown.out);
    ASSERT_EQ(snapshot["robots"].size(), 1u) << snapshot;
    const auto& robot = snapshot["robots"][0];
    EXPECT_EQ(robot["robot"], id) << robot;
    EXPECT_EQ(robot["state"], "HOLDING") << robot;
    const auto reached = kinematics::FiveBar(model::resolve_robot(id))
                             .direct({robot["q"][0].get<double>(), robot["q"][1].get<double>()});
    ASSERT_TRUE(reached.has_value()) << robot;
    EXPECT_LT((*reached - goal).norm(), 1e-4) << robot;
  }
}

INSTANTIATE_TEST_SUITE_P(Lab, LabRobots, ::testing::ValuesIn(kLabConfigs), config_name);

}  // namespace
}  // namespace fivebar::test::lab
