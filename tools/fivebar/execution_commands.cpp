// `fivebar execute`, `fivebar stop|hold|reset|estop`, `fivebar control take|release|show` and
// `fivebar monitor`: clients of fivebar-execd.
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <thread>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/execution/control_ownership.hpp"
#include "fivebar/execution_client.hpp"
#include "fivebar/log_decode.hpp"
#include "fivebar/mesh_support.hpp"
#include "fivebar/plan_client.hpp"
#include "fivebar/plan_json.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::cli {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

/// Set by SIGINT while a command waits, so that it can stop the robot before leaving.
std::atomic<bool> interrupted{false};

extern "C" void on_interrupt(int) {
  interrupted = true;
}

/// While it lives, SIGINT and SIGTERM set `interrupted` instead of ending the process.
class InterruptScope {
 public:
  InterruptScope()
      : previous_int_(std::signal(SIGINT, on_interrupt)),
        previous_term_(std::signal(SIGTERM, on_interrupt)) {
    interrupted = false;
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  ~InterruptScope() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

// ---------------------------------------------------------------- control ownership

/// Adds --client-id to a command that sends execution commands.
void add_client_id_option(CLI::App& command, std::string& client_id) {
  command
      .add_option("--client-id", client_id,
                  "who the commands come from, the holder of a robot's control (default USER@HOST: "
                  "every process of a person on this host)")
      ->capture_default_str()
      ->check([](const std::string& id) {
        return id.empty() || id.size() > 64 ? std::string("1 to 64 characters") : std::string();
      });
}

/// "free", or "held by C on H since T (for its run)".
std::string describe_control(const fivebar_ControlHolder& holder) {
  const std::string client(dds::view(holder.client_id));
  if (client.empty()) return "free";
  const std::string host(dds::view(holder.host));
  const auto since =
      execution::WallClock::time_point(std::chrono::duration_cast<execution::WallClock::duration>(
          std::chrono::duration<double>(holder.since)));
  return "held by " + client + (host.empty() ? "" : " on " + host) + " since " +
         execution::utc_text(since) + (holder.for_run ? " (for its run)" : "");
}

/// {"client_id", "host", "since" (s since 1970 UTC), "for_run"}; null when free.
nlohmann::json control_json(const fivebar_ControlHolder& holder) {
  if (dds::view(holder.client_id).empty()) return nullptr;
  return control_holder_json(holder);
}

/// Prints an ack; ControlRefused (another client holds control) or CommandFailed when refused.
void report_ack(fivebar_CommandKind kind, const AckReply& ack, bool json) {
  const std::string name(wire::command_kind_name(kind));
  if (json) {
    print_json({{"accepted", ack.accepted},
                {"reason", ack.reason},
                {"refused_by_control", ack.refused_by_control},
                {"command_id", ack.command_id},
                {"robot", ack.robot_id},
                {"control", control_json(ack.control)}});
  } else if (ack.accepted) {
    std::printf("%s accepted by %s (%s)\n", name.c_str(), ack.robot_id.c_str(),
                describe_control(ack.control).c_str());
  } else {
    std::printf("%s rejected by %s: %s\n", name.c_str(), ack.robot_id.c_str(), ack.reason.c_str());
  }
  if (ack.refused_by_control) throw ControlRefused("");
  if (!ack.accepted) throw CommandFailed("");
}

/// Keeps the control this client holds until Ctrl-C or SIGTERM (the caller's InterruptScope,
/// made before the command that took control), then releases it; CommandFailed when it ended
/// otherwise than by a release of this client id (its lease, execd gone).
void keep_holding(ExecutionClient& client, const std::string& robot, double wait) {
  std::fprintf(stderr, "holding the control of %s as %s: Ctrl-C releases it\n", robot.c_str(),
               client.client_id().c_str());
  std::string change;
  const bool asked_to_release = client.hold_control(robot, interrupted, change);
  if (!asked_to_release) {
    std::fprintf(stderr, "the control of %s ended: %s\n", robot.c_str(), change.c_str());
    if (change != "released by " + client.client_id()) throw CommandFailed("");
    return;
  }
  dds::Sample<fivebar_ExecutionCommand> release;
  static_cast<void>(dds::set_string(release->robot_id, robot));
  release->kind = fivebar_COMMAND_RELEASE_CONTROL;
  const AckReply ack = client.send(*release, wait);
  std::fprintf(stderr, "%s\n",
               ack.accepted ? ("released the control of " + robot).c_str() : ack.reason.c_str());
  if (!ack.accepted) throw CommandFailed("");
}

// ---------------------------------------------------------------- execute

struct ExecuteOptions {
  CommonOptions common;
  MeshOptions mesh;
  PlanRequestOptions request;
  std::string trajectory_file;
  bool repeat = false;
  bool preempt = false;
  bool no_wait = false;
  bool keep_control = false;
  std::string client_id = person_client_id();
};

/// What `execute` prints: {"result", "message", "command_id", "duration", "max_tracking_error"}.
struct ExecuteResult {
  std::string result;  ///< succeeded, rejected, aborted, fault
  std::string message;
  std::uint64_t command_id = 0;
  std::string robot;
  double duration = 0.0;                                      ///< executed [s]
  kinematics::Joints max_error = kinematics::Joints::Zero();  ///< [rad]
  bool refused_by_control = false;                            ///< another client holds control
};

/// Prints the result; ControlRefused when another client holds control, CommandFailed unless it
/// succeeded.
void finish(const ExecuteResult& result, bool json) {
  if (json) {
    print_json({{"result", result.result},
                {"message", result.message},
                {"command_id", result.command_id},
                {"robot", result.robot},
                {"duration", result.duration},
                {"max_tracking_error", {result.max_error[0], result.max_error[1]}},
                {"refused_by_control", result.refused_by_control}});
  } else if (result.result == "succeeded") {
    std::printf("succeeded: command %llu on %s, %.3f s, max tracking error %.4f %.4f deg\n",
                static_cast<unsigned long long>(result.command_id), result.robot.c_str(),
                result.duration, result.max_error[0] * kDeg, result.max_error[1] * kDeg);
  } else {
    std::printf("%s: %s\n", result.result.c_str(), result.message.c_str());
  }
  if (result.refused_by_control) throw ControlRefused("");
  if (result.result != "succeeded") throw CommandFailed("");
}

/// Sends STOP to a moving robot and waits until it is at rest (holding).
void bring_to_rest(const dds::Participant& participant, ExecutionClient& client,
                   RobotPosition& current, double wait) {
  dds::Sample<fivebar_ExecutionCommand> stop;
  static_cast<void>(dds::set_string(stop->robot_id, current.robot_id));
  stop->kind = fivebar_COMMAND_STOP;
  static_cast<void>(client.send(*stop, wait));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (current.state == fivebar_STATE_EXECUTING && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    current = read_robot_position(participant, current.robot_id, wait);
  }
}

void run_execute(const ExecuteOptions& options) {
  const bool planned = !options.request.goal.empty() || !options.request.circle.empty();
  if (planned == !options.trajectory_file.empty()) {
    throw UsageError(
        "give what to execute: --goal X,Y or --circle CX,CY,R (planned from where the robot is), "
        "or --trajectory FILE.json");
  }
  if (options.repeat && options.no_wait) {
    throw UsageError(
        "--repeat with --no-wait: a loop runs only while its client is alive (it ends at the end "
        "of "
        "its pass once the client is gone), so --repeat waits until stopped (Ctrl-C)");
  }
  if (options.keep_control && options.no_wait) {
    throw UsageError(
        "--keep-control with --no-wait: control lasts while its client runs, so --keep-control "
        "holds it after the run until Ctrl-C");
  }
  if (planned) options.request.validate();
  std::vector<trajectory::TrajectoryPoint> points;
  if (!planned) points = points_from_plan_file(options.trajectory_file);

  const dds::Participant participant(domain_config(options.mesh));
  ExecutionClient client(participant, options.client_id);
  std::string robot = options.common.robot;
  dds::Sample<fivebar_ExecutionCommand> command;
  if (planned) {
    RobotPosition current = read_robot_position(participant, robot, options.mesh.wait);
    if (current.state == fivebar_STATE_EXECUTING && options.preempt) {
      bring_to_rest(participant, client, current, options.mesh.wait);
    }
    robot = current.robot_id;
    const PlanReply plan = request_plan(participant, options.request, options.common.units, robot,
                                        current.plan_start, options.mesh.wait);
    if (!plan.ok()) {
      return finish({"rejected",
                     "plan " + std::string(wire::status_name(plan.response->status)) + ": " +
                         std::string(dds::view(plan.response->message)),
                     0, robot},
                    options.common.json);
    }
    points = plan.points;
    command->plan_request_id = plan.response->request_id;
  }
  if (!dds::set_string(command->robot_id, robot))
    throw UsageError("--robot: longer than 64 characters");
  command->kind = fivebar_COMMAND_EXECUTE;
  command->preempt = options.preempt;
  command->repeat = options.repeat;
  command->keep_control = options.keep_control;
  wire::points_to_wire(points, command->points);

  const AckReply ack = client.send(*command, options.mesh.wait);
  if (!ack.accepted) {
    return finish(
        {"rejected", ack.reason, ack.command_id, ack.robot_id, 0.0, {}, ack.refused_by_control},
        options.common.json);
  }
  if (options.no_wait) {
    if (options.common.json) {
      print_json({{"accepted", true}, {"command_id", ack.command_id}, {"robot", ack.robot_id}});
    } else {
      std::printf("accepted: command %llu on %s\n", static_cast<unsigned long long>(ack.command_id),
                  ack.robot_id.c_str());
    }
    return;
  }
  interrupted = false;
  const auto previous = std::signal(SIGINT, on_interrupt);
  const double duration = points.empty() ? 0.0 : points.back().time - points.front().time;
  const double timeout = options.repeat ? 1e9 : duration + 10.0 + options.mesh.wait;
  const ExecutionEnd end = client.wait_for_end(ack.command_id, ack.robot_id, timeout, &interrupted);
  std::signal(SIGINT, previous);
  if (end.result == fivebar_RESULT_NONE) {
    throw CommandFailed("execute: no end of command " + std::to_string(ack.command_id) +
                        " seen within " + std::to_string(timeout) + " s");
  }
  finish({std::string(wire::result_name(end.result)), end.message, ack.command_id, ack.robot_id,
          end.duration, end.max_error},
         options.common.json);
  if (options.keep_control) {
    const InterruptScope until_interrupted;
    keep_holding(client, ack.robot_id, options.mesh.wait);
  }
}

// ---------------------------------------------------------------- stop, hold, reset, estop

struct CommandOptions {
  MeshOptions mesh;
  std::string robot;
  bool json = false;
  std::string client_id = person_client_id();
};

/// Sends one command of `kind` and prints its ack (stop, hold, reset, estop, control take and
/// release); control take then holds control until Ctrl-C.
void run_command(const CommandOptions& options, fivebar_CommandKind kind) {
  const dds::Participant participant(domain_config(options.mesh));
  ExecutionClient client(participant, options.client_id);
  dds::Sample<fivebar_ExecutionCommand> command;
  if (!dds::set_string(command->robot_id, options.robot))
    throw UsageError("--robot: longer than 64 characters");
  command->kind = kind;
  // Before the take: a SIGTERM as soon as execd holds the robot for us must still release it.
  std::optional<InterruptScope> until_interrupted;
  if (kind == fivebar_COMMAND_TAKE_CONTROL) until_interrupted.emplace();
  const AckReply ack = client.send(*command, options.mesh.wait);
  report_ack(kind, ack, options.json);
  if (kind == fivebar_COMMAND_TAKE_CONTROL) keep_holding(client, ack.robot_id, options.mesh.wait);
}

/// The holder, the number of changes and the last one, as `control show` and `monitor` print them.
nlohmann::json control_status_json(const fivebar_ExecutionStatus& s) {
  return {{"control", control_json(s.control)},
          {"control_changes", s.control_changes},
          {"control_change", dds::view(s.control_change)}};
}

void run_control_show(const CommandOptions& options) {
  const dds::Participant participant(domain_config(options.mesh));
  const auto statuses = latest_by_robot<fivebar_ExecutionStatus>(
      participant, fivebar_topic_names_EXECUTION_STATUS, dds::reader_qos(dds::Profile::State),
      options.robot, options.mesh.wait);
  if (statuses.empty()) {
    throw CommandFailed("control show: no execution status" +
                        (options.robot.empty() ? std::string() : " of robot " + options.robot) +
                        " from fivebar-execd within " + std::to_string(options.mesh.wait) + " s");
  }
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& [robot, status] : statuses) {
    const std::string change(dds::view(status.control_change));
    if (options.json) {
      nlohmann::json entry{{"robot", robot}};
      entry.update(control_status_json(status));
      robots.push_back(entry);
    } else {
      std::printf("%s: %s%s\n", robot.c_str(), describe_control(status.control).c_str(),
                  change.empty() ? "" : ("; last change: " + change).c_str());
    }
  }
  if (options.json) print_json({{"robots", robots}});
}

// ---------------------------------------------------------------- monitor

struct MonitorOptions {
  MeshOptions mesh;
  std::string robot;
  std::string partition;
  bool once = false;
  bool json = false;
};

/// The latest of each topic for one robot.
struct RobotView {
  std::optional<fivebar_ExecutionStatus> status;
  std::optional<fivebar_JointState> joints;
};

std::string micro(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f us", seconds * 1e6);
  return text;
}

std::string render(const std::string& robot, const RobotView& view) {
  std::string out;
  char line[256];
  const auto add = [&](int n) { out.append(line, static_cast<std::size_t>(std::max(0, n))); };
  if (view.status) {
    const fivebar_ExecutionStatus& s = *view.status;
    add(std::snprintf(line, sizeof line, "robot %s  state %s", robot.c_str(),
                      std::string(wire::state_name(s.state)).c_str()));
    if (s.active_command_id != 0) {
      add(std::snprintf(line, sizeof line, "  command %llu of %s: %.1f %%, %.3f / %.3f s",
                        static_cast<unsigned long long>(s.active_command_id),
                        std::string(dds::view(s.active_client_id)).c_str(), s.progress * 100.0,
                        s.elapsed, s.duration));
    }
    out += "\n";
    add(std::snprintf(line, sizeof line, "control %s%s%s\n", describe_control(s.control).c_str(),
                      dds::view(s.control_change).empty() ? "" : "; last change: ",
                      std::string(dds::view(s.control_change)).c_str()));
    if (s.last_command_id != 0) {
      add(std::snprintf(line, sizeof line, "last  command %llu of %s: %s after %.3f s%s%s\n",
                        static_cast<unsigned long long>(s.last_command_id),
                        std::string(dds::view(s.last_client_id)).c_str(),
                        std::string(wire::result_name(s.last_result)).c_str(),
                        s.active_command_id ? 0.0 : s.elapsed,
                        dds::view(s.message).empty() ? "" : ": ",
                        std::string(dds::view(s.message)).c_str()));
    }
    add(std::snprintf(line, sizeof line, "tracking error now %.4f %.4f deg, max %.4f %.4f deg\n",
                      s.tracking_error[0] * kDeg, s.tracking_error[1] * kDeg,
                      s.max_tracking_error[0] * kDeg, s.max_tracking_error[1] * kDeg));
    const fivebar_LoopTiming& t = s.timing;
    add(std::snprintf(
        line, sizeof line,
        "loop  %.3f ms: lateness last %s, mean %s, p99 %s, max %s; compute max %s; %llu cycles, "
        "%llu overruns\n",
        t.period * 1e3, micro(t.lateness_last).c_str(), micro(t.lateness_mean).c_str(),
        micro(t.lateness_p99).c_str(), micro(t.lateness_max).c_str(), micro(t.compute_max).c_str(),
        static_cast<unsigned long long>(t.cycles), static_cast<unsigned long long>(t.overruns)));
  } else {
    add(std::snprintf(line, sizeof line, "robot %s  (no execution status yet)\n", robot.c_str()));
  }
  if (view.joints) {
    const fivebar_JointState& j = *view.joints;
    add(std::snprintf(line, sizeof line, "joint %12s %12s %10s %12s %12s   mode %s, cycle %llu\n",
                      "q [deg]", "qd [deg/s]", "tau [N m]", "q_d [deg]", "error [deg]",
                      std::string(wire::mode_name(j.working_mode)).c_str(),
                      static_cast<unsigned long long>(j.sequence_number)));
    for (int k = 0; k < 2; ++k) {
      add(std::snprintf(line, sizeof line, "%-5s %12.4f %12.3f %10.4f %12.4f %12.5f\n",
                        k == 0 ? "q1" : "q3", j.position[k] * kDeg, j.velocity[k] * kDeg,
                        j.effort[k], j.desired_position[k] * kDeg, j.position_error[k] * kDeg));
    }
  } else {
    out += "joint (no joint state yet)\n";
  }
  return out;
}

nlohmann::json view_json(const std::string& robot, const RobotView& view) {
  const auto pair = [](const double(&v)[2]) { return nlohmann::json{v[0], v[1]}; };
  nlohmann::json out{{"robot", robot}};
  if (view.status) {
    const fivebar_ExecutionStatus& s = *view.status;
    const fivebar_LoopTiming& t = s.timing;
    out.update({{"state", wire::state_name(s.state)},
                {"active_command_id", s.active_command_id},
                {"progress", s.progress},
                {"last_command_id", s.last_command_id},
                {"last_result", wire::result_name(s.last_result)},
                {"message", dds::view(s.message)},
                {"tracking_error", pair(s.tracking_error)},
                {"max_tracking_error", pair(s.max_tracking_error)},
                {"timing", loop_timing_json(t)}});
    out.update(control_status_json(s));
  }
  if (view.joints) {
    const fivebar_JointState& j = *view.joints;
    out.update({{"q", pair(j.position)},
                {"qd", pair(j.velocity)},
                {"tau", pair(j.effort)},
                {"q_desired", pair(j.desired_position)},
                {"error", pair(j.position_error)},
                {"working_mode", wire::mode_name(j.working_mode)},
                {"sequence_number", j.sequence_number}});
  }
  return out;
}

/// Takes every sample of reader into the views, by robot.
template <class T, class Field>
void take_into(dds::Reader<T>& reader, dds::SampleBuffer<T>& buffer, const std::string& robot,
               std::map<std::string, RobotView>& views, Field field) {
  while (reader.take(buffer).count > 0) {
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      if (!buffer.valid(i)) continue;
      const std::string id{dds::view(buffer[i].robot_id)};
      if (!robot.empty() && id != robot) continue;
      views[id].*field = buffer[i];
    }
  }
}

