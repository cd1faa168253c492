// A Fast DDS client (tests/interop/fastdds_plan_client.cpp, types from fastddsgen) asks a real
// fivebar-plannerd (with fivebar-envd) for a plan on loopback; the trajectory it gets is checked
// here with our own code: the kinematics and the trajectory validator. The same client, at Fast
// DDS's default resource limits, calls every request/reply pair many times; with a lab identity, it
// plans and commands a secured mesh. Domains 220-221, 140-143 and 136.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/trajectory/validator.hpp"
#include "fivebar/wire/plan.hpp"
#include "fivebar/workspace/joint_map.hpp"
#include "mesh_fixture.hpp"

namespace fivebar::test {
namespace {

using model::WorkingMode;

const std::string kFastDdsProfile = FIVEBAR_SOURCE_DIR "/deploy/fastdds/loopback.xml";

std::string joined(double a, double b) {
  char text[64];
  std::snprintf(text, sizeof text, "%.17g,%.17g", a, b);
  return text;
}

/// The client's JSON back into our wire type, so that the checks of the Cyclone tests apply.
dds::Sample<fivebar_PlanResponse> response_from_json(const nlohmann::json& json) {
  dds::Sample<fivebar_PlanResponse> response;
  EXPECT_TRUE(dds::set_string(response->client_id, json.at("client_id").get<std::string>()));
  response->request_id = json.at("request_id").get<std::uint64_t>();
  response->status = static_cast<fivebar_PlanStatus>(json.at("status").get<unsigned>());
  EXPECT_TRUE(dds::set_string(response->message, json.at("message").get<std::string>()));
  EXPECT_TRUE(dds::set_string(response->planner_id, json.at("planner_id").get<std::string>()));
  response->method = static_cast<fivebar_PlanMethod>(json.at("method").get<unsigned>());
  response->duration = json.at("duration").get<double>();
  response->planning_time = json.at("planning_time").get<double>();
  response->environment_version = json.at("environment_version").get<std::uint64_t>();
  const auto& points = json.at("points");
  dds::resize(response->points, static_cast<std::uint32_t>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto v = points[i].get<std::vector<double>>();
    EXPECT_EQ(v.size(), 9u);
    if (v.size() != 9) break;
    fivebar_TrajectoryPoint& p = response->points._buffer[i];
    p.time_from_start = v[0];
    p.position[0] = v[1], p.position[1] = v[2];
    p.velocity[0] = v[3], p.velocity[1] = v[4];
    p.acceleration[0] = v[5], p.acceleration[1] = v[6];
    p.effort[0] = v[7], p.effort[1] = v[8];
  }
  return response;
}

TEST(FastDdsInterop, FastDdsClientGetsAValidPlanFromPlannerd) {
  Mesh mesh(220);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--settle", "0.2"});
  // Thesis move 2 (DESIGN.md §4) from "--", by the nonlinear program on the A* path: about 240
  // points.
  const Vec2 goal{0.150, 0.225};
  const Joints start = ik({-0.150, 0.225}, WorkingMode::MinusMinus);
  const auto out = mesh.dir() / "fastdds_response.json";
  const std::string command =
      std::string(FIVEBAR_FASTDDS_CLIENT) + " --profile " + kFastDdsProfile + " --domain " +
      std::to_string(mesh.domain()) + " --client-id fastdds-interop" + " --start " +
      joined(start[0], start[1]) + " --goal " + joined(goal.x(), goal.y()) + " --method " +
      std::to_string(fivebar_METHOD_NLP_FIXED) + " --out " + out.string();
  const CommandResult result = run_command(command);
  ASSERT_EQ(result.exit_code, 0) << command << "\n"
                                 << result.out << result.err << plannerd->log_text();

  const auto response = response_from_json(nlohmann::json::parse(std::ifstream(out)));
  EXPECT_EQ(dds::view(response->client_id), "fastdds-interop");
  EXPECT_EQ(response->environment_version, 1u);
  EXPECT_EQ(response->method, fivebar_METHOD_NLP_FIXED);
  EXPECT_NE(plannerd->log_text().find(std::string(dds::view(response->planner_id))),
            std::string::npos)
      << "the answer names the planner that was started";
  expect_valid_plan(*response, start, goal);

  // Our validator: limits of the method, torques recomputed by the dynamic model, rest, start and
  // goal, and the motion checker between the samples.
  const model::RobotModel robot = model::dextar();
  const kinematics::FiveBar five_bar(robot);
  const dynamics::DynamicModel dynamics(robot);
  const trajectory::MotionChecker checker(
      five_bar, {},
      std::make_shared<const workspace::JointMap>(workspace::JointMap::build(five_bar)));
  const auto method = trajectory::parse_method(wire::method_name(response->method));
  ASSERT_TRUE(method.has_value());
  trajectory::Trajectory trajectory{*method, wire::points_from_response(*response)};
  trajectory::ValidationOptions options;
  options.limits = robot.planning;
  options.restricted = robot.restricted;
  options.dynamic_acceleration = trajectory::uses_dynamic_model(*method);
  options.start = start;
  options.goal_tool = goal;
  const trajectory::ValidationReport report =
      trajectory::validate_trajectory(trajectory, dynamics, checker, options);
  EXPECT_TRUE(report.ok()) << trajectory::to_string(report.where.reason) << ": " << report.message;
  EXPECT_EQ(plannerd->stop(), 0);
  EXPECT_EQ(envd->stop(), 0);
}

TEST(FastDdsInterop, ClientWithoutPlannerOrWithBadArgumentsSaysSo) {
  Mesh mesh(221);  // no service runs here
  const auto out = mesh.dir() / "none.json";
  const std::string client =
      std::string(FIVEBAR_FASTDDS_CLIENT) + " --domain 221 --start 0,1 --out " + out.string();
  const CommandResult alone =
      run_command(client + " --profile " + kFastDdsProfile + " --goal 0,0.3 --match-timeout 0.5");
  EXPECT_EQ(alone.exit_code, 3) << alone.err;
  EXPECT_NE(alone.err.find("no server matched"), std::string::npos) << alone.err;
  const CommandResult no_profile = run_command(client + " --profile /nonexistent.xml --goal 0,0.3");
  EXPECT_EQ(no_profile.exit_code, 2) << no_profile.err;
  const CommandResult bad_goal =
      run_command(client + " --profile " + kFastDdsProfile + " --goal 0.3");
  EXPECT_EQ(bad_goal.exit_code, 2) << bad_goal.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

/// The Fast DDS client in a mode, making `calls` calls at Fast DDS's default resource limits
/// against the services of mesh (each call must be answered within 2 attempts of 5 s).
CommandResult call_through_fastdds(const Mesh& mesh, const std::string& mode, int calls,
                                   const std::string& more = "") {
  const std::string command = std::string(FIVEBAR_FASTDDS_CLIENT) + " --profile " +
                              kFastDdsProfile + " --domain " + std::to_string(mesh.domain()) +
                              " --mode " + mode + " --calls " + std::to_string(calls) +
                              " --attempt-timeout 5 --attempts 2 " + more;
  return run_command(command, 600);
}
std::string answered(int calls, const std::string& what) {
  return std::to_string(calls) + " of " + std::to_string(calls) + " " + what + "s answered";
}

// Fast DDS's default DataWriter and DataReader resource limits hold 10 instances and every request
// and reply is an instance of its own: while plannerd kept 16 replies per client registered, call
// 11 and every later one went unanswered, with no error anywhere (issue 18). The client's writer
// frees an unregistered request's instance once plannerd acknowledged it, which it does when the
// writer asks: every 3 s at Fast DDS's default heartbeat period, so the 10,000 calls ask every 5 ms
// (the command tests below keep every default: 15 calls, waiting for free instances).
TEST(FastDdsInterop, AFastDdsClientAtDefaultLimitsGetsEveryAnswer) {
  Mesh mesh(140);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd({"--settle", "0.2"});
  // A request plannerd refuses on its receive thread (sample period 1 s is outside its range): the
  // whole round trip of the contract, instances and all, without the planning.
  constexpr int kCalls = 10'000;
  const CommandResult result =
      call_through_fastdds(mesh, "plan", kCalls,
                           "--heartbeat-period 0.005 --start 0,1 --goal 0,0.3 --sample-period 1 "
                           "--expect-status " +
                               std::to_string(fivebar_PLAN_INVALID_REQUEST));
  EXPECT_EQ(result.exit_code, 0) << result.err << plannerd->log_text().substr(0, 4000);
  EXPECT_NE(result.err.find(answered(kCalls, "plan call")), std::string::npos) << result.err;
  EXPECT_EQ(plannerd->stop(), 0);
  EXPECT_EQ(envd->stop(), 0);
}

TEST(FastDdsInterop, AFastDdsClientAtDefaultLimitsGetsEveryExecutionAckAndJointState) {
  Mesh mesh(141);
  auto execd = mesh.execd();
  constexpr int kCalls = 15;  // more than the 10 instances; EXECUTE (points from -1 s) and STOP
                              // (nothing executing) in turn: each refused, each acked
  const CommandResult commands = call_through_fastdds(mesh, "execution", kCalls);
  EXPECT_EQ(commands.exit_code, 0) << commands.err << execd->log_text();
  EXPECT_NE(commands.err.find(answered(kCalls, "execution command")), std::string::npos)
      << commands.err;
  EXPECT_NE(execd->log_text().find("the first sample's time is not 0"), std::string::npos)
      << "each EXECUTE was checked and refused\n"
      << execd->log_text();
  const CommandResult monitor = call_through_fastdds(mesh, "monitor", 300);  // ~100 Hz: 3 s
  EXPECT_EQ(monitor.exit_code, 0) << monitor.err;
  EXPECT_EQ(execd->stop(), 0);
}

TEST(FastDdsInterop, AFastDdsClientAtDefaultLimitsGetsEveryObstacleReply) {
  Mesh mesh(142);
  auto envd = mesh.envd();
  constexpr int kCalls = 15;  // more than the 10 instances; each a REPLACE with an obstacle of
                              // negative radius: refused
  const CommandResult result = call_through_fastdds(mesh, "obstacles", kCalls);
  EXPECT_EQ(result.exit_code, 0) << result.err << envd->log_text();
  EXPECT_NE(result.err.find(answered(kCalls, "obstacle command")), std::string::npos) << result.err;
  EXPECT_EQ(envd->stop(), 0);
}

// logd's first STOP ends the recording it started with, whose readers of every topic (the logger's
// commands included) were matched with the client's writer. Fast DDS 2.9 misses Cyclone's notice
// that a reader ended and keeps it matched until its participant's lease runs out: with the
// readers in logd's own participant, its keep-all writer waited for their acknowledgements
// forever, freed no instance, and after 10 commands found none free (issue 18; a Fast DDS plan
// client was stranded the same way by `fivebar log stop`). A recording's readers now end with a
// participant of their own, lease 1 s.
TEST(FastDdsInterop, AFastDdsClientAtDefaultLimitsGetsEveryLoggerReplyAfterLogdStopsARecording) {
  Mesh mesh(143);
  std::filesystem::create_directories(mesh.dir() / "logs");
  auto logd = mesh.start("fivebar-logd", {"--dir", (mesh.dir() / "logs").string()}, "logd");
  ASSERT_TRUE(logd->wait_for_log("ready: instance")) << logd->log_text();
  constexpr int kCalls = 15;  // more than the 10 instances; STOP: the first stops the recording,
                              // the others are refused (nothing recording)
  const CommandResult result = call_through_fastdds(mesh, "logger", kCalls);
  EXPECT_EQ(result.exit_code, 0) << result.err << logd->log_text();
  EXPECT_NE(result.err.find(answered(kCalls, "logger command")), std::string::npos) << result.err;
  EXPECT_NE(logd->log_text().find("from fastdds-client: accepted"), std::string::npos)
      << "the first STOP ended a recording\n"
      << logd->log_text();
  EXPECT_EQ(logd->stop(), 0);
}

/// `fivebar security ARGS`, which must succeed.
nlohmann::json security(const std::string& args) {
  const CommandResult result = run_command(std::string(FIVEBAR_CLI) + " security " + args, 60);
  EXPECT_EQ(result.exit_code, 0) << args << "\n" << result.out << result.err;
  return args.ends_with("--json") && result.exit_code == 0 ? nlohmann::json::parse(result.out)
                                                           : nlohmann::json{};
}

// DDS Security between vendors (issue 19). The participant with the lower GUID begins the
// handshake, and DDS Security derives a secured participant's GUID prefix from its certificate's
// subject (`fivebar security show` prints it). Fast DDS 2.9 begins with DH+MODP-2048-256 and a
// public key that Cyclone 0.10 cannot read (cyclonedds#1547, Fast-DDS#3802); Cyclone begins with
// ECDH, which Fast DDS answers. So a Fast DDS client plans and commands through each service whose
// prefix is below its own, and with a service above it no handshake completes.
TEST(FastDdsInterop, AFastDdsClientWithALabIdentityWorksWithTheServicesBelowItsGuidPrefix) {
  Mesh mesh(136);
  const auto lab = mesh.dir() / "lab";
  security("init " + lab.string() + " --lab interop --days 2 --domains 136");
  const std::string base = " --base " FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml";
  for (const char* service : {"envd", "plannerd", "execd"})
    security("add " + lab.string() + " " + service + " --role " + service + base);
  constexpr int kCandidates = 12;  // operator identities, each prefix above both with odds 1 in 3
  for (int i = 0; i < kCandidates; ++i)
    security("add " + lab.string() + " fastdds-" + std::to_string(i) + " --role operator" + base);
  std::map<std::string, std::string> prefix;
  const nlohmann::json shown = security("show " + lab.string() + " --json");
  for (const auto& identity : shown.at("identities"))
    prefix[identity.at("name").get<std::string>()] = identity.at("guid_prefix").get<std::string>();
  std::string above;  // above plannerd and execd: they begin the handshakes
  std::string below;  // below plannerd: the client begins it
  for (int i = 0; i < kCandidates; ++i) {
    const std::string name = "fastdds-" + std::to_string(i);
    if (above.empty() && prefix[name] > prefix["plannerd"] && prefix[name] > prefix["execd"])
      above = name;
    if (below.empty() && prefix[name] < prefix["plannerd"]) below = name;
  }
  ASSERT_FALSE(above.empty() || below.empty())
      << "plannerd " << prefix["plannerd"] << ", execd " << prefix["execd"];

  const auto identity = [&](const std::string& name) {
    return std::vector<std::string>{"--security", (lab / "identities" / name).string()};
  };
  auto envd = mesh.envd(identity("envd"));
  std::vector<std::string> planner_args = identity("plannerd");
  planner_args.insert(planner_args.end(), {"--settle", "0.2"});
  auto plannerd = mesh.plannerd(planner_args);
  auto execd = mesh.execd(identity("execd"));
  // Secured, a lost handshake or crypto-token message is sent again 1 s to ~20 s later: of 58
  // secured matches with four copies of this test at once on 2 cores, 47 took 0.1-0.3 s, 12 took
  // 1.1-2.2 s and 2 took 19 s (the client prints each); the calls wait for up to 60 s.
  const std::string waiting = " --match-timeout 60";
  const auto as = [&](const std::string& name) {
    return " --security " + (lab / "identities" / name).string();
  };
  const std::string move2 = " --start 2.6851336860202,3.131564468392616 --goal 0.15,0.225";
  const CommandResult plans = call_through_fastdds(mesh, "plan", 3, move2 + waiting + as(above));
  EXPECT_EQ(plans.exit_code, 0) << plans.err << plannerd->log_text();
  EXPECT_NE(plans.err.find(answered(3, "plan call")), std::string::npos) << plans.err;
  const CommandResult commands = call_through_fastdds(mesh, "execution", 4, waiting + as(above));
  EXPECT_EQ(commands.exit_code, 0) << commands.err << execd->log_text();
  const CommandResult monitor = call_through_fastdds(mesh, "monitor", 100, waiting + as(above));
  EXPECT_EQ(monitor.exit_code, 0) << monitor.err;

  const CommandResult refused =
      call_through_fastdds(mesh, "plan", 1, move2 + " --match-timeout 3" + as(below));
  EXPECT_EQ(refused.exit_code, 3) << refused.err;
  EXPECT_NE(plannerd->log_text().find("Begin handshake reply failed"), std::string::npos)
      << plannerd->log_text();
  EXPECT_EQ(execd->stop(), 0);
  EXPECT_EQ(plannerd->stop(), 0);
  EXPECT_EQ(envd->stop(), 0);
}

}  // namespace
}  // namespace fivebar::test
