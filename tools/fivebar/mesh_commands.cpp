// `fivebar plan`, `fivebar obstacles` and `fivebar status`: clients of the running services.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>
#include <variant>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/domain.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/execution_client.hpp"
#include "fivebar/mesh_support.hpp"
#include "fivebar/plan_client.hpp"
#include "fivebar/plan_json.hpp"
#include "fivebar/plan_offline.hpp"
#include "fivebar/topics.h"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/wire/environment.hpp"
#include "fivebar/wire/names.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::cli {
namespace {

// ---------------------------------------------------------------- plan

struct PlanOptions {
  CommonOptions common;
  MeshOptions mesh;
  PlanRequestOptions request;
  std::string start;
  bool from_current = false;
  // --offline: plan in this process, no service needed.
  bool offline = false;
  std::string from;
  std::string start_mode = "any";
  std::string obstacles;
  std::uint64_t seed = 1;
};

/// `fivebar plan --offline`: the options turned into a query (SI), planned here.
void run_plan_offline(const PlanOptions& options) {
  const Units& units = options.common.units;
  // Offline there is no "only robot" of the services: no --robot means DexTAR.
  OfflinePlan plan{options.common.robot.empty() ? "dextar" : options.common.robot,
                   options.obstacles,
                   {},
                   options.common.json};
  trajectory::PlanQuery& query = plan.query;
  if (options.from.empty() == options.start.empty()) {
    throw UsageError("give one start: --from X,Y (a point) or --start Q1,Q3 (joints)");
  }
  if (!options.from.empty()) {
    const auto from = parse_pair(options.from, "--from");
    query.start_tool = kinematics::Vec2(units.length_in(from[0]), units.length_in(from[1]));
    if (options.start_mode != "any") {
      query.start_mode = model::parse_working_mode(options.start_mode);
      if (!query.start_mode) throw UsageError("--start-mode must be --, -+, +-, ++ or any");
    }
  } else {
    const auto start = parse_pair(options.start, "--start");
    query.start_joints = kinematics::Joints(units.angle_in(start[0]), units.angle_in(start[1]));
  }
  if (!options.request.circle.empty()) {
    query.cartesian_path = options.request.circle_path(units);
  } else {
    const auto goal = parse_pair(options.request.goal, "--to");
    query.goal = kinematics::Vec2(units.length_in(goal[0]), units.length_in(goal[1]));
  }
  // Names were checked by run_plan: "auto" and "any" parse to no value.
  query.method = trajectory::parse_method(options.request.method);
  query.goal_mode = model::parse_working_mode(options.request.goal_mode);
  query.search = *trajectory::parse_shape_search(options.request.search);
  query.seed = options.seed;
  query.limits = options.request.limits_in(units);
  if (options.request.timeout > 0.0) query.timeout = options.request.timeout;
  run_offline_plan(plan);
}

void run_plan(const PlanOptions& options) {
  options.request.validate();
  if (options.offline) {
    if (options.from_current)
      throw UsageError("--from-current needs the services: not with --offline");
    run_plan_offline(options);
    return;
  }
  if (options.from_current == !options.start.empty()) {
    throw UsageError("give the start: --start Q1,Q3 or --from-current");
  }
  const dds::Participant participant(domain_config(options.mesh));
  std::string robot = options.common.robot;
  kinematics::Joints start;
  if (options.from_current) {
    const RobotPosition current = read_robot_position(participant, robot, options.mesh.wait);
    if (current.state == fivebar_STATE_EXECUTING) {
      std::fprintf(stderr, "fivebar plan: robot %s is moving; the plan starts where it is now\n",
                   current.robot_id.c_str());
    }
    robot = current.robot_id;
    start = current.plan_start;
  } else {
    const auto pair = parse_pair(options.start, "--start");
    start = kinematics::Joints(options.common.units.angle_in(pair[0]),
                               options.common.units.angle_in(pair[1]));
  }
  const PlanReply reply = request_plan(participant, options.request, options.common.units, robot,
                                       start, options.mesh.wait);
  const PlanSummary summary = reply.summary();
  if (options.common.json) {
    print_json(plan_outcome_json(summary));
  } else if (reply.ok()) {
    std::printf(
        "ok: %s, duration %.4f s, modes %s -> %s, planned in %.4f s by %s (environment %llu), %zu "
        "points\n",
        summary.method.c_str(), summary.duration, summary.start_mode.c_str(),
        summary.goal_mode.c_str(), summary.planning_time,
        std::string(dds::view(reply.response->planner_id)).c_str(),
        static_cast<unsigned long long>(reply.response->environment_version), reply.points.size());
  } else {
    std::printf("%s: %s\n", summary.status.c_str(), summary.message.c_str());
  }
  if (!reply.ok()) throw CommandFailed("");
}

// ---------------------------------------------------------------- obstacles

struct ObstacleOptions {
  MeshOptions mesh;
  std::string robot;
  std::string file;
  bool json = false;
};

void send_obstacles(const ObstacleOptions& options, fivebar_ObstacleAction action) {
  dds::Sample<fivebar_ObstacleCommand> command;
  command->action = action;
  if (action == fivebar_OBSTACLES_REPLACE) {
    try {
      const workspace::ObstacleSet set = workspace::load_obstacles(options.file);
      wire::obstacles_to_wire(set, command->obstacles);
      command->tool_radius = set.tool_radius;
      command->links_must_clear = set.links_must_clear;
    } catch (const workspace::ObstacleError& error) {
      throw UsageError(error.what());
    }
  }
  if (!dds::set_string(command->robot_id, options.robot))
    throw UsageError("--robot: longer than 64 characters");
  const dds::Participant participant(domain_config(options.mesh));
  dds::Client<fivebar_ObstacleCommand, fivebar_ObstacleReply> client(
      participant, {fivebar_topic_names_OBSTACLE_COMMAND, fivebar_topic_names_OBSTACLE_REPLY, {}});
  dds::Sample<fivebar_ObstacleReply> reply;
  const dds::CallResult result =
      client.call(*command, reply,
                  {.attempt_timeout = DDS_SECS(5), .match_timeout = seconds(options.mesh.wait)});
  if (!result.ok()) {
    throw CommandFailed("obstacles: " + result.message);
  }
  const std::string robot{dds::view(reply->robot_id)};
  const std::string reason{dds::view(reply->reason)};
  if (options.json) {
    print_json({{"accepted", reply->accepted},
                {"robot", robot},
                {"reason", reason},
                {"environment_version", reply->environment_version}});
  } else if (reply->accepted) {
    std::printf("accepted: robot %s, environment version %llu\n", robot.c_str(),
                static_cast<unsigned long long>(reply->environment_version));
  } else {
    std::printf("rejected: %s (the current set of robot %s stays)\n", reason.c_str(),
                robot.c_str());
  }
  if (!reply->accepted) throw CommandFailed("");
}

nlohmann::json obstacle_json(const workspace::Obstacle& obstacle) {
  nlohmann::json out{{"name", obstacle.name}};
  if (const auto* circle = std::get_if<workspace::Circle>(&obstacle.shape)) {
    out.update({{"shape", "circle"},
                {"center", {circle->centre.x(), circle->centre.y()}},
                {"radius", circle->radius}});
  } else if (const auto* box = std::get_if<workspace::Box>(&obstacle.shape)) {
    out.update({{"shape", "box"},
                {"center", {box->centre.x(), box->centre.y()}},
                {"size", {box->size.x(), box->size.y()}},
                {"angle", box->angle}});
  } else {
    nlohmann::json vertices = nlohmann::json::array();
    for (const auto& v : std::get<workspace::ConvexPolygon>(obstacle.shape).vertices)
      vertices.push_back({v.x(), v.y()});
    out.update({{"shape", "polygon"}, {"vertices", vertices}});
  }
  return out;
}

void show_obstacles(const ObstacleOptions& options) {
  const dds::Participant participant(domain_config(options.mesh));
  contract::ServiceMonitor monitor(participant);
  if (!monitor.wait_for("fivebar-envd", seconds(options.mesh.wait))) {
    throw CommandFailed("obstacles: no fivebar-envd alive after " +
                        std::to_string(options.mesh.wait) + " s");
  }
  dds::Topic<fivebar_ObstacleSet> topic(participant, fivebar_topic_names_OBSTACLE_SET);
  dds::Reader<fivebar_ObstacleSet> reader(participant, topic,
                                          dds::reader_qos(dds::Profile::Durable));
  dds::SampleBuffer<fivebar_ObstacleSet> buffer(16);
  std::map<std::string, nlohmann::json> robots;
  // Durable sets arrive once the reader is matched; stop after a quiet spell once some came.
  dds_duration_t wait = seconds(options.mesh.wait);
  while (reader.wait_for_data(wait)) {
    while (reader.take(buffer).count > 0) {
      for (std::size_t i = 0; i < buffer.size(); ++i) {
        if (!buffer.valid(i)) continue;
        const fivebar_ObstacleSet& set = buffer[i];
        const std::string id{dds::view(set.robot_id)};
        if (!options.robot.empty() && id != options.robot) continue;
        nlohmann::json obstacles = nlohmann::json::array();
        for (const auto& obstacle :
             wire::obstacles_from_wire(set.obstacles, set.tool_radius, set.links_must_clear)
                 .obstacles) {
          obstacles.push_back(obstacle_json(obstacle));
        }
        robots[id] = {{"robot", id},
                      {"environment_version", set.environment_version},
                      {"tool_radius", set.tool_radius},
                      {"links_must_clear", set.links_must_clear},
                      {"obstacles", obstacles}};
      }
    }
    wait = DDS_MSECS(300);
  }
  if (!options.robot.empty() && robots.empty()) {
    throw CommandFailed("obstacles: envd publishes no obstacle set of robot '" + options.robot +
                        "'");
  }
  if (options.json) {
    nlohmann::json list = nlohmann::json::array();
    for (auto& [id, robot] : robots) list.push_back(robot);
    print_json({{"robots", list}});
    return;
  }
  for (const auto& [id, robot] : robots) {
    std::printf("robot %s, environment version %llu: %zu obstacles\n", id.c_str(),
                static_cast<unsigned long long>(robot["environment_version"].get<std::uint64_t>()),
                robot["obstacles"].size());
    for (const auto& obstacle : robot["obstacles"]) std::printf("  %s\n", obstacle.dump().c_str());
  }
}

// ---------------------------------------------------------------- status

struct StatusOptions {
  MeshOptions mesh;
  bool json = false;
};

void run_status(const StatusOptions& options) {
  const dds::Participant participant(domain_config(options.mesh));
  contract::ServiceMonitor monitor(participant);
  // Heartbeats are durable: they arrive once discovery has matched us, well within a second.
  std::this_thread::sleep_for(std::chrono::duration<double>(std::min(options.mesh.wait, 1.5)));
  std::vector<contract::ServiceView> services = monitor.alive();
  std::sort(services.begin(), services.end(), [](const auto& a, const auto& b) {
    return std::tie(a.service_name, a.instance_id) < std::tie(b.service_name, b.instance_id);
  });
  if (options.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& s : services) {
      list.push_back({{"name", s.service_name},
                      {"instance", s.instance_id},
                      {"state", wire::service_state_name(s.state)},
                      {"version", s.version},
                      {"git_commit", s.git_commit},
                      {"host", s.host},
                      {"load", s.load},
                      {"heartbeats", s.heartbeat_count},
                      {"message", s.message}});
    }
    print_json({{"services", list}});
    return;
  }
  if (services.empty()) {
    std::printf("no live service\n");
    return;
  }
  std::printf("%-18s %-28s %-9s %-8s %s\n", "name", "instance", "state", "version", "load");
  for (const auto& s : services) {
    std::printf("%-18s %-28s %-9s %-8s %.2f%s%s\n", s.service_name.c_str(), s.instance_id.c_str(),
                std::string(wire::service_state_name(s.state)).c_str(), s.version.c_str(), s.load,
                s.message.empty() ? "" : "  ", s.message.c_str());
  }
}

}  // namespace

