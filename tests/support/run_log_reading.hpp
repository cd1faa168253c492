#pragma once

// Readings of fivebar-logd independent of it, shared by the logger and lab tests: its status as a
// client sees it, and the joint states of a run file read by peeking at their CDR.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "fivebar/contract/joint_state_stamp.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/dds/topic.hpp"
#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/topics.h"

namespace fivebar::test {

/// The logger's status as the test sees it (keep-last per logger).
class StatusWatcher {
 public:
  explicit StatusWatcher(const dds::Participant& participant)
      : topic_(participant, fivebar_topic_names_LOGGER_STATUS),
        reader_(participant, topic_, dds::reader_qos(dds::Profile::State)) {}

  /// The newest status received so far (after waiting up to timeout for one matching done).
  template <class Done>
  bool wait(Done done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (reader_.wait_for_data(DDS_MSECS(100))) {
        while (reader_.take(buffer_).count > 0) {
          for (std::size_t i = 0; i < buffer_.size(); ++i) {
            if (buffer_.valid(i)) latest_.swap(buffer_[i]);
          }
        }
      }
      if (seen() && done(*latest_)) return true;
    }
    return false;
  }
  bool seen() const { return latest_->logger_id[0] != '\0'; }
  const fivebar_LoggerStatus& latest() const { return *latest_; }
  /// Committed samples of one topic in the newest status.
  std::uint64_t committed(std::string_view topic) const {
    for (const auto& t : std::span(latest_->topics._buffer, latest_->topics._length)) {
      if (dds::view(t.topic_name) == topic) return t.samples;
    }
    return 0;
  }

 private:
  dds::Topic<fivebar_LoggerStatus> topic_;
  dds::Reader<fivebar_LoggerStatus> reader_;
  dds::SampleBuffer<fivebar_LoggerStatus> buffer_{8};
  dds::Sample<fivebar_LoggerStatus> latest_;
};

/// Sequence numbers of the joint states in a log file, in time order, read by peeking at the CDR.
inline std::vector<std::uint64_t> joint_sequence(const recorder::LogReader& log) {
  std::vector<std::uint64_t> sequence;
  const recorder::TopicRecord* topic = log.find_topic(fivebar_topic_names_JOINT_STATE);
  if (topic == nullptr) return sequence;
  const std::int64_t ids[] = {topic->id};
  auto cursor = log.messages(ids);
  recorder::MessageView message;
  while (cursor.next(message)) {
    contract::JointStateStamp stamp;
    EXPECT_TRUE(contract::peek_joint_state(message.data, stamp));
    sequence.push_back(stamp.sequence_number);
  }
  return sequence;
}

/// True when the numbers run first, first + 1, ... without a hole or a repeat.
inline bool contiguous(const std::vector<std::uint64_t>& sequence) {
  for (std::size_t i = 1; i < sequence.size(); ++i) {
    if (sequence[i] != sequence[i - 1] + 1) return false;
  }
  return true;
}

}  // namespace fivebar::test
