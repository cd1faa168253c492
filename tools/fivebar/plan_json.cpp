#include "fivebar/plan_json.hpp"

namespace fivebar::cli {

namespace {

nlohmann::json pair(const kinematics::Joints& value) { return {value[0], value[1]}; }

}  // namespace

nlohmann::json plan_outcome_json(const PlanSummary& plan) {
  nlohmann::json points = nlohmann::json::array();
  for (const trajectory::TrajectoryPoint& point : plan.points) {
    points.push_back({{"t", point.time},
                      {"q", pair(point.position)},
                      {"qd", pair(point.velocity)},
                      {"qdd", pair(point.acceleration)},
                      {"tau", pair(point.effort)}});
  }
  return {{"status", plan.status},         {"message", plan.message},
          {"method", plan.method},         {"duration", plan.duration},
          {"start_mode", plan.start_mode}, {"goal_mode", plan.goal_mode},
          {"planning_time", plan.planning_time}, {"points", std::move(points)}};
}

}  // namespace fivebar::cli
