#include "fivebar/log_decode.hpp"

#include <array>
#include <map>
#include <ostream>

#include "fivebar/contract/types.hpp"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/names.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::cli {
namespace {

using Json = nlohmann::ordered_json;

/// The contract's name of an enum value (libs/wire), the number when out of range.
template <class Enum>
Json name_of(Enum value, std::string_view (*name)(Enum) noexcept) {
  const std::string_view text = name(value);
  if (text == "unknown" || text == "UNKNOWN") return static_cast<int>(value);
  return text;
}

Json pair(const double (&values)[2]) {
  return Json::array({values[0], values[1]});
}

Json point(const fivebar_Point2& p) {
  return Json::array({p.x, p.y});
}

/// A JSON array of the elements of a sequence, each as `convert` gives it.
template <class Sequence, class Convert>
Json array_of(const Sequence& sequence, Convert convert) {
  Json list = Json::array();
  for (const auto& element : dds::elements(sequence)) list.push_back(convert(element));
  return list;
}

/// The key of a request, a command or their reply, then `fields`.
template <class T>
Json keyed(const T& s, const Json& fields) {
  Json sample{{"client_id", dds::view(s.client_id)}};
  if constexpr (requires { s.request_id; }) {
    sample["request_id"] = s.request_id;
  } else {
    sample["command_id"] = s.command_id;
  }
  sample.update(fields);
  return sample;
}

/// A reply's key, verdict and reason, then `fields`.
template <class T>
Json verdict_of(const T& s, const Json& fields) {
  Json reply = keyed(s, {{"accepted", s.accepted}, {"reason", dds::view(s.reason)}});
  reply.update(fields);
  return reply;
}

Json obstacle_json(const fivebar_Obstacle& o) {
  return {{"name", dds::view(o.name)},
          {"shape", name_of(o.shape, wire::obstacle_shape_name)},
          {"center", point(o.center)},
          {"radius", o.radius},
          {"half_extent", pair(o.half_extent)},
          {"angle", o.angle},
          {"vertices", array_of(o.vertices, point)}};
}

Json to_json(const fivebar_ConstraintSummary& c) {
  return {{"max_velocity", c.max_velocity},
          {"max_acceleration_kinematic", c.max_acceleration_kinematic},
          {"max_acceleration_dynamic", c.max_acceleration_dynamic},
          {"max_jerk", c.max_jerk},
          {"max_torque", c.max_torque}};
}

Json to_json(const fivebar_JointState& s) {
  return {{"robot_id", dds::view(s.robot_id)},
          {"sequence_number", s.sequence_number},
          {"stamp", s.stamp},
          {"position", pair(s.position)},
          {"velocity", pair(s.velocity)},
          {"effort", pair(s.effort)},
          {"desired_position", pair(s.desired_position)},
          {"desired_velocity", pair(s.desired_velocity)},
          {"position_error", pair(s.position_error)},
          {"state", name_of(s.state, wire::state_name)},
          {"working_mode", wire::mode_name(s.working_mode)}};
}

Json to_json(const fivebar_ExecutionStatus& s) {
  return {{"robot_id", dds::view(s.robot_id)},
          {"state", name_of(s.state, wire::state_name)},
          {"active_client_id", dds::view(s.active_client_id)},
          {"active_command_id", s.active_command_id},
          {"progress", s.progress},
          {"elapsed", s.elapsed},
          {"duration", s.duration},
          {"tracking_error", pair(s.tracking_error)},
          {"max_tracking_error", pair(s.max_tracking_error)},
          {"last_client_id", dds::view(s.last_client_id)},
          {"last_command_id", s.last_command_id},
          {"last_result", name_of(s.last_result, wire::result_name)},
          {"message", dds::view(s.message)},
          {"timing", loop_timing_json(s.timing)},
          {"control", control_holder_json(s.control)},
          {"control_change", dds::view(s.control_change)},
          {"control_changes", s.control_changes}};
}

Json to_json(const fivebar_ServiceStatus& s) {
  return {{"service_name", dds::view(s.service_name)},
          {"instance_id", dds::view(s.instance_id)},
          {"state", name_of(s.state, wire::service_state_name)},
          {"version", dds::view(s.version)},
          {"git_commit", dds::view(s.git_commit)},
          {"host", dds::view(s.host)},
          {"pid", s.pid},
          {"robot_id", dds::view(s.robot_id)},
          {"load", s.load},
          {"queue_depth", s.queue_depth},
          {"uptime", s.uptime},
          {"period", s.period},
          {"heartbeat_count", s.heartbeat_count},
          {"message", dds::view(s.message)}};
}

Json to_json(const fivebar_LoggerStatus& s) {
  const Json topics = array_of(s.topics, [](const fivebar_TopicCount& topic) {
    return Json{{"topic_name", dds::view(topic.topic_name)},
                {"samples", topic.samples},
                {"lost", topic.lost}};
  });
  return {{"logger_id", dds::view(s.logger_id)},
          {"state", name_of(s.state, wire::logger_state_name)},
          {"file_name", dds::view(s.file_name)},
          {"directory", dds::view(s.directory)},
          {"run_start", s.run_start},
          {"duration", s.duration},
          {"samples", s.samples},
          {"lost", s.lost},
          {"bytes", s.bytes},
          {"files", s.files},
          {"topics", topics},
          {"message", dds::view(s.message)}};
}

Json to_json(const fivebar_PlanRequest& s) {
  return keyed(s, {{"robot_id", dds::view(s.robot_id)},
                   {"start_from_current", s.start_from_current},
                   {"start_position", pair(s.start_position)},
                   {"goal", point(s.goal)},
                   {"goal_mode", wire::mode_name(s.goal_mode)},
                   {"method", wire::method_name(s.method)},
                   {"search", wire::search_name(s.search)},
                   {"limits",
                    {{"max_velocity", pair(s.limits.max_velocity)},
                     {"max_acceleration", pair(s.limits.max_acceleration)},
                     {"max_jerk", pair(s.limits.max_jerk)},
                     {"max_torque", pair(s.limits.max_torque)}}},
                   {"cartesian_path", array_of(s.cartesian_path, point)},
                   {"sample_period", s.sample_period},
                   {"timeout", s.timeout},
                   {"environment_version", s.environment_version},
                   {"planner_id", dds::view(s.planner_id)}});
}

/// An execution command without its points (their number only), as a plan response.
Json to_json(const fivebar_ExecutionCommand& s) {
  return keyed(s, {{"robot_id", dds::view(s.robot_id)},
                   {"kind", name_of(s.kind, wire::command_kind_name)},
                   {"preempt", s.preempt},
                   {"repeat", s.repeat},
                   {"plan_request_id", s.plan_request_id},
                   {"point_count", s.points._length},
                   {"host", dds::view(s.host)},
                   {"keep_control", s.keep_control}});
}

Json to_json(const fivebar_ExecutionAck& s) {
  return verdict_of(s, {{"robot_id", dds::view(s.robot_id)},
                        {"refused_by_control", s.refused_by_control},
                        {"control", control_holder_json(s.control)}});
}

Json to_json(const fivebar_LoggerCommand& s) {
  return keyed(s, {{"logger_id", dds::view(s.logger_id)},
                   {"action", name_of(s.action, wire::logger_action_name)},
                   {"file_name", dds::view(s.file_name)},
                   {"topic_names",
                    array_of(s.topic_names, [](const auto& name) { return dds::view(name); })}});
}

Json to_json(const fivebar_LoggerReply& s) {
  return verdict_of(s,
                    {{"logger_id", dds::view(s.logger_id)}, {"file_name", dds::view(s.file_name)}});
}

Json to_json(const fivebar_ObstacleCommand& s) {
  return keyed(s, {{"robot_id", dds::view(s.robot_id)},
                   {"action", name_of(s.action, wire::obstacle_action_name)},
                   {"obstacles", array_of(s.obstacles, obstacle_json)},
                   {"tool_radius", s.tool_radius},
                   {"links_must_clear", s.links_must_clear}});
}

Json to_json(const fivebar_ObstacleReply& s) {
  return verdict_of(
      s, {{"robot_id", dds::view(s.robot_id)}, {"environment_version", s.environment_version}});
}

Json to_json(const fivebar_ObstacleSet& s) {
  return {{"robot_id", dds::view(s.robot_id)},
          {"environment_version", s.environment_version},
          {"obstacles", array_of(s.obstacles, obstacle_json)},
          {"tool_radius", s.tool_radius},
          {"links_must_clear", s.links_must_clear}};
}

Json to_json(const fivebar_RobotDescription& s) {
  return {{"robot_id", dds::view(s.robot_id)},
          {"name", dds::view(s.name)},
          {"proximal_length", pair(s.proximal_length)},
          {"distal_length", pair(s.distal_length)},
          {"base_distance", s.base_distance},
          {"link_width", s.link_width},
          {"min_proximal_gap", s.min_proximal_gap},
          {"distal_angle_min", s.distal_angle_min},
          {"distal_angle_max", s.distal_angle_max},
          {"restricted_angle_min", s.restricted_angle_min},
          {"restricted_angle_max", s.restricted_angle_max},
          {"planning", to_json(s.planning)},
          {"robot", to_json(s.robot)},
          {"restricted", to_json(s.restricted)},
          {"peak_torque", s.peak_torque},
          {"working_modes", array_of(s.working_modes, wire::mode_name)},
          {"content_hash", dds::view(s.content_hash)},
          {"source", dds::view(s.source)}};
}

/// A map without its cells, boxes and adjacency (their numbers only), so that CSV rows stay one
/// line.
Json to_json(const fivebar_JointSpaceMap& s) {
  return {{"robot_id", dds::view(s.robot_id)},
          {"environment_version", s.environment_version},
          {"content_hash", dds::view(s.content_hash)},
          {"resolution", s.resolution},
          {"origin", pair(s.origin)},
          {"size", Json::array({s.size[0], s.size[1]})},
          {"cell_count", s.states._length},
          {"box_count", s.boxes._length},
          {"adjacency_count", s.adjacency._length / 2},
          {"compute_time", s.compute_time}};
}

/// A plan response without its points (their number only), so that CSV rows stay one line.
Json to_json(const fivebar_PlanResponse& s) {
  return keyed(s, {{"status", wire::status_name(s.status)},
                   {"message", dds::view(s.message)},
                   {"planner_id", dds::view(s.planner_id)},
                   {"method", wire::method_name(s.method)},
                   {"start_mode", wire::mode_name(s.start_mode)},
                   {"goal_mode", wire::mode_name(s.goal_mode)},
                   {"duration", s.duration},
                   {"planning_time", s.planning_time},
                   {"environment_version", s.environment_version},
                   {"point_count", s.points._length}});
}

template <dds::Message T>
Decoder decoder() {
  return [](dds::SerializedView bytes) -> std::optional<DecodedSample> {
    dds::Sample<T> sample;
    if (!dds::deserialize(bytes, sample)) return std::nullopt;
    return to_json(*sample);
  };
}

const std::map<std::string, Decoder, std::less<>>& decoders() {
  static const std::map<std::string, Decoder, std::less<>> table = [] {
    std::map<std::string, Decoder, std::less<>> t;
    const auto add = [&]<dds::Message T>(T*) {
      t.emplace(dds::TypeSupport<T>::descriptor->m_typename, decoder<T>());
    };
    add(static_cast<fivebar_JointState*>(nullptr));
    add(static_cast<fivebar_ExecutionStatus*>(nullptr));
    add(static_cast<fivebar_ServiceStatus*>(nullptr));
    add(static_cast<fivebar_LoggerStatus*>(nullptr));
    add(static_cast<fivebar_PlanResponse*>(nullptr));
    add(static_cast<fivebar_PlanRequest*>(nullptr));
    add(static_cast<fivebar_ExecutionCommand*>(nullptr));
    add(static_cast<fivebar_ExecutionAck*>(nullptr));
    add(static_cast<fivebar_LoggerCommand*>(nullptr));
    add(static_cast<fivebar_LoggerReply*>(nullptr));
    add(static_cast<fivebar_ObstacleCommand*>(nullptr));
    add(static_cast<fivebar_ObstacleReply*>(nullptr));
    add(static_cast<fivebar_ObstacleSet*>(nullptr));
    add(static_cast<fivebar_RobotDescription*>(nullptr));
    add(static_cast<fivebar_JointSpaceMap*>(nullptr));
    return t;
  }();
  return table;
}

void flatten(const Json& value, const std::string& name,
             std::vector<std::pair<std::string, const Json*>>& out) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items())
      flatten(item, name.empty() ? key : name + "." + key, out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i)
      flatten(value[i], name + "_" + std::to_string(i), out);
  } else {
    out.emplace_back(name, &value);
  }
}

