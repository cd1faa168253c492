#include "fivebar/plan_client.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fivebar/dds/request_reply.hpp"
#include "fivebar/mesh_client/requests.hpp"
#include "fivebar/mesh_support.hpp"
#include "fivebar/topics.h"
#include "fivebar/trajectory/cartesian_path.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::cli {
namespace {

/// Each limit flag's name with its values.
std::array<std::pair<const char*, const std::vector<double>*>, 4> limit_flags(
    const LimitFlags& limits) {
  return {{{"--max-velocity", &limits.max_velocity},
           {"--max-acceleration", &limits.max_acceleration},
           {"--max-jerk", &limits.max_jerk},
           {"--max-torque", &limits.max_torque}}};
}

}  // namespace

void PlanRequestOptions::validate() const {
  if (!wire::parse_method_name(method)) {
    throw UsageError(
        "--method must be auto, time-optimal, splines, splines-fixed, nlp, straight or "
        "straight-smooth, not '" +
        method + "'");
  }
  if (!wire::parse_mode_name(goal_mode)) {
    throw UsageError("--goal-mode must be --, -+, +-, ++ or any, not '" + goal_mode + "'");
  }
  if (!wire::parse_search_name(search)) {
    throw UsageError("--search must be thorough or quick, not '" + search + "'");
  }
  if (!std::isfinite(timeout) || timeout < 0.0) throw UsageError("--timeout must be >= 0 s");
  for (const auto& [name, values] : limit_flags(limits)) {
    if (values->size() > 2) {
      throw UsageError(std::string(name) +
                       " takes one value (both motors) or two, MOTOR1,MOTOR2; not " +
                       std::to_string(values->size()));
    }
    for (std::size_t j = 0; j < values->size(); ++j) {
      const double value = (*values)[j];
      if (!std::isfinite(value) || value < 0.0) {
        const std::string joint =
            values->size() == 2 ? " of motor " + std::to_string(j + 1) : std::string();
        throw UsageError(std::string(name) + joint +
                         " must be a number >= 0 (0: the robot's default)");
      }
    }
  }
  if (goal.empty() == circle.empty())
    throw UsageError("give the goal: --goal X,Y, or a path: --circle CX,CY,R");
}

std::vector<kinematics::Vec2> PlanRequestOptions::circle_path(const Units& units) const {
  std::vector<double> numbers;
  std::stringstream text(circle);
  for (std::string part; std::getline(text, part, ',');) {
    try {
      numbers.push_back(std::stod(part));
    } catch (const std::exception&) {
      throw UsageError("--circle takes CX,CY,R, not '" + circle + "'");
    }
  }
  if (numbers.size() != 3) throw UsageError("--circle takes CX,CY,R, not '" + circle + "'");
  const kinematics::Vec2 centre(units.length_in(numbers[0]), units.length_in(numbers[1]));
  try {
    return trajectory::circle_points(centre, units.length_in(numbers[2]), 48);
  } catch (const std::invalid_argument& error) {
    throw UsageError(std::string("--circle: ") + error.what());
  }
}

trajectory::LimitOverrides PlanRequestOptions::limits_in(const Units& units) const {
  // One value: both motors; two: motor 1, motor 2.
  const auto joints = [](const std::vector<double>& values, auto&& in_si) {
    if (values.empty()) return Eigen::Vector2d::Zero().eval();
    return Eigen::Vector2d(in_si(values.front()), in_si(values.back()));
  };
  const auto angle = [&](double value) { return units.angle_in(value); };
  trajectory::LimitOverrides overrides;
  overrides.max_velocity = joints(limits.max_velocity, angle);
  overrides.max_acceleration = joints(limits.max_acceleration, angle);
  overrides.max_jerk = joints(limits.max_jerk, angle);
  overrides.max_torque = joints(limits.max_torque, [](double value) { return value; });
  return overrides;
}

