#include "bridge/panel_actions.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/mesh_client/requests.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::bridge {
namespace {

using nlohmann::json;

/// Points of a plan sent back for drawing, at most (the plan itself stays in the bridge).
constexpr std::size_t kDrawnPoints = 200;

enum class ServiceId : std::uint32_t { Plan = 1, Execute, Stop, Hold, Reset, Estop };

constexpr std::uint32_t id_of(ServiceId service) {
  return static_cast<std::uint32_t>(service);
}

std::string schema(const std::string& title, json properties) {
  return json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"title", title},
              {"type", "object"},
              {"properties", std::move(properties)}}
      .dump();
}

const json kRobotId{{"type", "string"}, {"description", "empty: the only robot"}};
const json kAck = {{"accepted", {{"type", "boolean"}}},
                   {"reason", {{"type", "string"}}},
                   {"command_id", {{"type", "string"}, {"description", "decimal"}}},
                   {"robot_id", {{"type", "string"}}}};

/// The text field `name` of a request, `absent` when it has none; invalid_argument when it is
/// not a string.
std::string text_of(const json& request, const char* name, const char* absent) {
  const auto field = request.find(name);
  if (field == request.end()) return absent;
  if (!field->is_string()) throw std::invalid_argument(std::string(name) + " must be a string");
  return field->get<std::string>();
}

/// A planner or executor matched within this [ns].
constexpr dds_duration_t kMatchTimeout = DDS_SECS(5);

/// A plan request's `limits` (each absent: 0, the robot's; one value for both joints, or [motor 1,
/// motor 2]), judged by the planner as the CLI's.
fivebar_MotionLimits limits_of(const json& request) {
  fivebar_MotionLimits limits{};
  const auto given = request.find("limits");
  if (given == request.end()) return limits;
  if (!given->is_object()) throw std::invalid_argument("limits must be a JSON object");
  for (const auto& [name, value] : given->items()) {
    const auto field = std::ranges::find(wire::kMotionLimitFields, name,
                                         [](const auto& f) { return std::string_view(f.name); });
    if (field == wire::kMotionLimitFields.end()) {
      throw std::invalid_argument("limits." + name +
                                  ": not max_velocity, max_acceleration, max_jerk or max_torque");
    }
    const bool per_joint =
        value.is_array() && value.size() == 2 && value[0].is_number() && value[1].is_number();
    if (!value.is_number() && !per_joint) {
      throw std::invalid_argument("limits." + name +
                                  " must be a number (both motors) or [motor 1, motor 2]");
    }
    double(&joints)[2] = limits.*(field->wire);
    joints[0] = (per_joint ? value[0] : value).get<double>();
    joints[1] = (per_joint ? value[1] : value).get<double>();
  }
  return limits;
}

}  // namespace

JobQueue::JobQueue()
    : thread_([this] {
        std::unique_lock lock(mutex_);
        for (;;) {
          wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
          if (jobs_.empty()) return;
          auto job = std::move(jobs_.front());
          jobs_.pop_front();
          lock.unlock();
          job();
          lock.lock();
        }
      }) {}

