// fivebar-execd as a real process on loopback, driven by the CLI and by a raw DDS client
// (DESIGN.md §7). Domains 200-209, 146, 151-152, 72; control ownership 130-134; the playback
// drive 75; a robot file with friction 92.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include <unistd.h>

#include "../../unit/control/control_support.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/drives/recorded_run.hpp"
#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/wire/execution.hpp"
#include "mesh_fixture.hpp"
#include "run_logs.hpp"
#include "sanitizers.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace fivebar::test {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
const Joints kAway = kHome + Joints(0.5, 0.5);

const dynamics::DynamicModel& model() {
  static const dynamics::DynamicModel dextar(model::dextar());
  return dextar;
}

trajectory::Trajectory move(const Joints& from, const Joints& to, double acceleration = 150.0) {
  return straight(from, to, acceleration, model());
}

/// A move then a rest of `seconds` at its end.
trajectory::Trajectory move_and_rest(const Joints& from, const Joints& to, double seconds) {
  trajectory::Trajectory t = move(from, to);
  append(t, pause(to, seconds));
  return t;
}

/// The table-26 move, built as the control tests build it (checked with their friction estimate).
const trajectory::Trajectory& table26_move() {
  static const trajectory::Trajectory move = [] {
    ControllerOptions identified;
    identified.friction.viscous = Vec2(0.04, 0.04);
    const Supervisor checker(model(), identified, SupervisorConfig{}, encoders_of(PlantOptions{}));
    return table26(checker);
  }();
  return move;
}

/// Writes a trajectory in the format of `fivebar plan --json` (a NaN is written as null).
std::string write_plan(const Mesh& mesh, const std::string& name, const trajectory::Trajectory& t) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : t.points) {
    points.push_back({{"t", p.time},
                      {"q", {p.position[0], p.position[1]}},
                      {"qd", {p.velocity[0], p.velocity[1]}},
                      {"qdd", {p.acceleration[0], p.acceleration[1]}},
                      {"tau", {p.effort[0], p.effort[1]}}});
  }
  const auto path = mesh.dir() / (name + ".json");
  std::ofstream(path) << nlohmann::json{{"status", "ok"}, {"points", points}}.dump();
  return path.string();
}

/// `fivebar COMMAND --json` in the mesh's domain: exit code and its JSON.
std::pair<int, nlohmann::json> cli_json(const Mesh& mesh, const std::string& command,
                                        int limit = 60) {
  const CommandResult result = run_command(mesh.cli(command + " --json"), limit);
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(result.out);
  } catch (const std::exception&) {
    ADD_FAILURE() << command << ": not JSON: " << result.out << result.err;
  }
  return {result.exit_code, document};
}

/// Every joint state execd publishes at the loop rate, for a while.
struct JointStates {
  std::vector<fivebar_JointState> samples;

  JointStates(const dds::Participant& participant, double seconds) {
    take_for<fivebar_JointState>(participant, fivebar_topic_names_JOINT_STATE,
                                 dds::reader_qos(dds::Profile::State).keep_last(4096), seconds,
                                 [&](const fivebar_JointState& s) {
                                   samples.push_back(s);
                                   return false;
                                 });
  }
  double max_effort() const {
    double largest = 0.0;
    for (const auto& s : samples)
      largest = std::max({largest, std::abs(s.effort[0]), std::abs(s.effort[1])});
    return largest;
  }
  bool all_in(fivebar_ExecutionState state) const {
    return std::all_of(samples.begin(), samples.end(),
                       [&](const auto& s) { return s.state == state; });
  }
};

double degrees(const nlohmann::json& radians) {
  return radians.get<double>() * 180.0 / std::numbers::pi;
}

/// The table-26 move through `fivebar execute --trajectory`; max tracking error [deg] of q1, q3.
std::array<double, 2> execute_table26(const Mesh& mesh) {
  const std::string file = write_plan(mesh, "table26", table26_move());
  const auto [code, result] = cli_json(mesh, "execute --trajectory " + file, 60);
  EXPECT_EQ(code, 0) << result.dump();
  EXPECT_EQ(result["result"], "succeeded") << result.dump();
  EXPECT_NEAR(result["duration"].get<double>(), table26_move().duration(), 0.01);
  return {degrees(result["max_tracking_error"][0]), degrees(result["max_tracking_error"][1])};
}

/// `fivebar execute --trajectory FILE --repeat` as a process of its own (it runs until stopped).
std::unique_ptr<ServiceProcess> repeat_in_background(const Mesh& mesh, const std::string& file,
                                                     const std::string& name = "repeat") {
  return std::make_unique<ServiceProcess>(
      FIVEBAR_CLI,
      std::vector<std::string>{"execute", "--trajectory", file, "--repeat", "--json", "--domain",
                               std::to_string(mesh.domain())},
      mesh.dir() / (name + ".log"));
}

TEST(Execution, Table26MoveWithAPerfectModelTracksWithinAHundredthOfADegree) {
  Mesh mesh(200);
  auto execd = mesh.execd({"--encoder-counts", "16777216"});
  const auto error = execute_table26(mesh);
  RecordProperty("max_error_q1_deg", std::to_string(error[0]));
  RecordProperty("max_error_q3_deg", std::to_string(error[1]));
  std::printf("table 26 through fivebar-execd, perfect model: max tracking error %.5f %.5f deg\n",
              error[0], error[1]);
  EXPECT_LT(std::max(error[0], error[1]), 0.01);
  EXPECT_GT(std::min(error[0], error[1]), 0.0);
  EXPECT_NE(execd->log_text().find("succeeded after"), std::string::npos);
}

TEST(Execution, Table26MoveWithMismatchFrictionAndQuantizationStaysUnderTheThesisFigure) {
  Mesh mesh(201);
  auto execd =
      mesh.execd({"--mass-scale", "1.1", "--inertia-scale", "1.1", "--viscous-friction", "0.05",
                  "--coulomb-friction", "0.3", "--encoder-counts", "131072", "--encoder-noise",
                  "0.5", "--seed", "7", "--viscous-compensation", "0.04"});
  const auto error = execute_table26(mesh);
  RecordProperty("max_error_q1_deg", std::to_string(error[0]));
  RecordProperty("max_error_q3_deg", std::to_string(error[1]));
  std::printf(
      "table 26 through fivebar-execd, 10 %% mismatch + friction + quantization: max tracking "
      "error "
      "%.4f %.4f deg\n",
      error[0], error[1]);
  EXPECT_LT(std::max(error[0], error[1]), 0.7);
  EXPECT_GT(std::max(error[0], error[1]), 0.05);  // the mismatch options did reach the plant
}

