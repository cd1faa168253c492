#include "fivebar/plan_json.hpp"

#include <filesystem>
#include <fstream>
#include <limits>

#include "fivebar/cli_support.hpp"
#include "fivebar/trajectory/limits.hpp"

namespace fivebar::cli {

namespace {

nlohmann::json pair(const kinematics::Joints& value) {
  return {value[0], value[1]};
}

/// A number of a point, null as NaN.
double number(const nlohmann::json& value, const std::string& where) {
  if (value.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!value.is_number()) throw UsageError(where + " is not a number");
  return value.get<double>();
}

kinematics::Joints pair_of(const nlohmann::json& point, const char* key, const std::string& where) {
  const auto found = point.find(key);
  if (found == point.end() || !found->is_array() || found->size() != 2) {
    throw UsageError(where + "." + key + " must be a pair [q1, q3]");
  }
  return {number((*found)[0], where + "." + key + "[0]"),
          number((*found)[1], where + "." + key + "[1]")};
}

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
  return {{"status", plan.status},
          {"message", plan.message},
          {"method", plan.method},
          {"duration", plan.duration},
          {"start_mode", plan.start_mode},
          {"goal_mode", plan.goal_mode},
          {"planning_time", plan.planning_time},
          {"points", std::move(points)}};
}

std::vector<trajectory::TrajectoryPoint> points_from_plan_json(const nlohmann::json& document) {
  if (!document.is_object())
    throw UsageError("a trajectory document is a JSON object (the output of plan --json)");
  if (const auto status = document.find("status"); status != document.end() && *status != "ok") {
    throw UsageError("the plan's status is " + status->dump() +
                     ": it has no trajectory to execute");
  }
  const auto points = document.find("points");
  if (points == document.end() || !points->is_array())
    throw UsageError("the document has no \"points\" array");
  if (const std::string problem = trajectory::count_problem(points->size()); !problem.empty()) {
    throw UsageError("\"points\" has " + problem);
  }
  std::vector<trajectory::TrajectoryPoint> out;
  out.reserve(points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    const nlohmann::json& point = (*points)[i];
    const std::string where = "points[" + std::to_string(i) + "]";
    if (!point.is_object() || !point.contains("t")) throw UsageError(where + " has no time \"t\"");
    out.push_back({number(point["t"], where + ".t"), pair_of(point, "q", where),
                   pair_of(point, "qd", where), pair_of(point, "qdd", where),
                   pair_of(point, "tau", where)});
  }
  if (!out.empty() && out.front().time != 0.0) {
    throw UsageError("points[0].t is " + std::to_string(out.front().time) +
                     " s: a trajectory starts at t = 0");
  }
  return out;
}

std::vector<trajectory::TrajectoryPoint> points_from_plan_file(const std::string& file) {
  std::error_code size_error;
  const std::uintmax_t bytes = std::filesystem::file_size(file, size_error);
  if (!size_error && bytes > kMaxTrajectoryFileBytes) {
    throw UsageError("'" + file + "' is " + std::to_string(bytes) + " bytes: above the cap of " +
                     std::to_string(kMaxTrajectoryFileBytes >> 20) + " MiB for a trajectory file");
  }
  std::ifstream in(file);
  if (!in) throw UsageError("cannot read the trajectory file '" + file + "'");
  // Counts the objects of the root's "points" array as they are read: stops at the first beyond the
  // cap.
  std::string root_key;
  std::size_t point_count = 0;
  const auto count_points = [&](int depth, nlohmann::json::parse_event_t event,
                                nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::key && depth == 1) root_key = parsed.get<std::string>();
    if (event == Event::object_start && depth == 2 && root_key == "points" &&
        ++point_count > trajectory::kMaxTrajectoryPoints) {
      throw UsageError("'" + file + "': \"points\" has more than " +
                       std::to_string(trajectory::kMaxTrajectoryPoints) +
                       " points: above the cap (MAX_TRAJECTORY_POINTS)");
    }
    return true;
  };
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(in, count_points);
  } catch (const nlohmann::json::exception& error) {  // parse_error, out_of_range (number overflow)
    throw UsageError("'" + file + "' is not JSON: " + error.what());
  }
  try {
    return points_from_plan_json(document);
  } catch (const UsageError& error) {
    throw UsageError("'" + file + "': " + error.what());
  }
}

}  // namespace fivebar::cli
