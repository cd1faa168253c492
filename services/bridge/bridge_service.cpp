#include "bridge/bridge_service.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/foxglove/idl_schemas.hpp"
#include "fivebar/plot/figure.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/names.hpp"

namespace fivebar::bridge {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

/// Samples a reader holds before the oldest is overwritten: 1 s of joint states at 1 kHz, so the
/// bridge never holds a writer back (readers keep the last ones, writers are never blocked).
constexpr std::int32_t kReaderDepth = 1000;
/// Channel ids: the contract's topics from 1 in the order of topics.idl, the derived from 1000.
constexpr std::uint32_t kFirstDerivedId = 1000;
constexpr std::uint32_t kRobot2dId = kFirstDerivedId;
constexpr std::uint32_t kTrackingErrorId = kFirstDerivedId + 1;
constexpr std::uint32_t kServiceHealthId = kFirstDerivedId + 2;
constexpr std::uint32_t kStatusId = kFirstDerivedId + 3;
constexpr std::uint32_t kExecutionId = kFirstDerivedId + 4;
constexpr std::uint32_t kEnvironmentId = kFirstDerivedId + 5;
constexpr std::uint32_t kJointMapId = kFirstDerivedId + 6;
/// The joint maps are large (a cell a degree: 130 000 cells): again every this many seconds.
constexpr unsigned kJointMapEvery = 5;
/// A service whose last heartbeat is older than this is left out of the health channel [s].
constexpr double kForgetAfter = 30.0;

const json kPoint{{"type", "object"},
                  {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}}}};