/// The straight joint-space line from home to (85, -180) mm -+, which meets interferences,
/// sampled without the dynamics (as a faulty planner might send it).
trajectory::Trajectory through_an_interference() {
  const Joints goal = *kinematics::FiveBar(model::dextar())
                           .inverse(Vec2(0.085, -0.180), model::WorkingMode::MinusPlus);
  const trajectory::StraightLine line(kHome, goal, {52.0, 240.0, 60000.0},
                                      trajectory::StraightLine::Shape::Smoothed);
  trajectory::Trajectory t;
  const auto steps = static_cast<int>(std::ceil(line.duration() / kPeriod));
  for (int k = 0; k <= steps; ++k) {
    const double time = k == steps ? line.duration() : k * kPeriod;
    const auto state = line.at(time);
    t.points.push_back({time, state.position, state.velocity, state.acceleration, Vec2::Zero()});
  }
  return t;
}

// Found by tests/fuzz/trajectory_json: a number too large for a double escaped load_trajectory as
// nlohmann's out_of_range, reported as "internal error" with exit status 1 and no file name.
TEST(Execution, TrajectoryFileWithANumberOverflowIsAUsageErrorNamingTheFile) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("fivebar_number_overflow_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << R"({"points": [{"t": 1.85663E1986441655}]})";
  const CommandResult result =
      run_command(std::string(FIVEBAR_CLI) + " execute --trajectory " + file.string());
  std::filesystem::remove(file);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(file.string() + "' is not JSON"), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find("internal error"), std::string::npos) << result.err;
}

TEST(Execution, UnsafeTrajectoriesAreRejectedWithTheirReasonBeforeAnyTorque) {
  Mesh mesh(202);
  auto execd = mesh.execd();
  const trajectory::Trajectory good = move(kHome, kAway);
  const std::size_t mid = good.points.size() / 2;
  trajectory::Trajectory jump = good;
  jump.points[mid].velocity += Vec2(5.0, 0.0);
  trajectory::Trajectory nan = good;
  nan.points[mid].acceleration[0] = std::nan("");
  const std::vector<std::tuple<std::string, trajectory::Trajectory, std::string>> cases{
      {"velocity_jump", jump, "jump between samples"},
      {"far_start", move(kAway, kHome), "the start is not the robot's position modulo 2 pi"},
      {"interference", through_an_interference(), "blocked configuration"},
      {"torque", move(kHome, kAway, 1000.0), "torque above the limit"},
      {"nan", nan, "not a finite number"},
  };
  for (const auto& [name, trajectory, reason] : cases) {
    const auto [code, result] =
        cli_json(mesh, "execute --trajectory " + write_plan(mesh, name, trajectory));
    EXPECT_EQ(code, 1) << name;
    EXPECT_EQ(result["result"], "rejected") << name;
    EXPECT_NE(result["message"].get<std::string>().find(reason), std::string::npos)
        << name << ": " << result;
  }
  // A foreign client on the wire gets the same answer.
  dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck> client(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}, "foreign");
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(nan.points, command->points);
  dds::Sample<fivebar_ExecutionAck> ack;
  ASSERT_TRUE(client.call(*command, ack, {.attempt_timeout = DDS_SECS(5)}).ok());
  EXPECT_FALSE(ack->accepted);
  EXPECT_EQ(dds::view(ack->robot_id), "dextar");
  EXPECT_NE(dds::view(ack->reason).find("not a finite number"), std::string::npos)
      << dds::view(ack->reason);

  // No torque ever: the robot idles where it started, its joint state published at the loop rate.
  const JointStates states(mesh.participant(), 0.3);
  ASSERT_GT(states.samples.size(), 20u);
  EXPECT_EQ(states.max_effort(), 0.0);
  EXPECT_TRUE(states.all_in(fivebar_STATE_IDLE));
  const auto& first = states.samples.front();
  const auto& last = states.samples.back();
  EXPECT_GE(2 * states.samples.size(),
            last.sequence_number - first.sequence_number);  // not decimated
  EXPECT_LT(std::abs(last.position[0] - kHome[0]) + std::abs(last.position[1] - kHome[1]), 1e-4);
  EXPECT_EQ(last.working_mode, fivebar_WM_MINUS_PLUS);

  // Any number of monitors: two at once, one snapshot each.
  auto text =
      std::async(std::launch::async, [&] { return run_command(mesh.cli("monitor --once"), 30); });
  const auto [code, snapshot] = cli_json(mesh, "monitor --once");
  const CommandResult shown = text.get();
  EXPECT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_NE(shown.out.find("robot dextar  state IDLE"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("loop  1.000 ms"), std::string::npos) << shown.out;
  ASSERT_EQ(code, 0);
  ASSERT_EQ(snapshot["robots"].size(), 1u);
  EXPECT_EQ(snapshot["robots"][0]["state"], "IDLE");
  EXPECT_NEAR(snapshot["robots"][0]["q"][0].get<double>(), kHome[0], 1e-4);
  EXPECT_GT(snapshot["robots"][0]["timing"]["cycles"].get<double>(), 100.0);
  // The replay partition holds nothing live.
  const CommandResult replay =
      run_command(mesh.cli("monitor --once --partition replay --wait 1"), 30);
  EXPECT_EQ(replay.exit_code, 1);
  EXPECT_NE(replay.err.find("no robot state"), std::string::npos) << replay.err;
}

/// An EXECUTE of `points` from a raw client; its ack.
dds::Sample<fivebar_ExecutionAck> execute_raw(
    const Mesh& mesh, const std::vector<trajectory::TrajectoryPoint>& points) {
  dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck> client(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}, "raw");
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(points, command->points);
  dds::Sample<fivebar_ExecutionAck> ack;
  EXPECT_TRUE(client.call(*command, ack, {.attempt_timeout = DDS_SECS(30)}).ok());
  return ack;
}

/// The robot idles where it started, no torque, no execution ever started.
void expect_untouched(const Mesh& mesh) {
  const JointStates states(mesh.participant(), 0.3);
  ASSERT_GT(states.samples.size(), 20u);
  EXPECT_TRUE(states.all_in(fivebar_STATE_IDLE));
  EXPECT_EQ(states.max_effort(), 0.0);
  const auto [code, snapshot] = cli_json(mesh, "monitor --once");
  ASSERT_EQ(code, 0);
  EXPECT_EQ(snapshot["robots"][0]["state"], "IDLE");
  EXPECT_EQ(snapshot["robots"][0]["last_result"], "none") << snapshot;
}