void run_monitor(const MonitorOptions& options) {
  if (options.json && !options.once)
    throw UsageError("--json prints one snapshot: give --once too");
  const dds::Participant participant(domain_config(options.mesh));
  std::vector<std::string> partitions;
  if (!options.partition.empty()) partitions.push_back(options.partition);
  const dds::Subscriber subscriber(participant, partitions);
  dds::Topic<fivebar_ExecutionStatus> status_topic(participant,
                                                   fivebar_topic_names_EXECUTION_STATUS);
  dds::Topic<fivebar_JointState> joint_topic(participant, fivebar_topic_names_JOINT_STATE_MONITOR);
  dds::Reader<fivebar_ExecutionStatus> statuses(subscriber, status_topic,
                                                dds::reader_qos(dds::Profile::State));
  dds::Reader<fivebar_JointState> joints(subscriber, joint_topic,
                                         dds::reader_qos(dds::Profile::Telemetry));
  dds::SampleBuffer<fivebar_ExecutionStatus> status_buffer(16);
  dds::SampleBuffer<fivebar_JointState> joint_buffer(64);
  std::map<std::string, RobotView> views;

  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options.mesh.wait);
  const bool terminal = ::isatty(STDOUT_FILENO) != 0;
  interrupted = false;
  const auto previous = std::signal(SIGINT, on_interrupt);
  while (!interrupted) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    take_into(statuses, status_buffer, options.robot, views, &RobotView::status);
    take_into(joints, joint_buffer, options.robot, views, &RobotView::joints);
    const bool complete =
        !views.empty() && std::all_of(views.begin(), views.end(), [](const auto& entry) {
          return entry.second.status && entry.second.joints;
        });
    if (options.once) {
      if (!complete && std::chrono::steady_clock::now() < deadline) continue;
      break;
    }
    std::string screen = terminal ? "\033[H\033[2J" : "";
    screen += "fivebar monitor" +
              (options.partition.empty() ? std::string() : ", partition " + options.partition) +
              " (Ctrl-C to quit)\n\n";
    if (views.empty()) screen += "no robot heard yet\n";
    for (const auto& [robot, view] : views) screen += render(robot, view) + "\n";
    std::fputs(screen.c_str(), stdout);
    std::fflush(stdout);
  }
  std::signal(SIGINT, previous);
  if (!options.once) return;
  if (views.empty()) {
    throw CommandFailed("monitor: no robot state from fivebar-execd within " +
                        std::to_string(options.mesh.wait) + " s");
  }
  if (options.json) {
    nlohmann::json robots = nlohmann::json::array();
    for (const auto& [robot, view] : views) robots.push_back(view_json(robot, view));
    print_json({{"robots", robots}});
    return;
  }
  for (const auto& [robot, view] : views) std::fputs((render(robot, view) + "\n").c_str(), stdout);
}

}  // namespace

