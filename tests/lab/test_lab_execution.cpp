// Execution across the virtual lab (issue 20): execd on the robot PC pc2, commanded from pc4. Cuts
// of 3 s and 10 s with both lab templates (domains 126-127, 70 and 90), of 1 s with the multicast
// one (domain 69).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "../unit/control/control_support.hpp"
#include "fivebar/wire/execution.hpp"
#include "lab_mesh.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace fivebar::test::lab {
namespace {

using ExecutionClient = dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck>;
const Joints kAway = kHome + Joints(0.5, 0.5);

/// A cut of the robot PC with one lab template, on its own domain.
struct Cut {
  LabConfig config;
  int seconds = 0;
  long domain = 0;
};
const std::vector<Cut> kCuts{{kLabConfigs[0], 3, 126},
                             {kLabConfigs[1], 3, 127},
                             {kLabConfigs[0], 1, 69},
                             {kLabConfigs[0], 10, 70},
                             {kLabConfigs[1], 10, 90}};

class LabExecution : public ::testing::TestWithParam<Cut> {
 protected:
  void SetUp() override {
    if (const auto reason = lab_unavailable()) GTEST_SKIP() << *reason;
  }
};

// The robot PC is cut off (link down) while a motion commanded from pc4 runs, 1.2 s longer than
// the cut: the motion completes on pc2 as checked, and once the link is back the client PC sees
// the truth, in the status and in `fivebar monitor --once`.
TEST_P(LabExecution, AMotionCompletesOnTheRobotPcThroughACut) {
  const Cut& cut = GetParam();
  LabMesh mesh(cut.config, cut.domain);
  auto execd = mesh.ready("pc2", "fivebar-execd", {}, "execd");
  const DynamicModel dextar(fivebar::model::dextar());
  Trajectory motion = straight(kHome, kAway, 150.0, dextar);
  append(motion, pause(kAway, cut.seconds + 1.2));

  ExecutionClient client(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}, "lab-cut");
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(motion.points, command->points);
  dds::Sample<fivebar_ExecutionAck> ack;
  const dds::CallResult sent =
      client.call(*command, ack, {.attempt_timeout = DDS_SECS(5), .match_timeout = DDS_SECS(20)});
  ASSERT_TRUE(sent.ok()) << sent.message;
  ASSERT_TRUE(ack->accepted) << dds::view(ack->reason);
  const std::uint64_t id = command->command_id;
  const auto started = Clock::now();
  ASSERT_TRUE(wait_for_status(
      mesh.participant(),
      [&](const fivebar_ExecutionStatus& s) {
        return s.active_command_id == id && s.state == fivebar_STATE_EXECUTING;
      },
      5.0));

  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  mesh.net().cut("pc2");
  const double cut_at = seconds_since(started);
  std::this_thread::sleep_for(std::chrono::seconds(cut.seconds));
  mesh.net().reconnect("pc2");
  const auto back = Clock::now();
  double status_back = -1.0;  // link up -> first status of pc2 on pc4 [s]
  const bool succeeded = wait_for_status(
      mesh.participant(),
      [&](const fivebar_ExecutionStatus& s) {
        if (status_back < 0.0) status_back = seconds_since(back);
        return s.last_command_id == id && s.last_result == fivebar_RESULT_SUCCEEDED;
      },
      15.0);
  const double known_after = seconds_since(back);
  EXPECT_TRUE(succeeded) << execd->log_text();
  EXPECT_TRUE(execd->wait_for_log("command " + std::to_string(id)));
  EXPECT_NE(execd->log_text().find("succeeded after"), std::string::npos) << execd->log_text();

  const CommandResult shown = mesh.cli("monitor --once --json", 60);
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  const nlohmann::json snapshot = nlohmann::json::parse(shown.out);
  ASSERT_EQ(snapshot["robots"].size(), 1u) << snapshot;
  const auto& robot = snapshot["robots"][0];
  EXPECT_EQ(robot["state"], "HOLDING") << robot;
  EXPECT_EQ(robot["last_result"], "succeeded") << robot;
  EXPECT_NEAR(robot["q"][0].get<double>(), kAway[0], 1e-3);
  EXPECT_NEAR(robot["q"][1].get<double>(), kAway[1], 1e-3);
  Figures()
      .add("motion_s", motion.duration())
      .add("cut_at_s", cut_at)
      .add("cut_s", cut.seconds)
      .add("status_back_after_s", status_back)
      .add("result_known_after_s", known_after)
      .print(cut.config.name);
}

/// "multicast_3s": the template and the cut.
std::string cut_name(const ::testing::TestParamInfo<Cut>& cut) {
  return cut.param.config.name + "_" + std::to_string(cut.param.seconds) + "s";
}

INSTANTIATE_TEST_SUITE_P(Lab, LabExecution, ::testing::ValuesIn(kCuts), cut_name);

}  // namespace
}  // namespace fivebar::test::lab