// Issue 18: an EXECUTE of 1,000,000 points (1000 s at rest) was accepted and took execd from 126
// to 350 MB. It is refused on its length, before its points are copied.
TEST(Execution, AnExecuteOfAMillionPointsIsRefused) {
  Mesh mesh(206);
  auto execd = mesh.execd();
  // ThreadSanitizer's shadow of 1,000,000 points (72 MB in each process) took 20 minutes here.
  const std::size_t count = kThreadSanitizer ? 200'000 : 1'000'000;
  std::vector<trajectory::TrajectoryPoint> resting(count);
  for (std::size_t i = 0; i < resting.size(); ++i)
    resting[i] = {1e-3 * static_cast<double>(i), kHome};
  const auto ack = execute_raw(mesh, resting);
  EXPECT_FALSE(ack->accepted);
  EXPECT_EQ(dds::view(ack->reason), std::to_string(count) +
                                        " points: above the cap of 120001 points "
                                        "(MAX_TRAJECTORY_POINTS)");
  expect_untouched(mesh);
  // At the cap it runs: a move then a rest, cut to 120,001 points.
  trajectory::Trajectory longest = move(kHome, kAway);
  append(longest, pause(kAway, 121.0));
  longest.points.resize(120'001);
  EXPECT_TRUE(execute_raw(mesh, longest.points)->accepted);
}

// Issue 18: a trajectory file starting at -1 s or +1 s was accepted, and a file of 2 M points took
// the CLI 2 GB before a DDS timeout. The CLI refuses them (exit 2, nothing sent), execd too.
TEST(Execution, ATrajectoryStartingAtMinusOneSecondIsRefused) {
  Mesh mesh(207);
  auto execd = mesh.execd();
  for (const double start : {-1.0, 1.0}) {
    trajectory::Trajectory shifted = move(kHome, kAway);
    for (auto& p : shifted.points) p.time += start;
    const CommandResult cli =
        run_command(mesh.cli("execute --trajectory " + write_plan(mesh, "shifted", shifted)));
    EXPECT_EQ(cli.exit_code, 2) << cli.out << cli.err;
    EXPECT_NE(cli.err.find("points[0].t is " + std::to_string(start) +
                           " s: a trajectory starts at t = 0"),
              std::string::npos)
        << cli.err;
    const auto ack = execute_raw(mesh, shifted.points);
    EXPECT_FALSE(ack->accepted);
    EXPECT_NE(dds::view(ack->reason)
                  .find("the first sample's time is not 0 (sample 0: " +
                        std::string(start < 0 ? "-1" : "1")),
              std::string_view::npos)
        << dds::view(ack->reason);
  }
  // More points than the cap, refused while the file is read.
  trajectory::Trajectory too_many = move(kHome, kAway);
  append(too_many, pause(kAway, 121.0));
  const CommandResult many =
      run_command(mesh.cli("execute --trajectory " + write_plan(mesh, "many", too_many)));
  EXPECT_EQ(many.exit_code, 2) << many.out << many.err;
  EXPECT_NE(many.err.find(
                "\"points\" has more than 120001 points: above the cap (MAX_TRAJECTORY_POINTS)"),
            std::string::npos)
      << many.err;
  // A file of 2 GB (sparse) is refused before it is read.
  const auto huge = mesh.dir() / "huge.json";
  std::ofstream(huge) << "{\"points\": [";
  std::filesystem::resize_file(huge, std::uintmax_t{2} << 30);
  const CommandResult big = run_command(mesh.cli("execute --trajectory " + huge.string()));
  EXPECT_EQ(big.exit_code, 2) << big.out << big.err;
  EXPECT_NE(big.err.find("is 2147483648 bytes: above the cap of 64 MiB for a trajectory file"),
            std::string::npos)
      << big.err;
  expect_untouched(mesh);
}

TEST(Execution, WeakDrivesFaultWithTheTorqueOffAndResetReturnsToIdle) {
  Mesh mesh(203);
  auto execd = mesh.execd({"--drive-torque-limit", "2"});  // far below what the move takes
  const auto [code, result] =
      cli_json(mesh, "execute --trajectory " + write_plan(mesh, "fast", move(kHome, kAway)));
  EXPECT_EQ(code, 1);
  EXPECT_EQ(result["result"], "fault") << result;
  EXPECT_NE(result["message"].get<std::string>().find("tracking error above the cutoff"),
            std::string::npos);
  EXPECT_GT(std::max(result["max_tracking_error"][0].get<double>(),
                     result["max_tracking_error"][1].get<double>()),
            0.0873);
  const JointStates faulted(mesh.participant(), 0.2);
  ASSERT_FALSE(faulted.samples.empty());
  EXPECT_TRUE(faulted.all_in(fivebar_STATE_FAULT));
  EXPECT_EQ(faulted.max_effort(), 0.0);
  const auto [hold_code, hold] = cli_json(mesh, "hold");
  EXPECT_EQ(hold_code, 1);
  EXPECT_EQ(hold["reason"], "the executor is in FAULT: send reset first");
  const auto [reset_code, reset] = cli_json(mesh, "reset");
  EXPECT_EQ(reset_code, 0);
  EXPECT_EQ(reset["accepted"], true);
  const auto [monitor_code, snapshot] = cli_json(mesh, "monitor --once");
  EXPECT_EQ(snapshot["robots"][0]["state"], "IDLE");
  EXPECT_EQ(snapshot["robots"][0]["last_result"], "fault");
}

TEST(Execution, BusyIsRejectedUnlessPreemptingStopAbortsAndSigtermStopsCleanly) {
  Mesh mesh(204);
  auto execd = mesh.execd();
  const trajectory::Trajectory first = move_and_rest(kHome, kAway, 4.0);
  const auto [code, accepted] =
      cli_json(mesh, "execute --no-wait --trajectory " + write_plan(mesh, "first", first));
  ASSERT_EQ(code, 0);
  const auto first_id = accepted["command_id"].get<std::uint64_t>();
  // Busy: refused without preempt.
  const std::string back = write_plan(mesh, "back", move(kAway, kHome));
  const auto [busy_code, busy] = cli_json(mesh, "execute --trajectory " + back);
  EXPECT_EQ(busy_code, 1);
  EXPECT_EQ(busy["result"], "rejected");
  EXPECT_NE(busy["message"].get<std::string>().find("busy: command " + std::to_string(first_id)),
            std::string::npos)
      << busy;
  // Once the first rests at kAway, a preempting execute from there replaces it.
  const double moving = move(kHome, kAway).duration();
  ASSERT_TRUE(wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    return s.active_command_id == first_id && s.elapsed > moving + 0.1;
  }));
  const auto [preempt_code, preempted] = cli_json(mesh, "execute --preempt --trajectory " + back);
  EXPECT_EQ(preempt_code, 0) << preempted;
  EXPECT_EQ(preempted["result"], "succeeded");
  EXPECT_TRUE(execd->wait_for_log("command " + std::to_string(first_id)));
  EXPECT_NE(execd->log_text().find("aborted after"), std::string::npos);
  EXPECT_NE(execd->log_text().find("preempted by command " + preempted["command_id"].dump()),
            std::string::npos)
      << execd->log_text();

  // stop: the running one is brought to rest and ends aborted.
  const auto [again_code, again] =
      cli_json(mesh, "execute --no-wait --trajectory " + write_plan(mesh, "again", first));
  ASSERT_EQ(again_code, 0) << again;
  const auto again_id = again["command_id"].get<std::uint64_t>();
  const auto [stop_code, stop] = cli_json(mesh, "stop");
  EXPECT_EQ(stop_code, 0);
  EXPECT_EQ(stop["accepted"], true);
  EXPECT_TRUE(wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    return s.last_command_id == again_id && s.last_result == fivebar_RESULT_ABORTED &&
           std::string_view(s.message).find("stopped by command") != std::string_view::npos;
  }));

  // SIGTERM while a repeated execution runs: brought to rest, drives off, exit status 0. It loops
  // from where the stop left the robot (on the line from kHome to kAway).
  const auto [where_code, where] = cli_json(mesh, "monitor --once");
  ASSERT_EQ(where_code, 0);
  const Joints here(where["robots"][0]["q"][0].get<double>(),
                    where["robots"][0]["q"][1].get<double>());
  trajectory::Trajectory loop = move(here, kHome);
  append(loop, move(kHome, here));
  const std::string loop_file = write_plan(mesh, "loop", loop);
  EXPECT_EQ(
      run_command(mesh.cli("execute --no-wait --repeat --trajectory " + loop_file), 30).exit_code,
      2);
  auto looping = repeat_in_background(mesh, loop_file);
  EXPECT_TRUE(wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    return s.active_command_id != 0 && s.elapsed > 1.5 * loop.duration();
  }));
  EXPECT_EQ(execd->stop(), 0);
  EXPECT_NE(execd->log_text().find("fivebar-execd is stopping: drives off"), std::string::npos)
      << execd->log_text();
  EXPECT_NE(execd->log_text().find("drives off; control loop stopped"), std::string::npos);
}