const json kPointPair{{"type", "array"}, {"items", kPoint}, {"minItems", 2}, {"maxItems", 2}};
const json kNumberPair{
    {"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}};

json object_schema(const std::string& title, json properties) {
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", title},
          {"type", "object"},
          {"properties", std::move(properties)}};
}

/// An array of objects with these properties.
json array_of(json properties) {
  return {{"type", "array"},
          {"items", {{"type", "object"}, {"properties", std::move(properties)}}}};
}

const json& robot_2d_schema() {
  static const json schema = object_schema(
      "fivebar robot drawn in the plane (base frame, metres)",
      {{"robot_id", {{"type", "string"}}},
       {"sequence_number", {{"type", "integer"}}},
       {"stamp", {{"type", "number"}, {"description", "s, CLOCK_MONOTONIC of execd's cycle"}}},
       {"state", {{"type", "string"}}},
       {"working_mode", {{"type", "string"}, {"description", "arm 1 then arm 2, e.g. -+"}}},
       {"base", kPointPair},
       {"motors", kNumberPair},
       {"velocity", {{"type", "array"}, {"description", "rad/s, q1 and q3"}}},
       {"effort", {{"type", "array"}, {"description", "N m, commanded"}}},
       {"desired_motors", {{"type", "array"}, {"description", "rad"}}},
       {"interference", {{"type", "string"}, {"description", "free, restricted or blocked"}}},
       {"distal_angle", {{"type", "number"}, {"description", "rad, between the distal links"}}},
       {"distal_limits",
        {{"type", "object"},
         {"description", "rad: free within `free`, restricted band out to `band`, blocked beyond"},
         {"properties", {{"free", kNumberPair}, {"band", kNumberPair}}}}},
       {"elbows", kPointPair},
       {"tool", kPoint},
       {"desired_tool", kPoint},
       {"links",
        {{"type", "array"}, {"description", "O1-A1, A1-C, O2-A2, A2-C"}, {"items", kPointPair}}}});
  return schema;
}

const json& tracking_error_schema() {
  static const json schema = object_schema(
      "fivebar tracking error",
      {{"robot_id", {{"type", "string"}}},
       {"sequence_number", {{"type", "integer"}}},
       {"stamp", {{"type", "number"}}},
       {"state", {{"type", "string"}}},
       {"joint_error", {{"description", "rad, desired minus measured q1, q3"}}},
       {"joint_error_deg", kNumberPair},
       {"tool_error", {{"type", "number"}, {"description", "m, desired to measured tool point"}}}});
  return schema;
}

const json& service_health_schema() {
  static const json schema = object_schema(
      "fivebar services seen on fivebar/service_status",
      {{"services",
        array_of({{"service_name", {{"type", "string"}}},
                  {"instance_id", {{"type", "string"}}},
                  {"state", {{"type", "string"}}},
                  {"message", {{"type", "string"}}},
                  {"host", {{"type", "string"}}},
                  {"robot_id", {{"type", "string"}}},
                  {"load", {{"type", "number"}}},
                  {"age", {{"type", "number"}, {"description", "s since its last heartbeat"}}},
                  {"alive", {{"type", "boolean"}}}})}});
  return schema;
}

const json& status_schema() {
  static const json schema = object_schema(
      "fivebar-bridge status",
      {{"clients",
        array_of({{"id", {{"type", "integer"}}},
                  {"address", {{"type", "string"}}},
                  {"subprotocol", {{"type", "string"}}},
                  {"subscriptions", {{"type", "integer"}}},
                  {"sent", {{"type", "integer"}}},
                  {"dropped", {{"type", "integer"}, {"description", "messages its queue lost"}}},
                  {"queued_bytes", {{"type", "integer"}}}})},
       {"dropped", {{"type", "integer"}, {"description", "all clients, connected now"}}},
       {"overflow", {{"type", "integer"}, {"description", "lost for every client"}}},
       {"dds_lost", {{"type", "integer"}, {"description", "samples DDS lost or rejected"}}}});
  return schema;
}

const json& execution_schema() {
  static const json schema = object_schema(
      "fivebar execution status",
      {{"robot_id", {{"type", "string"}}},
       {"state", {{"type", "string"}, {"description", "IDLE, EXECUTING, HOLDING, FAULT, ESTOP"}}},
       {"progress", {{"type", "number"}, {"description", "0 to 1"}}},
       {"elapsed", {{"type", "number"}}},
       {"duration", {{"type", "number"}}},
       {"last_command_id", {{"type", "string"}, {"description", "decimal: ids pass 2^53"}}},
       {"last_client_id", {{"type", "string"}}},
       {"last_result", {{"type", "string"}}},
       {"message", {{"type", "string"}}},
       {"control", {{"type", "string"}, {"description", "holder's client id, empty: free"}}}});
  return schema;
}

const json& environment_schema() {
  static const json schema = object_schema(
      "fivebar obstacles of a robot",
      {{"robot_id", {{"type", "string"}}},
       {"environment_version", {{"type", "integer"}}},
       {"tool_radius", {{"type", "number"}}},
       {"obstacles",
        array_of({{"name", {{"type", "string"}}},
                  {"shape", {{"type", "string"}, {"description", "circle, box or polygon"}}},
                  {"center", kPoint},
                  {"radius", {{"type", "number"}}},
                  {"half_extent", kNumberPair},
                  {"angle", {{"type", "number"}}},
                  {"vertices", {{"type", "array"}, {"items", kPoint}}}})}});
  return schema;
}

const json& joint_map_schema() {
  static const json schema = object_schema(
      "fivebar joint-space map of a robot (as fivebar workspace --png draws it)",
      {{"robot_id", {{"type", "string"}}},
       {"environment_version", {{"type", "integer"}}},
       {"resolution", {{"type", "number"}, {"description", "rad per cell, both axes"}}},
       {"origin", {{"type", "array"}, {"description", "rad, q1 and q3 of cell (0, 0)'s corner"}}},
       {"size", {{"type", "array"}, {"description", "cells along q1 and q3; one period, 2 pi"}}},
       {"cells",
        {{"type", "string"},
         {"description", "a letter per cell of `legend`, row-major: index = i3 * size[0] + i1"}}},
       {"legend",
        {{"type", "object"},
         {"description", "per letter: name (e.g. '-+ restricted') and colour (#rrggbb)"}}}});
  return schema;
}

foxglove::Channel json_channel(std::uint32_t id, const char* topic, const char* schema_name,
                               const json& schema) {
  return {id, topic, "json", schema_name, "jsonschema", schema.dump()};
}

json point(const kinematics::Vec2& p) {
  return {{"x", p.x()}, {"y", p.y()}};
}

/// "#rrggbb" of a colour of the pictures' palette.
std::string hex(const plot::Color& colour) {
  const auto byte = [](double channel) {
    return static_cast<unsigned>(std::lround(std::clamp(channel, 0.0, 1.0) * 255.0));
  };
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "#%02x%02x%02x", byte(colour.r), byte(colour.g),
                byte(colour.b));
  return text.data();
}