void register_mesh_commands(CLI::App& app) {
  auto plan = std::make_shared<PlanOptions>();
  plan->common.robot.clear();
  CLI::App* plan_command =
      app.add_subcommand("plan", "plan a trajectory with the running planner services");
  add_common_options(*plan_command, plan->common);
  add_mesh_options(*plan_command, plan->mesh);
  add_plan_request_options(*plan_command, plan->request);
  plan_command->add_flag("--offline", plan->offline, "plan in this process, without the services");
  plan_command->add_option("--from", plan->from, "offline: start point X,Y (m, or mm with --mm)");
  plan_command->add_option("--start-mode", plan->start_mode,
                           "offline, with --from: --, -+, +-, ++ or any");
  plan_command->add_option("--obstacles", plan->obstacles, "offline: obstacle YAML file");
  plan_command->add_option("--seed", plan->seed, "offline: seed of the stochastic methods");
  plan_command->add_option("--start", plan->start, "start joints Q1,Q3 (rad, or deg with --deg)");
  plan_command->add_flag("--from-current", plan->from_current,
                         "start where the robot is (its joint state from fivebar-execd)");
  plan_command->callback([plan] { run_plan(*plan); });

  auto obstacles = std::make_shared<ObstacleOptions>();
  CLI::App* obstacles_command =
      app.add_subcommand("obstacles", "set, clear or show the obstacles envd applies");
  obstacles_command->require_subcommand(1);
  const auto add_options = [&](CLI::App* command) {
    add_mesh_options(*command, obstacles->mesh);
    command->add_option("--robot", obstacles->robot, "robot id (empty: the only robot)");
    command->add_flag("--json", obstacles->json, "one JSON object on stdout");
  };
  CLI::App* set = obstacles_command->add_subcommand(
      "set", "replace a robot's obstacles with those of a YAML file");
  set->add_option("file", obstacles->file, "obstacle YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  add_options(set);
  set->callback([obstacles] { send_obstacles(*obstacles, fivebar_OBSTACLES_REPLACE); });
  CLI::App* clear = obstacles_command->add_subcommand("clear", "remove a robot's obstacles");
  add_options(clear);
  clear->callback([obstacles] { send_obstacles(*obstacles, fivebar_OBSTACLES_CLEAR); });
  CLI::App* show =
      obstacles_command->add_subcommand("show", "print the obstacle sets envd publishes");
  add_options(show);
  show->callback([obstacles] { show_obstacles(*obstacles); });

  auto status = std::make_shared<StatusOptions>();
  CLI::App* status_command = app.add_subcommand("status", "list the live services of the mesh");
  add_mesh_options(*status_command, status->mesh);
  status_command->add_flag("--json", status->json, "one JSON object on stdout");
  status_command->callback([status] { run_status(*status); });
}

}  // namespace fivebar::cli