TEST(Execution, ARobotFileWithFrictionIsPlannedForAndRunWithItsFriction) {
  // Issue 24: the motors' friction of the robot file is in plannerd's torque limits, in execd's
  // plant and in its controller's compensation.
  Mesh mesh(92);
  model::RobotModel robot = model::dextar();
  robot.friction.viscous = {0.05, 0.05};
  robot.friction.coulomb = {0.3, 0.3};
  const std::string file = (mesh.dir() / "dextar_friction.yaml").string();
  model::save_robot(robot, file);
  auto envd = mesh.envd({"--robot", file});
  auto plannerd = mesh.plannerd({"--robot", file});
  auto execd = mesh.execd({"--robot", file, "--encoder-counts", "16777216"});
  const auto [plan_code, plan] = cli_json(mesh, "plan --from-current --goal 50,300 --mm");
  ASSERT_EQ(plan_code, 0) << plan;
  ASSERT_EQ(plan["status"], "ok") << plan;
  // Every sample within the limit for the stored torque plus the friction.
  const dynamics::Friction friction = dynamics::Friction::of(robot.friction);
  double peak = 0.0;
  for (const auto& p : plan["points"]) {
    const Vec2 qd(p["qd"][0].get<double>(), p["qd"][1].get<double>());
    const Vec2 tau(p["tau"][0].get<double>(), p["tau"][1].get<double>());
    peak = std::max(peak, (tau + friction.torque(qd)).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(peak, robot.planning.max_torque * (1.0 + 1e-6));

  /// execute --goal 50,300 mm from the home of a fresh execd; its max tracking error [deg].
  const auto execute = [&] {
    const auto [code, result] = cli_json(mesh, "execute --goal 50,300 --mm");
    EXPECT_EQ(code, 0) << result;
    EXPECT_EQ(result["result"], "succeeded") << result;
    return std::max(degrees(result["max_tracking_error"][0]),
                    degrees(result["max_tracking_error"][1]));
  };
  // As small as on the frictionless robot (ExecuteGoalPlansFromWhereTheRobotIsAndRunsIt): the
  // controller compensates the plant's friction...
  const double compensated = execute();
  execd.reset();
  // ... which it does not when told to compensate none: the PID alone lags behind it.
  execd = mesh.execd({"--robot", file, "--encoder-counts", "16777216", "--viscous-compensation",
                      "0", "--coulomb-compensation", "0"},
                     "execd-uncompensated");
  const double uncompensated = execute();
  std::printf(
      "execute --goal with friction in the robot file: max tracking error %.4f deg, "
      "%.4f deg without compensation\n",
      compensated, uncompensated);
  EXPECT_LT(compensated, 0.2);
  EXPECT_LT(compensated, uncompensated);
}

TEST(Execution, ExecuteGoalPlansFromWhereTheRobotIsAndRunsIt) {
  Mesh mesh(205);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd();
  // Start the robot one turn away on q1: the plan starts where it is, modulo 2 pi.
  auto execd = mesh.execd(
      {"--initial-joints", std::to_string(kHome[0] + kTwoPi) + "," + std::to_string(kHome[1])});
  const auto [plan_code, plan] = cli_json(mesh, "plan --from-current --goal 50,300 --mm");
  ASSERT_EQ(plan_code, 0) << plan;
  EXPECT_EQ(plan["status"], "ok");
  EXPECT_NEAR(plan["points"][0]["q"][0].get<double>(), kHome[0] + kTwoPi, 1e-4);
  EXPECT_NEAR(plan["points"][0]["q"][1].get<double>(), kHome[1], 1e-4);

  // A client of the wire contract asks the planner for the same: start_from_current.
  PlanClient planner(mesh.participant(), plan_endpoints());
  auto request = plan_request(Joints::Zero(), Vec2(0.050, 0.300));
  request->start_from_current = true;
  dds::Sample<fivebar_PlanResponse> response;
  ASSERT_TRUE(planner.call(*request, response, {.attempt_timeout = DDS_SECS(20)}).ok());
  ASSERT_EQ(response->status, fivebar_PLAN_OK) << dds::view(response->message);
  EXPECT_NEAR(response->points._buffer[0].position[0], kHome[0] + kTwoPi, 1e-4);
  EXPECT_NEAR(response->points._buffer[0].position[1], kHome[1], 1e-4);

  const auto [code, result] = cli_json(mesh, "execute --goal 50,300 --mm");
  ASSERT_EQ(code, 0) << result;
  EXPECT_EQ(result["result"], "succeeded");
  EXPECT_EQ(result["robot"], "dextar");
  EXPECT_GT(result["duration"].get<double>(), 0.0);
  // AUTO plans time-optimal (issue 5): full torque, acceleration steps between the 1 ms samples,
  // so the perfect-model error is larger than on smooth splines (measured 0.08 deg).
  EXPECT_LT(
      std::max(degrees(result["max_tracking_error"][0]), degrees(result["max_tracking_error"][1])),
      0.2);
  const auto [monitor_code, snapshot] = cli_json(mesh, "monitor --once");
  ASSERT_EQ(monitor_code, 0);
  const auto& robot = snapshot["robots"][0];
  EXPECT_EQ(robot["state"], "HOLDING");
  const auto reached = kinematics::FiveBar(model::dextar())
                           .direct({robot["q"][0].get<double>(), robot["q"][1].get<double>()});
  ASSERT_TRUE(reached.has_value());
  EXPECT_LT((*reached - Vec2(0.050, 0.300)).norm(), 1e-4);

  // The thesis's 150 mm circle (7.2.6), planned by plannerd from where the robot is and run.
  const auto [to_circle_code, to_circle] =
      cli_json(mesh, "execute --goal -155,-70 --mm --goal-mode -+");
  ASSERT_EQ(to_circle_code, 0) << to_circle;
  const auto [circle_code, circle] = cli_json(mesh, "execute --circle -230,-70,75 --mm");
  ASSERT_EQ(circle_code, 0) << circle;
  EXPECT_EQ(circle["result"], "succeeded");
  EXPECT_GT(circle["duration"].get<double>(), 0.2);
  const auto [circle_plan_code, circle_plan] =
      cli_json(mesh, "plan --from-current --circle -230,-70,75 --mm");
  ASSERT_EQ(circle_plan_code, 0) << circle_plan;
  EXPECT_EQ(circle_plan["method"], "cartesian");
  EXPECT_EQ(circle_plan["start_mode"], "-+");
  for (const char* bad :
       {"execute --circle 1,2 --mm", "execute --circle -230,-70,75 --goal 0,300 --mm",
        "plan --from-current --circle -230,-70,-5 --mm"}) {
    const CommandResult refused = run_command(mesh.cli(bad), 60);
    EXPECT_EQ(refused.exit_code, 2) << bad << ": " << refused.out;
    EXPECT_NE(refused.err.find("--circle"), std::string::npos) << bad << ": " << refused.err;
  }

  // A goal the planner refuses: nothing runs, the answer says why.
  const auto [far_code, far] = cli_json(mesh, "execute --goal 0,500 --mm");
  EXPECT_EQ(far_code, 1);
  EXPECT_EQ(far["result"], "rejected");
  EXPECT_NE(far["message"].get<std::string>().find("plan unreachable"), std::string::npos) << far;
}

// An `execute` whose ack was lost waited for its attempt timeout ("no reply ... 2 attempts of 8 s")
// although a restarted execd was there within about a second (issue 18): the client resends the
// same command id once the executors change, and the new one answers it.
TEST(Execution, AnExecuteWhoseAckIsLostIsAnsweredByARestartedExecdBeforeTheAttemptTimeout) {
  Mesh mesh(146);
  auto execd = mesh.execd();
  SentSpy<fivebar_ExecutionCommand> sent(mesh.participant(), fivebar_topic_names_EXECUTION_COMMAND);
  dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck> client(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}});
  ASSERT_TRUE(client.wait_for_server(DDS_SECS(10)));
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(move(kHome, kAway).points, command->points);
  freeze(*execd);  // takes the command, never acks it
  dds::Sample<fivebar_ExecutionAck> ack;
  dds::CallResult result;
  std::thread calling([&] {
    result = client.call(*command, ack, {.attempt_timeout = DDS_SECS(8), .attempts = 2});
  });
  ASSERT_TRUE(sent.wait_for_one());
  execd->kill();
  auto restarted = mesh.execd({}, "execd_restarted");
  calling.join();
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.attempts, 1) << "acked after the 8 s attempt timeout";
  EXPECT_GE(result.resends, 1);
  EXPECT_EQ(ack->command_id, command->command_id);
  EXPECT_TRUE(ack->accepted) << dds::view(ack->reason);
  EXPECT_EQ(restarted->stop(), 0);
}