/// The letters of a joint map's cells: free and restricted per working mode (the colours of
/// `fivebar workspace --png`), then the blocked cells by why.
struct MapLetters {
  static constexpr std::array<char, 4> kFree{'a', 'b', 'c', 'd'};        ///< --, -+, +-, ++
  static constexpr std::array<char, 4> kRestricted{'A', 'B', 'C', 'D'};  ///< in the band
  static constexpr char kInterference = 'i';
  static constexpr char kObstacle = 'o';
  static constexpr char kDisassembled = 'u';

  static json legend() {
    json legend = json::object();
    for (const model::WorkingMode mode : model::kAllWorkingModes) {
      const auto m = static_cast<std::size_t>(mode);
      const std::string name(model::to_string(mode));
      const plot::Color colour = plot::palette::kWorkingModes[m];
      legend[std::string(1, kFree[m])] = {{"name", name + " free"}, {"colour", hex(colour)}};
      legend[std::string(1, kRestricted[m])] = {
          {"name", name + " restricted"},
          {"colour", hex(plot::palette::lighten(colour, plot::palette::kRestrictedTint))}};
    }
    legend[std::string(1, kInterference)] = {{"name", "interference"},
                                             {"colour", hex(plot::palette::kInterference)}};
    legend[std::string(1, kObstacle)] = {{"name", "obstacle"},
                                         {"colour", hex(plot::palette::kObstacle)}};
    legend[std::string(1, kDisassembled)] = {{"name", "chain cannot close"},
                                             {"colour", hex(plot::palette::kDisassembled)}};
    return legend;
  }
};

/// Now on the wall clock [ns since the epoch], for the bridge's own messages.
std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

void BridgeOptions::validate() const {
  if (bind.empty()) throw dds::UsageError("--bind: empty address");
  if (port < 0 || port > 65535) throw dds::UsageError("--port: outside [0, 65535]");
  if (!(client_queue_kb >= 1.0 && client_queue_kb <= 1024.0 * 1024.0)) {
    throw dds::UsageError("--client-queue-kb: outside [1, 1048576] KiB");
  }
  if (robots.empty()) throw dds::UsageError("--robot: none given");
  if (!web_dir.empty() && !std::filesystem::is_regular_file(web_dir + "/index.html")) {
    throw dds::UsageError("--web-dir " + web_dir + ": no index.html there");
  }
}

