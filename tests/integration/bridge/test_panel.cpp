// The control panel (web/) served by fivebar-bridge, in a real browser: Debian's chromium driven
// by puppeteer-core (tests/browser/check_panel.mjs, one scenario per run) against real envd,
// plannerd and execd processes; what the page shows is checked against DDS and the CLI.
// Domains 71, 76-79 and 82-89, ports 18800 + domain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bridge_process.hpp"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/model/robot_model.hpp"
#include "node_support.hpp"
#include "run_command.hpp"

namespace fivebar::test {
namespace {

using nlohmann::json;

/// A copy of tests/browser/check_panel.mjs beside its npm packages.
const std::string kPanelJsDir = FIVEBAR_PANEL_JS_DIR;
const std::string kChromium = "/usr/bin/chromium";

void skip_without_browser() {
  if (kNode.empty() || !std::filesystem::exists(kNode)) GTEST_SKIP() << "node not found: skipped";
  if (!std::filesystem::exists(kChromium)) GTEST_SKIP() << kChromium << " not found: skipped";
  if (!std::filesystem::exists(kPanelJsDir + "/node_modules/puppeteer-core")) {
    GTEST_SKIP() << "puppeteer-core not installed in " << kPanelJsDir << ": skipped";
  }
}

/// The mesh of a panel test: envd, plannerd, execd and a bridge serving the page on 18800 + domain.
struct PanelMesh : BridgedMesh {
  explicit PanelMesh(long domain, std::vector<std::string> bridge_args = {})
      : BridgedMesh(domain, std::move(bridge_args), 18800 + static_cast<int>(domain)),
        url("http://127.0.0.1:" + std::to_string(18800 + domain) + "/") {}

  /// check_panel.mjs playing one scenario, as a process; waited for until the page is live.
  std::unique_ptr<ServiceProcess> browse(const std::string& scenario, double seconds = 2.0,
                                         const std::vector<std::string>& options = {}) {
    std::vector<std::string> args{
        kPanelJsDir + "/check_panel.mjs", "--url", url, "--scenario", scenario, "--seconds",
        std::to_string(seconds)};
    args.insert(args.end(), options.begin(), options.end());
    auto checker = std::make_unique<ServiceProcess>(kNode, std::move(args),
                                                    mesh.dir() / ("browser_" + scenario + ".log"));
    EXPECT_TRUE(checker->wait_for_log("ready", std::chrono::seconds(60))) << checker->log_text();
    return checker;
  }