/// A CSV field: numbers as JSON prints them, text quoted when it must be.
std::string csv_field(const Json& value) {
  if (!value.is_string()) return value.dump();
  const auto& text = value.get_ref<const std::string&>();
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

const Decoder* find_decoder(std::string_view type_name) {
  const auto& table = decoders();
  const auto it = table.find(type_name);
  return it == table.end() ? nullptr : &it->second;
}

std::vector<std::string> decodable_types() {
  std::vector<std::string> names;
  for (const auto& [name, decoder] : decoders()) names.push_back(name);
  return names;
}

void CsvWriter::row(const nlohmann::ordered_json& values) {
  std::vector<std::pair<std::string, const Json*>> fields;
  flatten(values, "", fields);
  if (columns_.empty()) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      columns_.push_back(fields[i].first);
      out_ << (i == 0 ? "" : ",") << fields[i].first;
    }
    out_ << "\n";
  }
  std::map<std::string_view, const Json*> by_name;
  for (const auto& [name, value] : fields) by_name.emplace(name, value);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const auto it = by_name.find(columns_[i]);
    out_ << (i == 0 ? "" : ",") << (it == by_name.end() ? std::string() : csv_field(*it->second));
  }
  out_ << "\n";
}

DecodedSample loop_timing_json(const fivebar_LoopTiming& t) {
  return {{"period", t.period},
          {"lateness_last", t.lateness_last},
          {"lateness_mean", t.lateness_mean},
          {"lateness_p99", t.lateness_p99},
          {"lateness_max", t.lateness_max},
          {"compute_max", t.compute_max},
          {"cycles", t.cycles},
          {"overruns", t.overruns}};
}

DecodedSample control_holder_json(const fivebar_ControlHolder& holder) {
  return {{"client_id", dds::view(holder.client_id)},
          {"host", dds::view(holder.host)},
          {"since", holder.since},
          {"for_run", holder.for_run}};
}

}  // namespace fivebar::cli