BridgeService::BridgeService(const dds::Participant& participant, BridgeOptions options,
                             std::shared_ptr<spdlog::logger> logger)
    : options_(std::move(options)), logger_(std::move(logger)), waitset_(participant) {
  options_.validate();
  for (const std::string& name : options_.robots) {
    model::RobotModel robot = model::resolve_robot(name);
    const std::string id = robot.name;
    robots_.emplace(id, kinematics::FiveBar(std::move(robot)));
  }
  std::uint32_t channel_id = 0;
  for (const dds::TopicEntry& entry : contract::topic_catalog()) {
    dds::UntypedTopic topic(participant, entry);
    dds::SerializedReader reader(participant, topic,
                                 dds::reader_qos(entry.profile).keep_last(kReaderDepth));
    streams_.push_back(std::make_unique<Stream>(
        Stream{&entry, ++channel_id, std::move(topic), std::move(reader)}));
  }
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    waitset_.attach(streams_[i]->reader.data_condition(), static_cast<dds_attach_t>(i));
  }
  foxglove::ServerOptions server;
  server.bind = options_.bind;
  server.port = static_cast<std::uint16_t>(options_.port);
  server.client_queue_bytes = static_cast<std::size_t>(options_.client_queue_kb * 1024.0);
  server.backlog_bytes = std::max(server.backlog_bytes, server.client_queue_bytes);
  server.http_root = options_.web_dir;
  foxglove::ServiceTable services;
  if (!options_.read_only) {
    actions_ = std::make_unique<PanelActions>(
        participant, robots_,
        [this](std::uint64_t client, const foxglove::ServiceCall& call, bool ok, std::string text) {
          if (ok) {
            server_->respond(client, call, std::move(text));
          } else {
            server_->fail_call(client, call, std::move(text));
          }
        });
    services.services = panel_services();
    services.on_call = [this](std::uint64_t client, foxglove::ServiceCall call) {
      actions_->call(client, std::move(call));
    };
  }
  server_ = std::make_unique<foxglove::Server>(server, channels(), logger_, std::move(services));
}

BridgeService::~BridgeService() {
  stop();
}

std::vector<foxglove::Channel> BridgeService::channels() const {
  std::vector<foxglove::Channel> list;
  for (const auto& stream : streams_) {
    const dds::TopicEntry& entry = *stream->entry;
    const std::string_view schema = foxglove::idl_schema(entry.type_name);
    if (schema.empty()) {
      throw std::logic_error("no IDL text for " + std::string(entry.type_name));
    }
    list.push_back({stream->channel_id, std::string(entry.name), "cdr",
                    std::string(entry.type_name), "omgidl", std::string(schema)});
  }
  list.push_back(
      json_channel(kRobot2dId, derived::kRobot2d, "fivebar_bridge.Robot2d", robot_2d_schema()));
  list.push_back(json_channel(kTrackingErrorId, derived::kTrackingError,
                              "fivebar_bridge.TrackingError", tracking_error_schema()));
  list.push_back(json_channel(kServiceHealthId, derived::kServiceHealth,
                              "fivebar_bridge.ServiceHealth", service_health_schema()));
  list.push_back(
      json_channel(kStatusId, derived::kStatus, "fivebar_bridge.Status", status_schema()));
  list.push_back(json_channel(kExecutionId, derived::kExecution, "fivebar_bridge.Execution",
                              execution_schema()));
  list.push_back(json_channel(kEnvironmentId, derived::kEnvironment, "fivebar_bridge.Environment",
                              environment_schema()));
  list.push_back(
      json_channel(kJointMapId, derived::kJointMap, "fivebar_bridge.JointMap", joint_map_schema()));
  return list;
}

void BridgeService::serve(std::chrono::milliseconds max_wait) {
  std::array<dds_attach_t, 32> triggered{};
  static_cast<void>(waitset_.wait(triggered, DDS_MSECS(max_wait.count())));
  for (auto& stream : streams_) drain(*stream);
  if (Clock::now() >= next_periodic_) {
    next_periodic_ = Clock::now() + std::chrono::seconds(1);
    publish_periodic();
  }
}