// A restarted execd took a command that reached it as it started, before its control loop had
// reported once, and refused it: "the robot's position is not known yet" (issue 18, seen in CI
// under load). A client sends commands every 2 ms from before execd starts, eight starts in a row;
// before the fix one run of this test in three saw the refusal here.
TEST(Execution, ACommandInTheReaderOfAStartingExecdIsDecidedFromTheRobotsPosition) {
  Mesh mesh(72);
  dds::Topic<fivebar_ExecutionCommand> command_topic(mesh.participant(),
                                                     fivebar_topic_names_EXECUTION_COMMAND);
  dds::Topic<fivebar_ExecutionAck> ack_topic(mesh.participant(), fivebar_topic_names_EXECUTION_ACK);
  dds::Writer<fivebar_ExecutionCommand> commands(mesh.participant(), command_topic,
                                                 dds::writer_qos(dds::Profile::Command));
  dds::Reader<fivebar_ExecutionAck> acks(mesh.participant(), ack_topic,
                                         dds::reader_qos(dds::Profile::Command));
  dds::SampleBuffer<fivebar_ExecutionAck> buffer(256);
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(move(kHome, kAway).points, command->points);
  for (int start = 0; start < 8; ++start) {
    SCOPED_TRACE("execd start " + std::to_string(start));
    const std::string client = "starting-execd-" + std::to_string(start);
    ASSERT_TRUE(dds::set_string(command->client_id, client));
    std::atomic<bool> answered{false};
    std::thread sending([&] {
      for (std::uint64_t id = 1; id <= 5'000 && !answered; ++id) {  // 10 s at most
        command->command_id = id;
        static_cast<void>(commands.write(*command));
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    auto execd = mesh.execd({}, "execd_" + std::to_string(start));
    int accepted = 0;
    for (int wait = 0; wait < 100 && accepted == 0; ++wait) {  // 10 s at most
      if (!acks.wait_for_data(DDS_MSECS(100))) continue;
      const auto taken = acks.take(buffer);
      for (std::size_t k = 0; k < taken.count; ++k) {
        if (!buffer.valid(k) || dds::view(buffer[k].client_id) != client) continue;
        answered = true;
        if (buffer[k].accepted) ++accepted;
        EXPECT_EQ(dds::view(buffer[k].reason).find("not known"), std::string_view::npos)
            << dds::view(buffer[k].reason);
      }
    }
    answered = true;
    sending.join();
    EXPECT_GE(accepted, 1);
    EXPECT_EQ(execd->stop(), 0);
  }
}

/// The first status of a running execution (the CLI process's) past `elapsed` [s] along.
std::optional<fivebar_ExecutionStatus> running_for(const Mesh& mesh, double elapsed) {
  std::optional<fivebar_ExecutionStatus> seen;
  wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    if (s.active_command_id == 0 || s.elapsed <= elapsed) return false;
    seen = s;
    return true;
  });
  return seen;
}

/// The status that reports the end of execution (client_id, command_id), waited for up to
/// `seconds`.
std::optional<fivebar_ExecutionStatus> end_of(const Mesh& mesh,
                                              const fivebar_ExecutionStatus& running,
                                              double seconds) {
  std::optional<fivebar_ExecutionStatus> seen;
  wait_for_status(
      mesh.participant(),
      [&](const fivebar_ExecutionStatus& s) {
        if (s.last_command_id != running.active_command_id ||
            std::string_view(s.last_client_id) != std::string_view(running.active_client_id) ||
            s.last_result == fivebar_RESULT_NONE) {
          return false;
        }
        seen = s;
        return true;
      },
      seconds);
  return seen;
}

TEST(Execution, ARepeatMotionEndsWhenItsClientDies) {
  Mesh mesh(151);
  auto execd = mesh.execd();
  // One pass: out to kAway, a rest there, back home (0.87 s).
  trajectory::Trajectory pass = move_and_rest(kHome, kAway, 0.5);
  append(pass, move(kAway, kHome));
  const std::string file = write_plan(mesh, "pass", pass);
  auto client = repeat_in_background(mesh, file);
  // Killed in its second pass, the loop runs to the end of a pass, once the lease has ended.
  const auto running = running_for(mesh, 1.2 * pass.duration());
  ASSERT_TRUE(running) << client->log_text() << execd->log_text();
  client->kill();
  const double lease = 1.0;
  const auto ended = end_of(mesh, *running, 10.0 * (lease + pass.duration()));
  ASSERT_TRUE(ended) << "the loop outlived its client: " << execd->log_text();
  const std::string message(ended->message);
  EXPECT_EQ(ended->last_result, fivebar_RESULT_ABORTED) << message;
  EXPECT_NE(message.find("loop ended: commanding client " + std::string(running->active_client_id) +
                         " lost (liveliness), at the end of pass"),
            std::string::npos)
      << message;
  // Within the lease and one pass of the kill (plant time; the poll adds ~20 ms, the VM's load
  // may add more: one more pass of slack).
  EXPECT_LT(ended->elapsed, running->elapsed + lease + 2.0 * pass.duration()) << message;
  EXPECT_GT(ended->elapsed, running->elapsed);
  // Ended where a pass ends: at rest, holding home (loop passes end where they start).
  const auto [code, snapshot] = cli_json(mesh, "monitor --once");
  ASSERT_EQ(code, 0);
  const auto& robot = snapshot["robots"][0];
  EXPECT_EQ(robot["state"], "HOLDING");
  EXPECT_EQ(robot["last_result"], "aborted");
  EXPECT_EQ(robot["message"], message);
  EXPECT_NEAR(robot["q"][0].get<double>(), kHome[0], 1e-3);
  EXPECT_NEAR(robot["q"][1].get<double>(), kHome[1], 1e-3);
  const CommandResult shown = run_command(mesh.cli("monitor --once"), 30);
  EXPECT_NE(shown.out.find("aborted after"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find(message), std::string::npos) << shown.out;
  EXPECT_NE(execd->log_text().find("its client is lost (liveliness)"), std::string::npos)
      << execd->log_text();
}

TEST(Execution, ASingleMoveWhoseClientDiesStillCompletes) {
  Mesh mesh(152);
  auto execd = mesh.execd();
  const trajectory::Trajectory there = move_and_rest(kHome, kAway, 2.0);
  auto client = std::make_unique<ServiceProcess>(
      FIVEBAR_CLI,
      std::vector<std::string>{"execute", "--trajectory", write_plan(mesh, "there", there),
                               "--json", "--domain", std::to_string(mesh.domain())},
      mesh.dir() / "client.log");
  const auto running = running_for(mesh, 0.2);
  ASSERT_TRUE(running) << client->log_text() << execd->log_text();
  client->kill();
  const auto ended = end_of(mesh, *running, 3.0 * there.duration() + 10.0);
  ASSERT_TRUE(ended) << execd->log_text();
  EXPECT_EQ(ended->last_result, fivebar_RESULT_SUCCEEDED) << ended->message;
  EXPECT_NEAR(ended->elapsed, there.duration(), 0.01);
}

// ---------------------------------------------------------------- control ownership (issue 19)

/// This machine's host name, as the CLI sends it.
std::string host_name() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

/// Seconds since 1970 UTC now.
double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// `fivebar control take --client-id CLIENT` as a process of its own (it holds control while it
/// runs), waited for until execd's status names it the holder.
std::unique_ptr<ServiceProcess> hold_control(const Mesh& mesh, const std::string& client) {
  auto holder = std::make_unique<ServiceProcess>(
      FIVEBAR_CLI,
      std::vector<std::string>{"control", "take", "--client-id", client, "--domain",
                               std::to_string(mesh.domain())},
      mesh.dir() / ("take_" + client + ".log"));
  EXPECT_TRUE(wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    return dds::view(s.control.client_id) == client;
  })) << holder->log_text();
  return holder;
}

