#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "logd/recording.hpp"

namespace fivebar::logd {

struct LoggerOptions {
  std::filesystem::path directory;  ///< where the run files go
  std::vector<std::string> topics;  ///< topic names; empty: every topic of the contract
  double split_size_mb = 0.0;       ///< new file past this size [MB = 1e6 bytes]; 0: never
  double split_duration = 0.0;      ///< new file after this long [s]; 0: never
  int batch_ms = 100;               ///< commit window [ms]
  std::string format = "mcap";      ///< of the files with automatic names: mcap or sqlite
  bool start_recording = true;      ///< false: idle until a LOGGER_START
  /// Throws dds::UsageError for a directory that is not a writable directory, an unknown topic,
  /// negative limits, a batch window outside [1, 10000] ms or an unknown format.
  void validate() const;
};

/// The topics of names (every topic of the contract when empty); dds::UsageError for unknown ones.
std::vector<const dds::TopicEntry*> resolve_topics(const std::vector<std::string>& names);

/// fivebar-logd: records the mesh's topics into run files (Recording), obeys fivebar/logger_command
/// (start, stop, split; for this logger or all), publishes fivebar/logger_status on every change
/// and every second.
class LoggerService {
 public:
  LoggerService(const dds::Participant& participant, LoggerOptions options, std::string logger_id,
                recorder::Metadata identity, std::shared_ptr<spdlog::logger> logger);
  ~LoggerService();
  LoggerService(const LoggerService&) = delete;
  LoggerService& operator=(const LoggerService&) = delete;

  /// Serves commands, commits and publishes status for at most max_wait.
  void serve(std::chrono::milliseconds max_wait);
  /// Ends the recording (commits and closes its file).
  void stop();
  fivebar_LoggerState state() const noexcept { return state_; }
  /// What the heartbeat should say: empty when all is well, else the fault or the losses.
  std::string problem() const;
  /// Path of the file being written, empty when idle.
  std::string current_file() const;

 private:
  void start(const std::vector<const dds::TopicEntry*>& topics, const std::string& file_name);
  void handle(const fivebar_LoggerCommand& command, fivebar_LoggerReply& reply);
  void fail(const std::string& what);
  void publish_status();

  const dds::Participant& participant_;
  LoggerOptions options_;
  std::string logger_id_;
  recorder::Metadata identity_;
  std::shared_ptr<spdlog::logger> logger_;
  dds::Server<fivebar_LoggerCommand, fivebar_LoggerReply> server_;
  dds::Topic<fivebar_LoggerStatus> status_topic_;
  dds::Writer<fivebar_LoggerStatus> status_writer_;
  std::unique_ptr<Recording> recording_;
  fivebar_LoggerState state_ = fivebar_LOGGER_IDLE;
  std::string fault_;
  RecordingStats last_;  ///< of the current or last run
  Clock::time_point next_status_{};
};

}  // namespace fivebar::logd
