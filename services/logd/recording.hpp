#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/logger.h>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/recorder/sequence_gaps.hpp"

namespace fivebar::logd {

using Clock = std::chrono::steady_clock;

struct RecordingOptions {
  std::filesystem::path directory;
  std::vector<const dds::TopicEntry*> topics;  ///< recorded topics (the catalog's entries)
  std::string first_file;        ///< name of the first file in directory, empty: automatic
  std::uint64_t split_size = 0;  ///< start a new file past this size [bytes]; 0: never
  std::chrono::nanoseconds split_duration{0};  ///< start a new file after this long; 0: never
  std::chrono::milliseconds batch{100};        ///< commit window
  recorder::Metadata metadata;                 ///< written into every file (recorder, host...)
  /// Of the files: a chosen name ending in .mcap or .db3 is in that format, any other in this one.
  recorder::LogFormat format = recorder::LogFormat::Mcap;
};

/// Counts of one recorded topic since the run started.
struct TopicCount {
  std::string name;
  std::uint64_t samples = 0;  ///< committed
  std::uint64_t lost = 0;     ///< DDS sample-lost and sample-rejected, plus sequence gaps
};

/// What a recording has done so far.
struct RecordingStats {
  std::filesystem::path file;  ///< being written
  std::uint32_t files = 0;     ///< opened in this run
  std::uint64_t samples = 0;   ///< committed in this run
  std::uint64_t lost = 0;      ///< lost in this run
  std::uint64_t bytes = 0;     ///< size of the current file
  double run_start = 0.0;      ///< [s since the epoch]
  double file_duration = 0.0;  ///< time the current file has been open [s]
  std::vector<TopicCount> topics;
};

/// One run of the logger: a serialized reader per topic, drained by a receive thread into a
/// batch, which service() commits once per window into the current file and rotates files on a
/// size or duration limit or on split(). Samples are never decoded: stored as received, with
/// their receive time; JointState is peeked at for its sequence number only.
///
/// Its readers live in a participant of its own (in the domain of the one given, lease 1 s), which
/// ends with the recording. Fast DDS 2.9 misses Cyclone's notice that a reader or a participant
/// ended and keeps the reader matched until its participant's lease runs out: with the readers in
/// logd's participant, a Fast DDS keep-all writer on a recorded topic (any client's command writer)
/// waited forever for a stopped recording's acknowledgements and, at its default limit of 10
/// instances, wrote nothing more (issue 18). Now it waits for at most the lease.
class Recording {
 public:
  /// Opens the first file and starts receiving; throws RecorderError or dds::Error.
  Recording(const dds::Participant& participant, RecordingOptions options,
            std::shared_ptr<spdlog::logger> logger);
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;
  /// finish(), errors logged.
  ~Recording();

  /// Commits the samples received when the window has passed and starts a new file when a limit
  /// is reached. Throws RecorderError when the file cannot be written; after that nothing more
  /// is written, so that the file holds an unbroken prefix of what was received.
  void service(Clock::time_point now);
  /// Commits and continues in a new file (name in the directory, empty: the next automatic name).
  void split(const std::string& file_name = {});
  /// Stops receiving, commits what arrived (unless a commit failed before) and closes the file.
  /// Idempotent.
  void finish();
  /// When service() should run next.
  Clock::time_point next_commit() const noexcept { return next_commit_; }
  RecordingStats stats() const;

 private:
  struct Stream {
    Stream(const dds::TopicEntry* topic_entry, std::int64_t topic_id, dds::UntypedTopic&& untyped,
           dds::SerializedReader&& serialized)
        : entry(topic_entry),
          id(topic_id),
          topic(std::move(untyped)),
          reader(std::move(serialized)),
          sequenced(topic_entry->name == fivebar_topic_names_JOINT_STATE) {}
    const dds::TopicEntry* entry;
    std::int64_t id;
    dds::UntypedTopic topic;
    dds::SerializedReader reader;
    bool sequenced;                     ///< count JointState sequence gaps
    recorder::GapCounter gaps;          ///< receive thread only
    std::uint64_t gap_lost = 0;         ///< under mutex_
    std::uint64_t committed = 0;        ///< commit thread only
    std::uint64_t dds_lost = 0;         ///< commit thread only
    dds::MatchCounts matches_seen{};    ///< at the last look at the writers' QoS
    std::set<std::string> offered_qos;  ///< by the writers seen during the current file
    std::uint64_t lost_at_file_start = 0;
    std::uint64_t lost() const noexcept { return dds_lost + gap_lost; }
  };

  void receive();
  void drain(Stream& stream);
  /// Writes the samples received since the last commit with the file's metadata. An idle window
  /// (no sample, metadata and writers' QoS unchanged) writes nothing unless `always`.
  enum class Commit { WhenChanged, Always };
  void commit(Commit when);
  std::unique_ptr<recorder::LogWriter> open_file(const std::string& file_name);
  recorder::Metadata file_metadata();
  void collect_metadata();
  std::uint64_t total_lost() const;

  RecordingOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  std::string run_id_;     ///< "fivebar-<UTC start>", the first file's automatic base name
  std::string base_name_;  ///< automatic file names: base_name_ + "_" + index + extension_
  std::string extension_;
  dds::Participant participant_;  ///< the recording's own; every entity below is in it
  std::vector<std::unique_ptr<Stream>> streams_;
  dds::Topic<fivebar_ServiceStatus> service_topic_;
  dds::Reader<fivebar_ServiceStatus> services_;
  dds::Topic<fivebar_RobotDescription> robot_topic_;
  dds::Reader<fivebar_RobotDescription> robot_descriptions_;
  dds::SampleBuffer<fivebar_ServiceStatus> service_buffer_{16};
  dds::SampleBuffer<fivebar_RobotDescription> robot_buffer_{4};
  dds::GuardCondition wake_;
  dds::WaitSet waitset_;

  mutable std::mutex mutex_;  ///< pending_, robots_, Stream::gap_lost
  recorder::Batch pending_;
  std::set<std::string, std::less<>> robots_;
  recorder::Batch committing_;
  std::unique_ptr<recorder::LogWriter> writer_;
  std::map<std::string, std::string> services_seen_;  ///< "name/instance" -> "version commit"

  std::uint32_t files_ = 0;
  std::uint64_t samples_ = 0;
  std::int64_t run_start_ns_ = 0;
  Clock::time_point file_opened_;
  Clock::time_point next_commit_;
  std::uint64_t file_bytes_ = 0;
  std::atomic<bool> stop_{false};
  bool finished_ = false;
  bool write_failed_ = false;  ///< a commit failed: the batches after it are not written
  recorder::Metadata committed_metadata_;  ///< as last written into the current file
  std::thread receiver_;
};

}  // namespace fivebar::logd
