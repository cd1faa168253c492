#include "logd/logger_service.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/recorder/schema.hpp"
#include "fivebar/topics.h"

namespace fivebar::logd {
namespace {

constexpr auto kStatusPeriod = std::chrono::seconds(1);

/// A file name of the logger's directory: no path, not hidden, not there yet.
std::string check_file_name(const std::filesystem::path& directory, const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos || name.front() == '.' || name.size() > 255) {
    throw dds::UsageError("file name '" + name +
                          "' must be a plain name in the logger's directory");
  }
  if (std::filesystem::exists(directory / name))
    throw dds::UsageError("file '" + name + "' exists");
  return name;
}

}  // namespace

void LoggerOptions::validate() const {
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw dds::UsageError("--dir " + directory.string() + ": not a directory");
  }
  if (::access(directory.c_str(), W_OK | X_OK) != 0) {
    throw dds::UsageError("--dir " + directory.string() + ": not writable");
  }
  resolve_topics(topics);
  if (!(split_size_mb >= 0.0) || !std::isfinite(split_size_mb))
    throw dds::UsageError("--split-size must be >= 0 MB");
  if (!(split_duration >= 0.0) || !std::isfinite(split_duration)) {
    throw dds::UsageError("--split-duration must be >= 0 s");
  }
  if (batch_ms < 1 || batch_ms > 10000) throw dds::UsageError("--batch-ms must be in [1, 10000]");
  try {
    recorder::parse_log_format(format);
  } catch (const recorder::RecorderError& unknown) {
    throw dds::UsageError(std::string("--format: ") + unknown.what());
  }
}

std::vector<const dds::TopicEntry*> resolve_topics(const std::vector<std::string>& names) {
  std::vector<const dds::TopicEntry*> topics;
  if (names.empty()) {
    for (const dds::TopicEntry& entry : contract::topic_catalog()) topics.push_back(&entry);
    return topics;
  }
  for (const std::string& name : names) {
    // "joint_state" is short for "fivebar/joint_state".
    const dds::TopicEntry* entry = contract::find_topic(name);
    if (entry == nullptr) entry = contract::find_topic("fivebar/" + name);
    if (entry == nullptr)
      throw dds::UsageError("unknown topic '" + name + "' (topics are listed in idl/README.md)");
    if (std::find(topics.begin(), topics.end(), entry) == topics.end()) topics.push_back(entry);
  }
  return topics;
}

LoggerService::LoggerService(const dds::Participant& participant, LoggerOptions options,
                             std::string logger_id, recorder::Metadata identity,
                             std::shared_ptr<spdlog::logger> logger)
    : participant_(participant),
      options_((options.validate(), std::move(options))),
      logger_id_(std::move(logger_id)),
      identity_(std::move(identity)),
      logger_(std::move(logger)),
      server_(participant,
              {fivebar_topic_names_LOGGER_COMMAND, fivebar_topic_names_LOGGER_REPLY, {}}),
      status_topic_(participant, fivebar_topic_names_LOGGER_STATUS),
      status_writer_(participant, status_topic_, dds::writer_qos(dds::Profile::State)) {
  if (options_.start_recording) {
    try {
      start(resolve_topics(options_.topics), {});
    } catch (const std::exception& error) {
      fail(error.what());
    }
  }
  publish_status();
}

LoggerService::~LoggerService() {
  stop();
}

void LoggerService::start(const std::vector<const dds::TopicEntry*>& topics,
                          const std::string& file_name) {
  RecordingOptions recording{options_.directory,
                             topics,
                             check_file_name(options_.directory, file_name),
                             static_cast<std::uint64_t>(options_.split_size_mb * 1e6),
                             std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::duration<double>(options_.split_duration)),
                             std::chrono::milliseconds(options_.batch_ms),
                             identity_,
                             recorder::parse_log_format(options_.format)};
  recording_ = std::make_unique<Recording>(participant_, std::move(recording), logger_);
  state_ = fivebar_LOGGER_RECORDING;
  fault_.clear();
  last_ = recording_->stats();
}

void LoggerService::stop() {
  if (!recording_) return;
  try {
    recording_->finish();
    last_ = recording_->stats();
  } catch (const std::exception& error) {
    logger_->error("stopping the recording: {}", error.what());
  }
  recording_.reset();
  if (state_ == fivebar_LOGGER_RECORDING) state_ = fivebar_LOGGER_IDLE;
}

void LoggerService::fail(const std::string& what) {
  logger_->error("recording failed: {}", what);
  fault_ = what;
  state_ = fivebar_LOGGER_FAULT;
  recording_.reset();
}

