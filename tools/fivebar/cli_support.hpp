#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "fivebar/model/robot_model.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::cli {

/// Units a person asked for on the command line; code and JSON stay SI.
struct Units {
  bool millimetres = false;
  bool degrees = false;

  double length_in(double value) const { return millimetres ? value / 1000.0 : value; }
  double length_out(double metres) const { return millimetres ? metres * 1000.0 : metres; }
  double angle_in(double value) const;
  double angle_out(double radians) const;
  const char* length_unit() const { return millimetres ? "mm" : "m"; }
  const char* angle_unit() const { return degrees ? "deg" : "rad"; }
};

/// Options most commands share: robot, units, JSON.
struct CommonOptions {
  std::string robot = "dextar";
  Units units;
  bool json = false;
};

/// Adds --robot, --mm, --deg and --json to a subcommand.
void add_common_options(CLI::App& command, CommonOptions& options);

/// Prints a JSON document on one line to stdout.
void print_json(const nlohmann::json& document);

/// Error a command raises for bad input it finds after parsing; the CLI exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A command that ran but did not succeed (a plan that is not ok, a rejected obstacle set): what
/// it found is printed; the CLI exits with status 1 (and prints the message when there is one).
class CommandFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A motion or control command that fivebar-execd refused because another client holds the
/// robot's control (issue 19); the refusal, naming the holder, is printed; the CLI exits with
/// status 3.
class ControlRefused : public CommandFailed {
 public:
  using CommandFailed::CommandFailed;
};

/// Two finite numbers "A,B"; UsageError naming the argument otherwise.
std::array<double, 2> parse_pair(const std::string& text, const char* name);

/// The value when it is finite; UsageError naming the argument otherwise.
double finite_or_throw(double value, const char* name);

/// The robot named by --robot; UsageError when it cannot be loaded.
model::RobotModel load_robot_option(const std::string& name_or_path);

/// An obstacle file named on the command line; UsageError when it cannot be loaded.
workspace::ObstacleSet load_obstacles_option(const std::filesystem::path& path);

}  // namespace fivebar::cli
