// Pictures of a recorded run: position, velocity, torque and tracking error of each motor versus
// time (as the thesis's figures 76-83), from the JointState messages of a log file.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "fivebar/recorder/log_reader.hpp"

namespace fivebar::cli {

/// The joint states of one robot in a log, index k = 0 for q1 (motor 1), 1 for q3 (motor 2).
struct RunSeries {
  std::string topic;  ///< topic they come from
  std::string robot_id;
  std::vector<double> time;  ///< JointState.stamp minus the first one [s]
  std::array<std::vector<double>, 2> position, desired_position;  ///< [rad]
  std::array<std::vector<double>, 2> velocity, desired_velocity;  ///< [rad/s]
  std::array<std::vector<double>, 2> effort;                      ///< commanded torque [N m]
  std::array<std::vector<double>, 2> error;                       ///< desired minus measured [rad]
};

/// The JointState messages of robot_id (empty: the first robot seen) from fivebar/joint_state,
/// or fivebar/joint_state_monitor when the log has no full-rate states. Throws UsageError when
/// the log holds none, recorder::RecorderError when it is damaged.
RunSeries read_run_series(const recorder::LogReader& log, const std::string& robot_id);

/// Draws the run (4 rows: position, velocity, torque, tracking error; 2 columns: the motors),
/// angles in degrees when `degrees`, and writes the PNG. Throws plot::PlotError.
void draw_run_figure(const RunSeries& run, const std::string& title, bool degrees,
                     const std::filesystem::path& png);

}  // namespace fivebar::cli