  std::string url;
};

/// A motion that goes on until it is stopped: the robot brought to (20, 330) mm, then the 20 mm
/// circle that starts there, again and again (the CLI's loop mode), as a process.
std::unique_ptr<ServiceProcess> circles(const Mesh& mesh) {
  const CommandResult start = run_command(mesh.cli("execute --goal 20,330 --mm"), 60);
  EXPECT_EQ(start.exit_code, 0) << start.out << start.err;
  return std::make_unique<ServiceProcess>(
      FIVEBAR_CLI,
      std::vector<std::string>{"execute", "--circle", "0,330,20", "--mm", "--repeat", "--domain",
                               std::to_string(mesh.domain())},
      mesh.dir() / "motion.log");
}

/// The planner's answer to the CLI's `fivebar plan --from-current --json` to the page's goal.
json cli_plan(const Mesh& mesh, const std::vector<double>& goal, const std::string& options = "") {
  const CommandResult cli =
      run_command(mesh.cli("plan --from-current --json --goal " + std::to_string(goal[0]) + "," +
                           std::to_string(goal[1]) + options));
  const json reply = json::parse(cli.out, nullptr, false);
  EXPECT_TRUE(reply.is_object()) << cli.out << cli.err;
  return reply;
}

/// The duration [s] plan-status shows for a plan ("ok: 0.512 s, ..."), NaN for a refusal.
double shown_duration(const json& plan_status) {
  const std::string text = plan_status;
  return text.rfind("ok: ", 0) == 0 ? std::stod(text.substr(4)) : std::nan("");
}

TEST(ControlPanel, PageLoadsWithoutConsoleErrorAndShowsWhereTheRobotIs) {
  skip_without_browser();
  PanelMesh panel(82);
  auto checker = panel.browse("load");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  const json& hooks = summary["hooks"];
  const fivebar_JointState state = last_joint_state(panel.mesh.participant());
  EXPECT_NEAR(std::stod(hooks["joint-q1"].get<std::string>()), state.position[0] * 180 / M_PI, 0.02)
      << hooks.dump();
  EXPECT_NEAR(std::stod(hooks["joint-q3"].get<std::string>()), state.position[1] * 180 / M_PI, 0.02)
      << hooks.dump();
  EXPECT_EQ(hooks["exec-state"], "IDLE");
  EXPECT_TRUE(hooks["execute_visible"] && hooks["stop_visible"] && hooks["estop_visible"])
      << hooks.dump();
}

TEST(ControlPanel, LiveJointValuesChangeDuringAMotionStartedFromTheCli) {
  skip_without_browser();
  PanelMesh panel(83);
  auto checker = panel.browse("watch", 6.0);
  // About 2 s at 1 rad/s, so a page drawing only a few frames a second on a loaded machine still
  // shows several values (the page writes a value once per frame, when it changed).
  const CommandResult motion =
      run_command(panel.mesh.cli("execute --goal -150,225 --mm --max-velocity 1"), 60);
  EXPECT_EQ(motion.exit_code, 0) << motion.out << motion.err;
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_GT(summary["distinct_q1"].get<int>(), 5) << summary.dump();
  EXPECT_GT(summary["distinct_q3"].get<int>(), 5) << summary.dump();
  EXPECT_NE(summary["states"].dump().find("EXECUTING"), std::string::npos) << summary.dump();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
}

TEST(ControlPanel, ClickOnTheWorkspacePlansAndExecuteRunsItOnTheRobot) {
  skip_without_browser();
  PanelMesh panel(84);
  auto checker = panel.browse("plan-execute");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  const std::string plan = summary["plan_status"];
  EXPECT_EQ(plan.rfind("ok: ", 0), 0u) << summary.dump();
  EXPECT_NE(plan.find(" s, "), std::string::npos) << "no duration: " << plan;
  EXPECT_NE(plan.find(" -> "), std::string::npos) << "no modes: " << plan;
  EXPECT_EQ(summary["result"].get<std::string>().rfind("succeeded", 0), 0u) << summary.dump();
  EXPECT_NE(summary["states_seen"].dump().find("EXECUTING"), std::string::npos) << summary.dump();
  // At rest again: execd holds the plan's last point after a run (HOLDING; IDLE after a reset).
  EXPECT_EQ(summary["hooks"]["exec-state"], "HOLDING");
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  // The robot is where the page's goal was (the page's own goal: the plan-status' data-goal).
  const std::vector<double> goal = summary["goal"];
  const fivebar_JointState state = last_joint_state(panel.mesh.participant());
  const kinematics::FiveBar dextar(model::dextar());
  const auto pose = dextar.pose({state.position[0], state.position[1]});
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR(pose->tool.x(), goal[0], 0.002) << summary.dump();
  EXPECT_NEAR(pose->tool.y(), goal[1], 0.002) << summary.dump();
}

// After a run execd holds the plan's last point with the drives on (HOLDING, IDLE only after a
// reset); its heartbeat said READY with no message, as when idle, so `fivebar status` and the
// panel's services table could not tell a powered robot from one at rest with its drives off.
TEST(ControlPanel, AfterARunFivebarStatusAndThePanelSayExecdIsHolding) {
  skip_without_browser();
  PanelMesh panel(76);
  const CommandResult motion = run_command(panel.mesh.cli("execute --goal -150,225 --mm"), 60);
  ASSERT_EQ(motion.exit_code, 0) << motion.out << motion.err;
  auto checker = panel.browse("load", 2.5);  // the services table comes at 1 Hz
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_EQ(summary["hooks"]["exec-state"], "HOLDING") << summary.dump();
  std::string execd_row;
  for (const json& row : summary["hooks"]["services"]) {
    if (row.dump().find("fivebar-execd") != std::string::npos) execd_row = row.dump();
  }
  EXPECT_NE(execd_row.find("HOLDING"), std::string::npos) << summary["hooks"].dump();
  const CommandResult status = run_command(panel.mesh.cli("status --json"));
  const json services = json::parse(status.out, nullptr, false);
  ASSERT_TRUE(services.is_object()) << status.out << status.err;
  std::string execd_message = "no execd listed";
  for (const json& service : services["services"]) {
    if (service["name"] == "fivebar-execd") execd_message = service["message"];
  }
  EXPECT_NE(execd_message.find("HOLDING"), std::string::npos) << status.out;
}

TEST(ControlPanel, EstopDuringAMotionBringsExecdToEstop) {
  skip_without_browser();
  PanelMesh panel(85);
  auto checker = panel.browse("estop");
  auto motion = circles(panel.mesh);
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_EQ(summary["after_estop"], "ESTOP") << summary.dump();
  EXPECT_EQ(last_joint_state(panel.mesh.participant()).state, fivebar_STATE_ESTOP);
  motion->stop();
}

TEST(ControlPanel, GoalOutOfReachIsRefusedWithThePlannersReason) {
  skip_without_browser();
  PanelMesh panel(86);
  auto checker = panel.browse("refusal");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["plan_refused_class"]) << summary.dump();
  EXPECT_TRUE(summary["hooks"]["execute_visible"]);
  // The same goal asked of the planner by the CLI: the page shows its status and reason.
  const json reply = cli_plan(panel.mesh, summary["goal"]);
  ASSERT_NE(reply["status"], "ok") << reply.dump();
  EXPECT_EQ(summary["plan_status"],
            reply["status"].get<std::string>() + ": " + reply["message"].get<std::string>());
}

// The plan form's limits (SI units, one per motor here) go to the planner as `fivebar plan
// --max-velocity V1,V3` gives them: low velocity limits make the plan to the same goal longer, as
// long as the CLI's under them; an absurd jerk limit is refused with the planner's reason; the
// form's quick search plans as the CLI's `--search quick`. The bridge dropped the limits.
TEST(ControlPanel, ThePlanFormsLimitsReachThePlannerAndAnAbsurdOneIsRefusedWithItsReason) {
  skip_without_browser();
  PanelMesh panel(71);
  auto checker =
      panel.browse("limits", 0.0, {"--limit", "max_velocity=0.5,0.4", "--absurd", "max_jerk=1e9"});
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  const double plain = shown_duration(summary["plain"]);
  const double limited = shown_duration(summary["limited"]);
  ASSERT_FALSE(std::isnan(plain) || std::isnan(limited)) << summary.dump();
  EXPECT_GT(limited, 1.5 * plain) << summary.dump();
  EXPECT_NE(summary["limited"].get<std::string>().find("max_velocity 0.5,0.4 rad/s"),
            std::string::npos)
      << summary.dump();
  const std::vector<double> goal = summary["goal"];
  const json slow = cli_plan(panel.mesh, goal, " --max-velocity 0.5,0.4");
  EXPECT_NEAR(limited, slow["duration"].get<double>(), 0.01 * limited) << slow.dump();
  EXPECT_EQ(summary["limited"].get<std::string>().find("quick"), std::string::npos);
  // The form's quick search reaches the planner too: the CLI's quick plan.
  const double quick = shown_duration(summary["quick"]);
  EXPECT_NE(summary["quick"].get<std::string>().find(", quick search ("), std::string::npos)
      << summary.dump();
  const json quick_slow = cli_plan(panel.mesh, goal, " --search quick --max-velocity 0.5,0.4");
  EXPECT_NEAR(quick, quick_slow["duration"].get<double>(), 0.01 * quick) << quick_slow.dump();

  EXPECT_TRUE(summary["refused_class"]) << summary.dump();
  const json refused = cli_plan(panel.mesh, goal, " --max-jerk 1e9");
  ASSERT_NE(refused["status"], "ok") << refused.dump();
  EXPECT_EQ(summary["refused"],
            refused["status"].get<std::string>() + ": " + refused["message"].get<std::string>());
}

TEST(ControlPanel, ReadOnlyBridgeShowsNoActionButtons) {
  skip_without_browser();
  PanelMesh panel(87, {"--read-only"});
  auto checker = panel.browse("load");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  for (const char* button : {"execute_visible", "stop_visible", "estop_visible"}) {
    EXPECT_FALSE(summary["hooks"][button]) << button;
  }
  EXPECT_NE(summary["hooks"]["joint-q1"], "–");
}

// The joint-space map (envd's, coloured as `fivebar workspace --png` draws it) with the robot's
// configuration on it, and the restricted band at the tool point: the page's cell and distal
// angle are those of the robot's joint state by the kinematics here.
TEST(ControlPanel, TheJointMapAndTheDistalAngleShowWhereTheRobotIs) {
  skip_without_browser();
  PanelMesh panel(79);
  auto checker = panel.browse("load", 6.0);  // the map comes again every 5 s
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  const json& hooks = summary["hooks"];
  const fivebar_JointState state = last_joint_state(panel.mesh.participant());
  const kinematics::FiveBar dextar(model::dextar());
  const kinematics::Joints q(state.position[0], state.position[1]);
  const kinematics::Interference interference = dextar.interference(q);
  ASSERT_NE(interference.state, kinematics::CellState::Blocked);
  const std::string mode(model::to_string(*dextar.working_mode(q)));
  EXPECT_EQ(hooks["working-mode"], mode) << hooks.dump();
  EXPECT_EQ(hooks["joint_map_cell"],
            mode + (interference.state == kinematics::CellState::Free ? " free" : " restricted"))
      << hooks.dump();
  EXPECT_NEAR(std::stod(hooks["distal-angle"].get<std::string>()),
              interference.distal_angle * 180 / M_PI, 0.06)
      << hooks.dump();
}

// The thesis's mouse control: the tool point dragged 40 mm in 40 mouse moves; the robot follows in
// short planned steps, one at a time (fewer steps than moves), ends at the release point, and the
// drag plans nothing of its own (no click plan).
TEST(ControlPanel, DraggingTheToolPointJogsTheRobotThereInShortPlannedSteps) {
  skip_without_browser();
  PanelMesh panel(78);
  auto checker = panel.browse("jog");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  ASSERT_EQ(summary["jog_status"].get<std::string>().rfind("jog done", 0), 0u) << summary.dump();
  EXPECT_GE(summary["steps"].get<int>(), 2) << summary.dump();
  EXPECT_LT(summary["steps"].get<int>(), summary["moves"].get<int>()) << summary.dump();
  EXPECT_EQ(summary["plan_status"], "click a goal in the workspace") << summary.dump();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  const std::vector<double> start = summary["start"];
  const std::vector<double> target = summary["target"];
  EXPECT_GT(std::hypot(target[0] - start[0], target[1] - start[1]), 0.02) << summary.dump();
  const fivebar_JointState state = last_joint_state(panel.mesh.participant());
  const auto pose =
      kinematics::FiveBar(model::dextar()).pose({state.position[0], state.position[1]});
  ASSERT_TRUE(pose.has_value());
  // Within the shortest step (3 mm) of the release point, and the tracking error.
  EXPECT_LT(std::hypot(pose->tool.x() - target[0], pose->tool.y() - target[1]), 0.004)
      << summary.dump();
  EXPECT_EQ(state.state, fivebar_STATE_HOLDING);
}

// A jog's steps are planned under the plan form's limits, as a click's plan is, with the quick
// search: with a low velocity limit the last step is as long as the CLI's quick plan of it from
// the same start under that limit (and longer than under the robot's); an absurd jerk limit
// stops the jog at its first step with the planner's reason. The steps were planned under the
// robot's limits.
TEST(ControlPanel, JogStepsArePlannedUnderThePlanFormsLimitsAndAnAbsurdOneStopsTheJog) {
  skip_without_browser();
  PanelMesh panel(89);
  auto checker =
      panel.browse("jog-limits", 0.0, {"--limit", "max_velocity=0.3", "--absurd", "max_jerk=1e9"});
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();

  const json& refused = summary["refused"];
  const json& refused_step = refused["last_step"];
  ASSERT_TRUE(refused_step.is_object()) << summary.dump();
  EXPECT_EQ(refused["steps"], 1) << summary.dump();
  EXPECT_TRUE(summary["refused_class"]) << summary.dump();
  const json reason = cli_plan(panel.mesh, refused_step["goal"], " --max-jerk 1e9");
  ASSERT_NE(reason["status"], "ok") << reason.dump();
  EXPECT_EQ(refused["jog_status"],
            "jog stopped after 1 steps: " + reason["status"].get<std::string>() + ": " +
                reason["message"].get<std::string>());

  const json& limited = summary["limited"];
  ASSERT_EQ(limited["jog_status"].get<std::string>().rfind("jog done", 0), 0u) << summary.dump();
  EXPECT_NE(limited["jog_status"].get<std::string>().find("under max_velocity 0.3 rad/s"),
            std::string::npos)
      << summary.dump();
  const json& step = limited["last_step"];
  ASSERT_TRUE(step.is_object() && step["start"].is_array()) << summary.dump();
  const std::string same_step = " --goal=" + step["goal"][0].dump() + "," + step["goal"][1].dump() +
                                " --start=" + step["start"][0].dump() + "," +
                                step["start"][1].dump() +
                                " --goal-mode=" + step["goal_mode"].get<std::string>() + " --json";
  const auto plan_of_step = [&](const std::string& limits) {
    const CommandResult cli = run_command(panel.mesh.cli("plan" + same_step + limits));
    const json reply = json::parse(cli.out, nullptr, false);
    EXPECT_TRUE(reply.is_object() && reply["status"] == "ok") << cli.out << cli.err;
    return reply.is_object() ? reply.value("duration", 0.0) : 0.0;
  };
  const double duration = step["duration"];
  EXPECT_EQ(step["search"], "quick") << step.dump();
  EXPECT_NEAR(duration, plan_of_step(" --search quick --max-velocity 0.3"), 0.01 * duration)
      << step.dump();
  EXPECT_GT(duration, 1.5 * plan_of_step(" --search quick")) << step.dump();
}

// A viewer's page in a secured mesh (issue 19's roles): the bridge runs --read-only as a viewer
// identity, which may write nothing, not even the bridge's heartbeat; the bridge exited on the
// refused heartbeat writer ("not allowed by DDS Security") instead of serving the page.
TEST(ControlPanel, AReadOnlyBridgeWithAViewerIdentityServesThePageOfASecuredMesh) {
  skip_without_browser();
  constexpr long kDomain = 77;
  Mesh mesh(kDomain);
  const std::filesystem::path lab = mesh.dir() / "lab";
  const auto security = [&](const std::string& args) {
    const CommandResult done = run_command(std::string(FIVEBAR_CLI) + " security " + args, 60);
    EXPECT_EQ(done.exit_code, 0) << args << "\n" << done.out << done.err;
  };
  security("init " + lab.string() + " --lab panel-test --days 2 --domains " +
           std::to_string(kDomain));
  for (const char* role : {"envd", "plannerd", "execd", "viewer"}) {
    security("add " + lab.string() + " " + role + " --role " + role +
             " --base " FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml");
  }
  const auto as = [&](const char* identity, std::vector<std::string> args) {
    args.insert(args.end(), {"--security", (lab / "identities" / identity).string()});
    return args;
  };
  auto envd = mesh.envd(as("envd", {}));
  auto plannerd = mesh.plannerd(as("plannerd", {}));
  auto execd = mesh.execd(as("execd", {}));
  auto bridge = start_bridge(mesh, as("viewer", {"--read-only"}), 18800 + kDomain);
  ASSERT_TRUE(bridge->running()) << bridge->log_text();
  EXPECT_NE(bridge->log_text().find("no heartbeat"), std::string::npos) << bridge->log_text();

  auto checker = std::make_unique<ServiceProcess>(
      kNode,
      std::vector<std::string>{kPanelJsDir + "/check_panel.mjs", "--url",
                               "http://127.0.0.1:" + std::to_string(18800 + kDomain) + "/",
                               "--scenario", "load"},
      mesh.dir() / "browser_load.log");
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
  const json& hooks = summary["hooks"];
  EXPECT_EQ(hooks["exec-state"], "IDLE") << hooks.dump();
  EXPECT_NE(hooks["joint-q1"], "–");
  for (const char* button : {"execute_visible", "stop_visible", "estop_visible"}) {
    EXPECT_FALSE(hooks[button]) << button;
  }
}

// The figures of issue 23, measured in the page while the robot runs circles (printed, not
// asserted): latency from a joint state's DDS source timestamp (execd's write) to the frame that
// drew it, frame rate with the plots running, and the page's CPU time (chromium's TaskDuration).
TEST(ControlPanel, FiguresOfThePageWhileTheRobotMoves) {
  skip_without_browser();
  PanelMesh panel(88);
  auto motion = circles(panel.mesh);
  auto checker = panel.browse("bench", 10.0);
  const json summary = summary_of(*checker);
  ASSERT_TRUE(summary.is_object()) << checker->log_text();
  EXPECT_TRUE(motion->running()) << "the circles ended: " << motion->log_text();
  motion->stop();
  std::printf("panel figures: %s\n", summary.dump().c_str());
  EXPECT_GT(summary["samples"].get<int>(), 100) << summary.dump();
  EXPECT_GT(summary["fps"].get<double>(), 0.0) << summary.dump();
  EXPECT_TRUE(summary["console_errors"].empty()) << summary.dump();
}

}  // namespace
}  // namespace fivebar::test
