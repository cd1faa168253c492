#include "fivebar/plan_json.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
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

/// Counts the objects of the root's "points" array as nlohmann's SAX parser reads them, without
/// building a document, and stops at the first beyond the cap. (A parse callback that builds the
/// document instead scans the array at every point's end: quadratic, 4 s for 130,000 points.)
struct PointCounter {
  using json = nlohmann::json;
  std::size_t depth = 0;   ///< containers open
  bool in_points = false;  ///< the root's key last read is "points"
  std::size_t points = 0;

  bool start_object(std::size_t) {
    if (depth == 2 && in_points) ++points;
    ++depth;
    return points <= trajectory::kMaxTrajectoryPoints;
  }
  bool start_array(std::size_t) {
    ++depth;
    return true;
  }
  bool end_object() { return leave(); }
  bool end_array() { return leave(); }
  bool leave() {
    --depth;
    return true;
  }
  bool key(json::string_t& name) {
    if (depth == 1) in_points = name == "points";
    return true;
  }
  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(json::number_integer_t) { return true; }
  bool number_unsigned(json::number_unsigned_t) { return true; }
  bool number_float(json::number_float_t, const json::string_t&) { return true; }
  bool string(json::string_t&) { return true; }
  bool binary(json::binary_t&) { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) {
    return false;
  }
};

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
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UsageError("cannot read the trajectory file '" + file + "'");
  return points_from_plan_text(
      std::string{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()}, file);
}

std::vector<trajectory::TrajectoryPoint> points_from_plan_text(const std::string& text,
                                                               const std::string& name) {
  PointCounter counter;
  static_cast<void>(nlohmann::json::sax_parse(text, &counter));  // errors: reported by parse
  if (counter.points > trajectory::kMaxTrajectoryPoints) {
    throw UsageError("'" + name + "': \"points\" has more than " +
                     std::to_string(trajectory::kMaxTrajectoryPoints) +
                     " points: above the cap (MAX_TRAJECTORY_POINTS)");
  }
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {  // parse_error, out_of_range (number overflow)
    throw UsageError("'" + name + "' is not JSON: " + error.what());
  }
  try {
    return points_from_plan_json(document);
  } catch (const UsageError& error) {
    throw UsageError("'" + name + "': " + error.what());
  }
}

}  // namespace fivebar::cli