void register_execution_commands(CLI::App& app) {
  auto execute = std::make_shared<ExecuteOptions>();
  execute->common.robot.clear();
  CLI::App* execute_command = app.add_subcommand(
      "execute",
      "plan from where the robot is and execute (--goal), or execute a plan file (--trajectory); "
      "waits for the end");
  add_common_options(*execute_command, execute->common);
  add_mesh_options(*execute_command, execute->mesh);
  add_plan_request_options(*execute_command, execute->request);
  execute_command
      ->add_option("--trajectory", execute->trajectory_file,
                   "a trajectory in the format of plan --json")
      ->check(CLI::ExistingFile);
  execute_command->add_flag(
      "--repeat", execute->repeat,
      "loop mode: run it again and again while this client runs (Ctrl-C stops)");
  execute_command->add_flag("--preempt", execute->preempt,
                            "replace a running execution (brought to rest first)");
  execute_command->add_flag("--no-wait", execute->no_wait,
                            "return once the executor has accepted it");
  execute_command->add_flag(
      "--keep-control", execute->keep_control,
      "keep the robot's control after the run (held until Ctrl-C); without it, "
      "control taken for the run ends with it");
  add_client_id_option(*execute_command, execute->client_id);
  execute_command->callback([execute] { run_execute(*execute); });

  const std::pair<const char*, fivebar_CommandKind> kinds[] = {{"stop", fivebar_COMMAND_STOP},
                                                               {"hold", fivebar_COMMAND_HOLD},
                                                               {"reset", fivebar_COMMAND_RESET},
                                                               {"estop", fivebar_COMMAND_ESTOP}};
  const std::map<std::string, std::string> help{
      {"stop", "bring the running execution to rest along its path, then hold"},
      {"hold", "hold the current position (stops a running execution first)"},
      {"reset", "leave FAULT, ESTOP or HOLDING for IDLE (drives off)"},
      {"estop", "emergency stop: torque off at once"}};
  for (const auto& [name, kind] : kinds) {
    auto options = std::make_shared<CommandOptions>();
    CLI::App* command = app.add_subcommand(name, help.at(name));
    add_mesh_options(*command, options->mesh);
    command->add_option("--robot", options->robot, "robot id (empty: the only robot)");
    command->add_flag("--json", options->json, "one JSON object on stdout");
    add_client_id_option(*command, options->client_id);
    command->callback([options, kind = kind] { run_command(*options, kind); });
  }

  CLI::App* control = app.add_subcommand(
      "control",
      "control ownership: only the holder of a robot's control moves it (estop: anyone)");
  control->require_subcommand(1);
  const std::map<std::string, std::string> control_help{
      {"take", "take the robot's control and hold it while this runs (Ctrl-C releases it)"},
      {"release", "release the robot's control (held by this client id)"},
      {"show", "who holds each robot's control, since when, and its last change"}};
  for (const auto& [name, text] : control_help) {
    auto options = std::make_shared<CommandOptions>();
    CLI::App* command = control->add_subcommand(name, text);
    add_mesh_options(*command, options->mesh);
    command->add_option("--robot", options->robot,
                        "robot id (empty: the only robot; show: every robot)");
    command->add_flag("--json", options->json, "one JSON object on stdout");
    if (name == "show") {
      command->callback([options] { run_control_show(*options); });
      continue;
    }
    add_client_id_option(*command, options->client_id);
    const fivebar_CommandKind kind =
        name == "take" ? fivebar_COMMAND_TAKE_CONTROL : fivebar_COMMAND_RELEASE_CONTROL;
    command->callback([options, kind] { run_command(*options, kind); });
  }

  auto monitor = std::make_shared<MonitorOptions>();
  CLI::App* monitor_command = app.add_subcommand(
      "monitor", "live view of the robots: state, joints, errors, loop timing (~10 Hz)");
  add_mesh_options(*monitor_command, monitor->mesh);
  monitor_command->add_option("--robot", monitor->robot, "only this robot id");
  monitor_command->add_option("--partition", monitor->partition,
                              "DDS partition to read (e.g. replay)");
  monitor_command->add_flag("--once", monitor->once,
                            "print one snapshot and exit (waits up to --wait)");
  monitor_command->add_flag("--json", monitor->json,
                            "with --once: the snapshot as one JSON object");
  monitor_command->callback([monitor] { run_monitor(*monitor); });
}

}  // namespace fivebar::cli