/// The execution status once it satisfies pred (waited for up to 10 s).
template <class Pred>
std::optional<fivebar_ExecutionStatus> status_when(const Mesh& mesh, Pred pred) {
  std::optional<fivebar_ExecutionStatus> seen;
  wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    if (!pred(s)) return false;
    seen = s;
    return true;
  });
  return seen;
}

TEST(ControlOwnership, ASecondOperatorsExecuteIsRefusedNamingTheHolder) {
  Mesh mesh(130);
  auto execd = mesh.execd();
  const double before_take = wall_seconds();
  auto alice = hold_control(mesh, "alice");
  const std::string there = write_plan(mesh, "there", move(kHome, kAway));
  // Bob's motion and control commands are refused, naming the holder; the CLI exits with 3.
  const auto [code, refused] = cli_json(mesh, "execute --client-id bob --trajectory " + there);
  EXPECT_EQ(code, 3) << refused;
  EXPECT_EQ(refused["result"], "rejected");
  EXPECT_EQ(refused["refused_by_control"], true);
  const std::string message = refused["message"];
  EXPECT_NE(message.find("dextar is controlled by alice on " + host_name() + " since "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find(" UTC, not by bob"), std::string::npos) << message;
  for (const std::string command : {"stop", "hold", "reset", "control take", "control release"}) {
    const auto [refused_code, ack] = cli_json(mesh, command + " --client-id bob");
    EXPECT_EQ(refused_code, 3) << command << ": " << ack;
    EXPECT_EQ(ack["refused_by_control"], true) << command;
    EXPECT_EQ(ack["control"]["client_id"], "alice") << command;
  }
  const CommandResult text =
      run_command(mesh.cli("execute --client-id bob --trajectory " + there), 60);
  EXPECT_EQ(text.exit_code, 3);
  EXPECT_NE(text.out.find("rejected: dextar is controlled by alice"), std::string::npos)
      << text.out;
  expect_untouched(mesh);  // nothing moved
  // Who holds it: control show, the monitor, the status (since: the wall clock of the take).
  const auto [show_code, show] = cli_json(mesh, "control show");
  ASSERT_EQ(show_code, 0) << show;
  const auto& held = show["robots"][0]["control"];
  EXPECT_EQ(held["client_id"], "alice");
  EXPECT_EQ(held["host"], host_name());
  EXPECT_EQ(held["for_run"], false);
  EXPECT_GE(held["since"].get<double>(), before_take - 1.0);
  EXPECT_LE(held["since"].get<double>(), wall_seconds() + 1.0);
  EXPECT_EQ(show["robots"][0]["control_change"], "taken by alice on " + host_name());
  const CommandResult shown = run_command(mesh.cli("control show"), 30);
  EXPECT_NE(shown.out.find("dextar: held by alice on " + host_name() + " since "),
            std::string::npos)
      << shown.out;
  const CommandResult monitor = run_command(mesh.cli("monitor --once"), 30);
  EXPECT_NE(monitor.out.find("control held by alice on "), std::string::npos) << monitor.out;
  // The holder's execute from another process of hers (the same client id) runs.
  const auto [alice_code, ran] = cli_json(mesh, "execute --client-id alice --trajectory " + there);
  EXPECT_EQ(alice_code, 0) << ran;
  // SIGTERM releases it; bob's execute then holds control for its run only.
  EXPECT_EQ(alice->stop(), 0) << alice->log_text();
  EXPECT_NE(alice->log_text().find("released the control of dextar"), std::string::npos)
      << alice->log_text();
  const auto [bob_code, bob] = cli_json(
      mesh, "execute --client-id bob --trajectory " + write_plan(mesh, "back", move(kAway, kHome)));
  EXPECT_EQ(bob_code, 0) << bob;
  const auto after_run =
      status_when(mesh, [](const fivebar_ExecutionStatus& s) { return s.control_changes >= 4; });
  ASSERT_TRUE(after_run) << execd->log_text();
  EXPECT_EQ(dds::view(after_run->control.client_id), "");
  EXPECT_EQ(dds::view(after_run->control_change),
            "released: the run of command " + bob["command_id"].dump() + " of bob is over");
  for (const std::string change : {"taken by alice on ", "released by alice", "taken by bob on "}) {
    EXPECT_NE(execd->log_text().find("control of dextar: " + change), std::string::npos) << change;
  }
  EXPECT_EQ(
      run_command(mesh.cli("execute --keep-control --no-wait --trajectory " + there), 30).exit_code,
      2);
}

TEST(ControlOwnership, KillingTheHolderFreesTheRobotWithinTheLease) {
  Mesh mesh(131);
  auto execd = mesh.execd();
  auto alice = hold_control(mesh, "alice");
  // More commands of another client than execd keeps writers of (64) come after the take: the
  // lease still follows the writer of the take.
  dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck> raw_bob(
      mesh.participant(),
      {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}, "bob");
  for (int i = 0; i < 100; ++i) {
    dds::Sample<fivebar_ExecutionCommand> stop;
    stop->kind = fivebar_COMMAND_STOP;
    dds::Sample<fivebar_ExecutionAck> ack;
    ASSERT_TRUE(raw_bob.call(*stop, ack, {.attempt_timeout = DDS_SECS(10)}).ok());
    ASSERT_TRUE(ack->refused_by_control) << dds::view(ack->reason);
  }
  const auto killed = Clock::now();
  alice->kill();
  const auto freed = status_when(
      mesh, [](const fivebar_ExecutionStatus& s) { return s.control.client_id[0] == '\0'; });
  const double after = std::chrono::duration<double>(Clock::now() - killed).count();
  ASSERT_TRUE(freed) << execd->log_text();
  EXPECT_EQ(dds::view(freed->control_change), "alice lost (liveliness): control released");
  RecordProperty("freed_after_kill_ms", static_cast<int>(after * 1000.0));
  std::printf("control freed %.3f s after the holder's kill -9 (writer lease 1 s)\n", after);
  const auto [code, bob] = cli_json(mesh, "execute --client-id bob --trajectory " +
                                              write_plan(mesh, "there", move(kHome, kAway)));
  EXPECT_EQ(code, 0) << bob;
}

TEST(ControlOwnership, EstopFromAnyClientIsAcceptedWhileAnotherHoldsControl) {
  Mesh mesh(132);
  auto execd = mesh.execd();
  auto alice = hold_control(mesh, "alice");
  const auto [code, started] =
      cli_json(mesh, "execute --no-wait --client-id alice --trajectory " +
                         write_plan(mesh, "long", move_and_rest(kHome, kAway, 4.0)));
  ASSERT_EQ(code, 0) << started;
  ASSERT_TRUE(running_for(mesh, 0.1));
  const auto [estop_code, estop] = cli_json(mesh, "estop --client-id bob");
  EXPECT_EQ(estop_code, 0) << estop;
  EXPECT_EQ(estop["accepted"], true);
  const auto stopped = status_when(
      mesh, [](const fivebar_ExecutionStatus& s) { return s.state == fivebar_STATE_ESTOP; });
  ASSERT_TRUE(stopped);
  EXPECT_EQ(dds::view(stopped->control.client_id), "alice");  // estop leaves control where it is
  EXPECT_EQ(cli_json(mesh, "reset --client-id bob").first, 3);
  const auto [reset_code, reset] = cli_json(mesh, "reset --client-id alice");
  EXPECT_EQ(reset_code, 0) << reset;
  EXPECT_EQ(alice->stop(), 0) << alice->log_text();
}

// `fivebar control take` stopped by SIGTERM the moment execd shows it holding (before its ack may
// have arrived) releases the robot and exits 0; it used to die of the signal, holding the robot
// until its lease ended.
TEST(ControlOwnership, ASigtermJustAfterTheTakeStillReleasesTheRobot) {
  Mesh mesh(134);
  auto execd = mesh.execd();
  for (int round = 1; round <= 5; ++round) {
    auto alice = hold_control(mesh, "alice");
    EXPECT_EQ(alice->stop(), 0) << "round " << round << ": " << alice->log_text();
    EXPECT_TRUE(status_when(mesh,
                            [](const fivebar_ExecutionStatus& s) {
                              return dds::view(s.control.client_id).empty() &&
                                     dds::view(s.control_change) == "released by alice";
                            }))
        << "round " << round;
  }
}

// The run log holds every change of control, and `fivebar log export` shows them.
TEST(ControlOwnership, ControlChangesAreInTheRunLog) {
  Mesh mesh(133);
  auto execd = mesh.execd();
  const auto logs = mesh.dir() / "logs";
  std::filesystem::create_directories(logs);
  auto logd = mesh.start("fivebar-logd", {"--dir", logs.string()}, "logd");
  ASSERT_TRUE(logd->wait_for_log("ready: instance")) << logd->log_text();
  auto alice = hold_control(mesh, "alice");
  EXPECT_EQ(alice->stop(), 0) << alice->log_text();
  ASSERT_TRUE(
      status_when(mesh, [](const fivebar_ExecutionStatus& s) { return s.control_changes >= 2; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // logd's batch (100 ms) commits
  EXPECT_EQ(logd->stop(), 0) << logd->log_text();
  std::filesystem::path file;
  for (const auto& entry : std::filesystem::directory_iterator(logs)) {
    if (is_run_log(entry.path())) file = entry.path();
  }
  ASSERT_FALSE(file.empty()) << logd->log_text();
  const CommandResult exported = run_command(std::string(FIVEBAR_CLI) + " log export " +
                                                 file.string() + " --topic execution_status --json",
                                             60);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.out.find("\"control_change\":\"taken by alice on " + host_name() + "\""),
            std::string::npos);
  EXPECT_NE(exported.out.find("\"control_change\":\"released by alice\""), std::string::npos);
  EXPECT_NE(exported.out.find("\"client_id\":\"alice\""), std::string::npos);
}

TEST(ExecdPlayback, PlaysBackARunLogdRecordedSampleBySampleThenFaultsWithTheDrivesMessage) {
  Mesh mesh(75);
  const auto runs = mesh.dir() / "runs";
  std::filesystem::create_directories(runs);
  {
    auto logd = mesh.start("fivebar-logd", {"--dir", runs.string()}, "logd");
    ASSERT_TRUE(logd->wait_for_log("ready: instance")) << logd->log_text();
    auto execd = mesh.execd();
    const auto [code, result] =
        cli_json(mesh, "execute --trajectory " + write_plan(mesh, "move", move(kHome, kAway)));
    ASSERT_EQ(code, 0) << result;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // at rest at kAway: recorded
    EXPECT_EQ(execd->stop(), 0) << execd->log_text();
    EXPECT_EQ(logd->stop(), 0) << logd->log_text();
  }
  const std::filesystem::path file = the_run_log(runs);
  ASSERT_FALSE(file.empty());
  const recorder::LogReader log(file);

  // The log read on its own: the robot's joint states in order, the move among them.
  std::vector<fivebar_JointState> recorded;
  const std::int64_t ids[] = {log.find_topic(fivebar_topic_names_JOINT_STATE)->id};
  auto cursor = log.messages(ids);
  recorder::MessageView message;
  dds::Sample<fivebar_JointState> state;
  while (cursor.next(message)) {
    ASSERT_TRUE(dds::deserialize(message.data, state));
    recorded.push_back(*state);
  }
  ASSERT_GT(recorded.size(), 1000u);
  EXPECT_TRUE(std::any_of(recorded.begin(), recorded.end(), [](const fivebar_JointState& s) {
    return std::abs(s.position[0] - kAway[0]) < 1e-3;
  }));

  // The playback drive reads back the encoder positions of the log, sample by sample.
  const drives::RecordedRun run = drives::read_recorded_run(log, "dextar");
  ASSERT_EQ(run.samples.size(), recorded.size());
  drives::PlaybackDrive drive(run, encoders_of(PlantOptions{}));
  std::array<control::EncoderDecoder, 2> decoders{control::EncoderDecoder(drive.encoders()[0]),
                                                  control::EncoderDecoder(drive.encoders()[1])};
  drives::DriveState reading;
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    ASSERT_TRUE(drive.read(reading).ok()) << k;
    EXPECT_EQ(reading.time, recorded[k].stamp - recorded[0].stamp) << k;
    for (std::size_t j = 0; j < 2; ++j) {
      ASSERT_NEAR(decoders[j].update(reading.counts[j]), recorded[k].position[j], 1e-12) << k;
    }
    ASSERT_TRUE(drive.write({Vec2::Zero(), 0.001}).ok());
  }
  const drives::DriveStatus ended = drive.read(reading);
  EXPECT_EQ(ended.code, drives::DriveCode::Fault);
  EXPECT_NE(ended.message().find("the recorded run ended"), std::string::npos);

  // fivebar-execd on that playback publishes the recorded positions, then faults at its end.
  auto execd = mesh.execd({"--drive", "playback:" + file.string()}, "playback-execd");
  const JointStates played(mesh.participant(), run.samples.back().time + 2.0);
  std::size_t compared = 0;
  for (const auto& s : played.samples) {
    if (s.sequence_number >= run.samples.size()) continue;
    const Joints& position = run.samples[s.sequence_number].position;
    EXPECT_NEAR(s.position[0], position[0], 1e-12) << s.sequence_number;
    EXPECT_NEAR(s.position[1], position[1], 1e-12) << s.sequence_number;
    ++compared;
  }
  EXPECT_GT(compared, run.samples.size() / 2);
  const std::string fault = "drive fault: playback: the recorded run ended after " +
                            std::to_string(run.samples.size()) + " samples";
  EXPECT_TRUE(wait_for_status(mesh.participant(), [&](const fivebar_ExecutionStatus& s) {
    return s.state == fivebar_STATE_ESTOP && s.last_result == fivebar_RESULT_FAULT &&
           std::string_view(s.message).starts_with(fault);
  })) << execd->log_text();
  EXPECT_EQ(execd->stop(), 0) << execd->log_text();
}

}  // namespace
}  // namespace fivebar::test