void BridgeService::drain(Stream& stream) {
  const std::string_view topic = stream.entry->name;
  const bool monitor = topic == fivebar_topic_names_JOINT_STATE_MONITOR;
  const bool services = topic == fivebar_topic_names_SERVICE_STATUS;
  const bool execution = topic == fivebar_topic_names_EXECUTION_STATUS;
  const bool obstacles = topic == fivebar_topic_names_OBSTACLE_SET;
  const bool map = topic == fivebar_topic_names_JOINT_SPACE_MAP;
  auto forward = [&](dds::SerializedView bytes, const dds_sample_info_t& info) {
    const auto timestamp_ns = static_cast<std::uint64_t>(info.source_timestamp);
    server_->publish(stream.channel_id, timestamp_ns, bytes.data(), bytes.size());
    if (monitor) derive_from_joint_state(bytes, timestamp_ns);
    if (services) keep_health(bytes);
    if (execution) derive_from_execution_status(bytes, timestamp_ns);
    if (obstacles) keep_obstacles(bytes);
    if (map) keep_joint_map(bytes);
  };
  while (stream.reader.take(forward).count == dds::SerializedReader::kBatch) {
  }
}

void BridgeService::derive_from_joint_state(dds::SerializedView bytes, std::uint64_t timestamp_ns) {
  const bool drawing = server_->subscribed(kRobot2dId);
  const bool tracking = server_->subscribed(kTrackingErrorId);
  if (!(drawing || tracking || actions_) || !dds::deserialize(bytes, joint_state_)) return;
  const fivebar_JointState& state = *joint_state_;
  if (actions_) {
    actions_->observe(std::string(dds::view(state.robot_id)),
                      {state.position[0], state.position[1]});
  }
  if (!(drawing || tracking)) return;
  const auto robot = robots_.find(dds::view(state.robot_id));
  if (robot == robots_.end()) return;
  const kinematics::FiveBar& five_bar = robot->second;
  const auto measured = five_bar.pose({state.position[0], state.position[1]});
  const auto desired = five_bar.pose({state.desired_position[0], state.desired_position[1]});
  if (!measured) return;
  const json common{{"robot_id", dds::view(state.robot_id)},
                    {"sequence_number", state.sequence_number},
                    {"stamp", state.stamp},
                    {"state", wire::state_name(state.state)}};
  if (drawing) {
    json message = common;
    const kinematics::Pose& p = *measured;
    message["working_mode"] = model::to_string(five_bar.working_mode(p));
    message["base"] = {point(p.base_1), point(p.base_2)};
    message["motors"] = {state.position[0], state.position[1]};
    message["velocity"] = {state.velocity[0], state.velocity[1]};
    message["effort"] = {state.effort[0], state.effort[1]};
    message["desired_motors"] = {state.desired_position[0], state.desired_position[1]};
    const kinematics::Interference interference = five_bar.interference(p);
    const model::InterferenceLimits& limits = five_bar.robot().interference;
    message["interference"] = kinematics::to_string(interference.state);
    message["distal_angle"] = interference.distal_angle;
    message["distal_limits"] = {
        {"free", {limits.distal_angle_min, limits.distal_angle_max}},
        {"band", {limits.restricted_angle_min, limits.restricted_angle_max}}};
    message["elbows"] = {point(p.elbow_1), point(p.elbow_2)};
    message["tool"] = point(p.tool);
    message["desired_tool"] = desired ? point(desired->tool) : json(nullptr);
    message["links"] = {{point(p.base_1), point(p.elbow_1)},
                        {point(p.elbow_1), point(p.tool)},
                        {point(p.base_2), point(p.elbow_2)},
                        {point(p.elbow_2), point(p.tool)}};
    publish_json(kRobot2dId, timestamp_ns, message.dump());
  }
  if (tracking) {
    json message = common;
    const double to_deg = 180.0 / M_PI;
    message["joint_error"] = {state.position_error[0], state.position_error[1]};
    message["joint_error_deg"] = {state.position_error[0] * to_deg,
                                  state.position_error[1] * to_deg};
    message["tool_error"] = desired ? json((desired->tool - measured->tool).norm()) : json(nullptr);
    publish_json(kTrackingErrorId, timestamp_ns, message.dump());
  }
}

void BridgeService::keep_health(dds::SerializedView bytes) {
  if (!dds::deserialize(bytes, service_status_)) return;
  const fivebar_ServiceStatus& status = *service_status_;
  Health& health = health_[{std::string(dds::view(status.service_name)),
                            std::string(dds::view(status.instance_id))}];
  health.status = status;
  health.received = Clock::now();
}