void LoggerService::handle(const fivebar_LoggerCommand& command, fivebar_LoggerReply& reply) {
  dds::assign_string(reply.logger_id, logger_id_, "logger_id");
  const std::string file_name{dds::view(command.file_name)};
  try {
    switch (command.action) {
      case fivebar_LOGGER_START: {
        if (recording_) throw dds::UsageError("already recording to " + current_file());
        std::vector<std::string> names;
        for (const auto& name : dds::elements(command.topic_names))
          names.emplace_back(dds::view(name));
        start(resolve_topics(names), file_name);
        break;
      }
      case fivebar_LOGGER_STOP:
        if (!recording_) throw dds::UsageError("not recording");
        stop();
        break;
      case fivebar_LOGGER_SPLIT:
        if (!recording_) throw dds::UsageError("not recording");
        recording_->split(check_file_name(options_.directory, file_name));
        break;
      default:
        throw dds::UsageError("unknown action " + std::to_string(static_cast<int>(command.action)));
    }
    reply.accepted = true;
  } catch (const std::exception& error) {
    reply.accepted = false;
    static_cast<void>(dds::set_string(
        reply.reason, std::string(error.what()).substr(0, sizeof reply.reason - 1)));
  }
  static_cast<void>(
      dds::set_string(reply.file_name, current_file().substr(0, sizeof reply.file_name - 1)));
  logger_->info("command {} from {}: {}{}", static_cast<int>(command.action),
                dds::view(command.client_id), reply.accepted ? "accepted" : "rejected, ",
                dds::view(reply.reason));
}

void LoggerService::serve(std::chrono::milliseconds max_wait) {
  const auto now = Clock::now();
  auto until = std::min(now + max_wait, next_status_);
  if (recording_) until = std::min(until, recording_->next_commit());
  const auto timeout = std::max<std::int64_t>(
      0, std::chrono::duration_cast<std::chrono::nanoseconds>(until - now).count());
  bool changed = false;
  server_.take_new(
      [&](dds::Sample<fivebar_LoggerCommand>&& command) {
        dds::Sample<fivebar_LoggerReply> reply;
        dds::copy_key(*command, *reply);
        handle(*command, *reply);
        server_.reply(std::move(reply));
        changed = true;
      },
      timeout,
      [&](const fivebar_LoggerCommand& command) {
        return command.logger_id[0] == '\0' || dds::view(command.logger_id) == logger_id_;
      });
  if (recording_) {
    try {
      recording_->service(Clock::now());
      last_ = recording_->stats();
    } catch (const std::exception& error) {
      fail(error.what());
      changed = true;
    }
  }
  if (changed || Clock::now() >= next_status_) publish_status();
}

std::string LoggerService::problem() const {
  if (state_ == fivebar_LOGGER_FAULT) return fault_;
  if (last_.lost > 0) return std::to_string(last_.lost) + " samples lost in this run";
  return {};
}

std::string LoggerService::current_file() const {
  return recording_ ? last_.file.string() : std::string();
}

void LoggerService::publish_status() {
  dds::Sample<fivebar_LoggerStatus> status;
  dds::assign_string(status->logger_id, logger_id_, "logger_id");
  status->state = state_;
  const std::string file = current_file();
  static_cast<void>(
      dds::set_string(status->file_name, file.substr(0, sizeof status->file_name - 1)));
  static_cast<void>(dds::set_string(
      status->directory, options_.directory.string().substr(0, sizeof status->directory - 1)));
  static_cast<void>(dds::set_string(status->message, fault_.substr(0, sizeof status->message - 1)));
  status->run_start = last_.run_start;
  status->duration = recording_ ? last_.file_duration : 0.0;
  status->samples = last_.samples;
  status->lost = last_.lost;
  status->bytes = last_.bytes;
  status->files = last_.files;
  const auto count = static_cast<std::uint32_t>(std::min<std::size_t>(last_.topics.size(), 64));
  dds::resize(status->topics, count);
  for (std::uint32_t i = 0; i < count; ++i) {
    auto& topic = status->topics._buffer[i];
    static_cast<void>(dds::set_string(topic.topic_name, last_.topics[i].name));
    topic.samples = last_.topics[i].samples;
    topic.lost = last_.topics[i].lost;
  }
  if (status_writer_.write(*status) != dds::Retcode::Ok)
    logger_->warn("could not publish the logger status");
  next_status_ = Clock::now() + kStatusPeriod;
}

}  // namespace fivebar::logd
