#include "fivebar/cli_support.hpp"

#include <cmath>
#include <iostream>
#include <numbers>
#include <sstream>

namespace fivebar::cli {

double Units::angle_in(double value) const {
  return degrees ? value * std::numbers::pi / 180.0 : value;
}

double Units::angle_out(double radians) const {
  return degrees ? radians * 180.0 / std::numbers::pi : radians;
}

void add_common_options(CLI::App& command, CommonOptions& options) {
  command.add_option("--robot", options.robot, "dextar, rp5ah or a robot YAML file")
      ->capture_default_str();
  command.add_flag("--mm", options.units.millimetres, "lengths in millimetres (SI otherwise)");
  command.add_flag("--deg", options.units.degrees, "angles in degrees (SI otherwise)");
  command.add_flag("--json", options.json, "one JSON object on stdout, always in SI units");
}

void print_json(const nlohmann::json& document) {
  std::cout << document.dump() << "\n";
}

std::array<double, 2> parse_pair(const std::string& text, const char* name) {
  std::istringstream stream(text);
  double a = 0.0;
  double b = 0.0;
  char comma = 0;
  if (!(stream >> a >> comma >> b) || comma != ',' || !(stream >> std::ws).eof() ||
      !std::isfinite(a) || !std::isfinite(b)) {
    throw UsageError(std::string(name) + " must be X,Y (two finite numbers), not '" + text + "'");
  }
  return {a, b};
}

double finite_or_throw(double value, const char* name) {
  if (!std::isfinite(value)) throw UsageError(std::string(name) + " must be a finite number");
  return value;
}

model::RobotModel load_robot_option(const std::string& name_or_path) {
  try {
    return model::resolve_robot(name_or_path);
  } catch (const model::ModelError& error) {
    throw UsageError(error.what());
  }
}

workspace::ObstacleSet load_obstacles_option(const std::filesystem::path& path) {
  try {
    return workspace::load_obstacles(path);
  } catch (const workspace::ObstacleError& error) {
    throw UsageError(error.what());
  }
}

}  // namespace fivebar::cli