void BridgeService::derive_from_execution_status(dds::SerializedView bytes,
                                                 std::uint64_t timestamp_ns) {
  if (!server_->subscribed(kExecutionId) || !dds::deserialize(bytes, execution_status_)) return;
  const fivebar_ExecutionStatus& status = *execution_status_;
  publish_json(kExecutionId, timestamp_ns,
               json{{"robot_id", dds::view(status.robot_id)},
                    {"state", wire::state_name(status.state)},
                    {"progress", status.progress},
                    {"elapsed", status.elapsed},
                    {"duration", status.duration},
                    {"last_command_id", std::to_string(status.last_command_id)},
                    {"last_client_id", dds::view(status.last_client_id)},
                    {"last_result", wire::result_name(status.last_result)},
                    {"message", dds::view(status.message)},
                    {"control", dds::view(status.control.client_id)}}
                   .dump());
}

void BridgeService::keep_obstacles(dds::SerializedView bytes) {
  if (!dds::deserialize(bytes, obstacle_set_)) return;
  const fivebar_ObstacleSet& set = *obstacle_set_;
  constexpr std::array kShapes{"circle", "box", "polygon"};
  json obstacles = json::array();
  for (std::uint32_t i = 0; i < set.obstacles._length; ++i) {
    const fivebar_Obstacle& obstacle = set.obstacles._buffer[i];
    json vertices = json::array();
    for (std::uint32_t k = 0; k < obstacle.vertices._length; ++k) {
      vertices.push_back(
          {{"x", obstacle.vertices._buffer[k].x}, {"y", obstacle.vertices._buffer[k].y}});
    }
    const auto shape = static_cast<std::size_t>(obstacle.shape);
    obstacles.push_back({{"name", dds::view(obstacle.name)},
                         {"shape", shape < kShapes.size() ? kShapes[shape] : "unknown"},
                         {"center", {{"x", obstacle.center.x}, {"y", obstacle.center.y}}},
                         {"radius", obstacle.radius},
                         {"half_extent", {obstacle.half_extent[0], obstacle.half_extent[1]}},
                         {"angle", obstacle.angle},
                         {"vertices", std::move(vertices)}});
  }
  const std::string robot_id(dds::view(set.robot_id));
  obstacles_[robot_id] = json{
      {"robot_id", robot_id},
      {"environment_version", set.environment_version},
      {"tool_radius", set.tool_radius},
      {"obstacles",
       std::move(obstacles)}}.dump();
  publish_json(kEnvironmentId, wall_ns(), obstacles_[robot_id]);
}

void BridgeService::keep_joint_map(dds::SerializedView bytes) {
  if (!dds::deserialize(bytes, joint_space_map_)) return;
  const fivebar_JointSpaceMap& map = *joint_space_map_;
  const std::string robot_id(dds::view(map.robot_id));
  const auto robot = robots_.find(robot_id);
  const std::size_t n1 = map.size[0], n3 = map.size[1];
  if (robot == robots_.end() || map.states._length != n1 * n3) return;
  // The working mode of a free or restricted cell is its centre's, as the pictures colour it.
  std::string cells(n1 * n3, MapLetters::kInterference);
  for (std::size_t i3 = 0; i3 < n3; ++i3) {
    for (std::size_t i1 = 0; i1 < n1; ++i1) {
      const std::size_t index = i3 * n1 + i1;
      const auto state = static_cast<fivebar_CellState>(map.states._buffer[index]);
      if (state == fivebar_CELL_FREE || state == fivebar_CELL_RESTRICTED) {
        const kinematics::Joints q(
            map.origin[0] + (static_cast<double>(i1) + 0.5) * map.resolution,
            map.origin[1] + (static_cast<double>(i3) + 0.5) * map.resolution);
        const auto mode = robot->second.working_mode(q);
        if (!mode) continue;
        const auto m = static_cast<std::size_t>(*mode);
        cells[index] =
            state == fivebar_CELL_FREE ? MapLetters::kFree[m] : MapLetters::kRestricted[m];
      } else if (state == fivebar_CELL_OBSTACLE) {
        cells[index] = MapLetters::kObstacle;
      } else if (state == fivebar_CELL_UNASSEMBLABLE) {
        cells[index] = MapLetters::kDisassembled;
      }
    }
  }
  static const json legend = MapLetters::legend();
  joint_maps_[robot_id] = json{
      {"robot_id", robot_id},
      {"environment_version", map.environment_version},
      {"resolution", map.resolution},
      {"origin", {map.origin[0], map.origin[1]}},
      {"size", {n1, n3}},
      {"cells", std::move(cells)},
      {"legend", legend}}.dump();
  publish_json(kJointMapId, wall_ns(), joint_maps_[robot_id]);
}

