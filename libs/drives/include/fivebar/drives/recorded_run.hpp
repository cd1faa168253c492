#pragma once

#include <string>

#include "fivebar/drives/playback_drive.hpp"
#include "fivebar/recorder/log_reader.hpp"

namespace fivebar::drives {

/// The measured positions of robot_id from the fivebar/joint_state messages of a run log
/// (fivebar-logd's, MCAP or SQLite), times from their stamps; a sample whose sequence number
/// does not follow on the last one taken (a repeat, or a later execd's) is skipped. Throws
/// recorder::RecorderError when the log holds none or is damaged.
RecordedRun read_recorded_run(const recorder::LogReader& log, const std::string& robot_id);

}  // namespace fivebar::drives