JobQueue::~JobQueue() {
  {
    std::scoped_lock lock(mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

void JobQueue::push(std::function<void()> job) {
  {
    std::scoped_lock lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_all();
}

std::vector<foxglove::Service> panel_services() {
  const std::string robot_only = schema("robot", {{"robot_id", kRobotId}});
  const std::string ack = schema("execd's ack", kAck);
  const auto command = [&](ServiceId id, const char* name) {
    return foxglove::Service{id_of(id), name, "fivebar_bridge.Command", robot_only, ack};
  };
  return {
      {id_of(ServiceId::Plan), "fivebar/plan", "fivebar_bridge.Plan",
       schema("plan from where the robot is to a goal",
              {{"robot_id", kRobotId},
               {"goal", {{"type", "array"}, {"description", "x, y [m]"}}},
               {"method", {{"type", "string"}, {"description", "auto, time-optimal, ..."}}},
               {"goal_mode", {{"type", "string"}, {"description", "--, -+, +-, ++ or any"}}},
               {"search",
                {{"type", "string"},
                 {"description",
                  "thorough (default): the shortest motions; quick: 2-3x faster planning, "
                  "motions up to ~4 % longer"}}},
               {"limits",
                {{"type", "object"},
                 {"description",
                  "optional max_velocity [rad/s], max_acceleration [rad/s^2], max_jerk "
                  "[rad/s^3], max_torque [N m], each one value for both motors or [motor 1, "
                  "motor 2]; absent or 0: the robot's"}}}}),
       schema("the planner's answer",
              {{"status", {{"type", "string"}}},
               {"message", {{"type", "string"}}},
               {"plan_id", {{"type", "string"}, {"description", "for fivebar/execute, decimal"}}},
               {"duration", {{"type", "number"}}},
               {"tool_path", {{"type", "array"}, {"description", "[x, y] [m], sampled"}}},
               {"joint_path",
                {{"type", "array"}, {"description", "[q1, q3] [rad], the same samples"}}}})},
      {id_of(ServiceId::Execute), "fivebar/execute", "fivebar_bridge.Execute",
       schema("execute a plan of fivebar/plan", {{"plan_id", {{"type", "string"}}}}), ack},
      command(ServiceId::Stop, "fivebar/stop"),
      command(ServiceId::Hold, "fivebar/hold"),
      command(ServiceId::Reset, "fivebar/reset"),
      command(ServiceId::Estop, "fivebar/estop")};
}

PanelActions::PanelActions(const dds::Participant& participant, const Robots& robots, Answer answer)
    : robots_(robots),
      answer_(std::move(answer)),
      planner_(participant,
               {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}}),
      executor_(participant,
                {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}},
                ("fivebar-bridge@" + contract::host_name()).substr(0, 64)) {}

void PanelActions::observe(const std::string& robot_id, const kinematics::Joints& position) {
  std::scoped_lock lock(mutex_);
  positions_[robot_id] = position;
}

void PanelActions::call(std::uint64_t client_id, foxglove::ServiceCall call) {
  JobQueue& queue = call.service_id == id_of(ServiceId::Plan) ? planning_ : commanding_;
  queue.push([this, client_id, call = std::move(call)] {
    try {
      const json request = json::parse(call.payload.empty() ? "{}" : call.payload);
      if (!request.is_object()) throw std::invalid_argument("the request is not a JSON object");
      json reply;
      switch (static_cast<ServiceId>(call.service_id)) {
        case ServiceId::Plan:
          reply = plan(request);
          break;
        case ServiceId::Execute:
          reply = execute(request);
          break;
        case ServiceId::Stop:
          reply = command(fivebar_COMMAND_STOP, request);
          break;
        case ServiceId::Hold:
          reply = command(fivebar_COMMAND_HOLD, request);
          break;
        case ServiceId::Reset:
          reply = command(fivebar_COMMAND_RESET, request);
          break;
        case ServiceId::Estop:
          reply = command(fivebar_COMMAND_ESTOP, request);
          break;
        default:
          throw std::invalid_argument("no service " + std::to_string(call.service_id));
      }
      answer_(client_id, call, true, reply.dump());
    } catch (const std::exception& error) {
      answer_(client_id, call, false, error.what());
    }
  });
}

std::string PanelActions::robot_of(const json& request) {
  const std::string named = text_of(request, "robot_id", "");
  std::scoped_lock lock(mutex_);
  if (!named.empty()) return named;
  if (positions_.size() == 1) return positions_.begin()->first;
  throw std::invalid_argument(positions_.empty()
                                  ? "no joint state from fivebar-execd yet (is it running?)"
                                  : "several robots: give robot_id");
}

json PanelActions::plan(const json& request) {
  const std::string robot_id = robot_of(request);
  const json goal = request.value("goal", json::array());
  if (!goal.is_array() || goal.size() != 2 || !goal[0].is_number() || !goal[1].is_number()) {
    throw std::invalid_argument("goal must be [x, y] in metres");
  }
  const std::string method_text = text_of(request, "method", "auto");
  const std::string mode_text = text_of(request, "goal_mode", "any");
  const std::string search_text = text_of(request, "search", "thorough");
  const auto method = wire::parse_method_name(method_text);
  const auto mode = wire::parse_mode_name(mode_text);
  const auto search = wire::parse_search_name(search_text);
  if (!method) throw std::invalid_argument("unknown method '" + method_text + "'");
  if (!mode) throw std::invalid_argument("unknown goal mode '" + mode_text + "'");
  if (!search) {
    throw std::invalid_argument("unknown search '" + search_text + "': thorough or quick");
  }
  mesh_client::PlanAsk ask;
  ask.robot_id = robot_id;
  ask.goal = {goal[0].get<double>(), goal[1].get<double>()};
  ask.goal_mode = *mode;
  ask.method = *method;
  ask.search = *search;
  ask.limits = limits_of(request);
  {
    std::scoped_lock lock(mutex_);
    const auto position = positions_.find(robot_id);
    if (position == positions_.end())
      throw std::invalid_argument("no joint state of robot " + robot_id);
    ask.start = wire::start_in_search_range(position->second);
  }
  dds::Sample<fivebar_PlanRequest> plan_request;
  mesh_client::fill_plan_request(ask, *plan_request);
  dds::Sample<fivebar_PlanResponse> response;
  const dds::CallResult result =
      planner_.call(*plan_request, response, mesh_client::plan_call_options(0.0, kMatchTimeout));
  if (!result.ok()) throw std::runtime_error("plan: " + result.message);

  json reply{{"status", wire::status_name(response->status)},
             {"message", dds::view(response->message)},
             {"method", wire::method_name(response->method)},
             {"start_mode", wire::mode_name(response->start_mode)},
             {"goal_mode", wire::mode_name(response->goal_mode)},
             {"duration", response->duration},
             {"planning_time", response->planning_time},
             {"search", wire::search_name(plan_request->search)},
             {"robot_id", robot_id},
             {"goal", goal}};
  if (response->status != fivebar_PLAN_OK) return reply;
  KeptPlan kept{robot_id, response->request_id, wire::points_from_response(*response)};
  json tool_path = json::array();
  json joint_path = json::array();
  const auto robot = robots_.find(robot_id);
  const std::size_t step = std::max<std::size_t>(1, kept.points.size() / kDrawnPoints);
  for (std::size_t i = 0; i < kept.points.size(); i += step) {
    const kinematics::Joints& q = kept.points[i].position;
    joint_path.push_back({q[0], q[1]});
    const auto pose = robot != robots_.end() ? robot->second.pose(q) : std::nullopt;
    if (pose) tool_path.push_back({pose->tool.x(), pose->tool.y()});
  }
  reply["plan_id"] = std::to_string(kept.request_id);  // beyond a JavaScript number's 2^53
  reply["tool_path"] = std::move(tool_path);
  reply["joint_path"] = std::move(joint_path);
  std::scoped_lock lock(mutex_);
  plans_[kept.request_id] = std::move(kept);
  while (plans_.size() > kKeptPlans) plans_.erase(plans_.begin());
  return reply;
}

json PanelActions::execute(const json& request) {
  const std::string plan_text = text_of(request, "plan_id", "");
  std::uint64_t plan_id = 0;
  const auto [end, error] =
      std::from_chars(plan_text.data(), plan_text.data() + plan_text.size(), plan_id);
  if (error != std::errc() || end != plan_text.data() + plan_text.size()) {
    throw std::invalid_argument("plan_id must be the decimal text fivebar/plan answered");
  }
  dds::Sample<fivebar_ExecutionCommand> command;
  {
    std::scoped_lock lock(mutex_);
    const auto plan = plans_.find(plan_id);
    if (plan == plans_.end()) {
      throw std::invalid_argument("no plan " + std::to_string(plan_id) + " here (plan again)");
    }
    dds::assign_string(command->robot_id, plan->second.robot_id, "robot_id");
    command->plan_request_id = plan->second.request_id;
    wire::points_to_wire(plan->second.points, command->points);
  }
  command->kind = fivebar_COMMAND_EXECUTE;
  return send_command(*command);
}

json PanelActions::command(fivebar_CommandKind kind, const json& request) {
  dds::Sample<fivebar_ExecutionCommand> command;
  dds::assign_string(command->robot_id, text_of(request, "robot_id", ""), "robot_id");
  command->kind = kind;
  return send_command(*command);
}

json PanelActions::send_command(fivebar_ExecutionCommand& command) {
  dds::Sample<fivebar_ExecutionAck> ack;
  const dds::CallResult result =
      mesh_client::send_execution_command(executor_, command, ack, kMatchTimeout);
  if (!result.ok()) {
    throw std::runtime_error(std::string(wire::command_kind_name(command.kind)) + ": " +
                             result.message);
  }
  return {{"accepted", ack->accepted},
          {"reason", dds::view(ack->reason)},
          {"command_id", std::to_string(ack->command_id)},
          {"robot_id", dds::view(ack->robot_id)}};
}

}  // namespace fivebar::bridge