void BridgeService::publish_json(std::uint32_t channel_id, std::uint64_t timestamp_ns,
                                 const std::string& text) {
  server_->publish(channel_id, timestamp_ns, text.data(), text.size());
}

void BridgeService::publish_periodic() {
  const auto now = Clock::now();
  std::erase_if(health_, [&](const auto& item) {
    return std::chrono::duration<double>(now - item.second.received).count() > kForgetAfter;
  });
  json services = json::array();
  for (const auto& [key, health] : health_) {
    const fivebar_ServiceStatus& s = health.status;
    const double age = std::chrono::duration<double>(now - health.received).count();
    services.push_back({{"service_name", key.first},
                        {"instance_id", key.second},
                        {"state", wire::service_state_name(s.state)},
                        {"message", dds::view(s.message)},
                        {"host", dds::view(s.host)},
                        {"robot_id", dds::view(s.robot_id)},
                        {"load", s.load},
                        {"age", age},
                        {"alive", age < 3.0 * std::max(s.period, 1.0)}});
  }
  publish_json(kServiceHealthId, wall_ns(), json{{"services", services}}.dump());
  // The obstacles change seldom: again every second, for the clients that came since.
  for (const auto& [robot_id, text] : obstacles_) publish_json(kEnvironmentId, wall_ns(), text);
  if (periodic_count_++ % kJointMapEvery == 0) {
    for (const auto& [robot_id, text] : joint_maps_) publish_json(kJointMapId, wall_ns(), text);
  }

  json clients = json::array();
  std::uint64_t dropped = 0;
  for (const foxglove::ClientStats& client : server_->clients()) {
    dropped += client.dropped;
    clients.push_back({{"id", client.id},
                       {"address", client.address},
                       {"subprotocol", client.subprotocol},
                       {"subscriptions", client.subscriptions},
                       {"sent", client.sent},
                       {"dropped", client.dropped},
                       {"queued_bytes", client.queued_bytes}});
    std::uint64_t& reported = reported_drops_[client.id];
    if (client.dropped > reported) {
      logger_->warn("client {} ({}) too slow: {} messages dropped so far", client.id,
                    client.address, client.dropped);
      reported = client.dropped;
    }
  }
  std::uint64_t dds_lost = 0;
  for (const auto& stream : streams_) dds_lost += stream->reader.losses().total();
  publish_json(kStatusId, wall_ns(),
               json{{"clients", clients},
                    {"dropped", dropped},
                    {"overflow", server_->overflow()},
                    {"dds_lost", dds_lost}}
                   .dump());
}

std::string BridgeService::summary() const {
  const auto clients = server_->clients();
  std::uint64_t dropped = 0;
  for (const auto& client : clients) dropped += client.dropped;
  return std::to_string(clients.size()) + " clients, " + std::to_string(dropped) +
         " messages dropped";
}

void BridgeService::stop() {
  if (server_) server_->stop();
}

}  // namespace fivebar::bridge