void add_plan_request_options(CLI::App& command, PlanRequestOptions& options) {
  command.add_option("--goal,--to", options.goal, "goal point X,Y (m, or mm with --mm)");
  command.add_option(
      "--circle", options.circle,
      "instead of a goal, follow the circle CX,CY,R in one working mode, counter-clockwise "
      "from (CX+R, CY) and back there (a start elsewhere goes there first)");
  command
      .add_option("--method", options.method,
                  "auto, time-optimal, splines, splines-fixed, nlp, straight or straight-smooth")
      ->capture_default_str();
  command
      .add_option("--goal-mode", options.goal_mode,
                  "working mode at the goal: --, -+, +-, ++ or any")
      ->capture_default_str();
  command
      .add_option("--search", options.search,
                  "thorough: the time-optimal search's every level, the shortest motions; quick: "
                  "its first level only, 2-3x faster planning, motions up to ~4 % longer")
      ->capture_default_str();
  command.add_option("--timeout", options.timeout,
                     "planning time allowed [s] (0: the planner's default)");
  command.add_option("--planner", options.planner_id,
                     "instance id of the planner that must answer");
  command.add_option("--environment-version", options.environment_version,
                     "map version (0: newest)");
  // Each one value for both motors or two, MOTOR1,MOTOR2.
  command
      .add_option("--max-velocity", options.limits.max_velocity,
                  "joint velocity limit V or V1,V3 per motor [rad/s, or deg/s with --deg] (0: the "
                  "robot's default)")
      ->delimiter(',');
  command
      .add_option("--max-acceleration", options.limits.max_acceleration,
                  "joint acceleration limit A or A1,A3 per motor [rad/s^2, or deg/s^2 with --deg] "
                  "(0: the robot's default)")
      ->delimiter(',');
  command
      .add_option("--max-jerk", options.limits.max_jerk,
                  "joint jerk limit J or J1,J3 per motor [rad/s^3, or deg/s^3 with --deg]; given, "
                  "the time-optimal motion is jerk-limited (0: the robot's default, not "
                  "jerk-limited)")
      ->delimiter(',');
  command
      .add_option("--max-torque", options.limits.max_torque,
                  "motor torque limit T or T1,T3 per motor [N m] (0: the robot's default)")
      ->delimiter(',');
}

PlanSummary PlanReply::summary() const {
  return {std::string(wire::status_name(response->status)),
          std::string(dds::view(response->message)),
          std::string(wire::method_name(response->method)),
          std::string(wire::mode_name(response->start_mode)),
          std::string(wire::mode_name(response->goal_mode)),
          response->duration,
          response->planning_time,
          points};
}

PlanReply request_plan(const dds::Participant& participant, const PlanRequestOptions& options,
                       const Units& units, const std::string& robot_id,
                       const kinematics::Joints& start, double wait) {
  options.validate();
  dds::Client<fivebar_PlanRequest, fivebar_PlanResponse> client(
      participant, {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}});
  mesh_client::PlanAsk ask;
  ask.robot_id = robot_id;
  ask.start = start;
  ask.goal_mode = *wire::parse_mode_name(options.goal_mode);
  ask.method = *wire::parse_method_name(options.method);
  ask.search = *wire::parse_search_name(options.search);
  ask.timeout = options.timeout;
  ask.planner_id = options.planner_id;
  ask.environment_version = options.environment_version;
  ask.limits = wire::limits_to_wire(options.limits_in(units));
  if (options.circle.empty()) {
    const auto goal = parse_pair(options.goal, "--goal");
    ask.goal = {units.length_in(goal[0]), units.length_in(goal[1])};
  } else {
    ask.path = options.circle_path(units);
  }
  dds::Sample<fivebar_PlanRequest> request;
  try {
    mesh_client::fill_plan_request(ask, *request);
  } catch (const dds::UsageError& error) {
    throw UsageError(error.what());  // a --robot or --planner too long
  }

  PlanReply reply;
  const dds::CallResult result = client.call(
      *request, reply.response, mesh_client::plan_call_options(options.timeout, seconds(wait)));
  if (!result.ok()) throw CommandFailed("plan: " + result.message);
  reply.points = wire::points_from_response(*reply.response);
  return reply;
}

}  // namespace fivebar::cli
