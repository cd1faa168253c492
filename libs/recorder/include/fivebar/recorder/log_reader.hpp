#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/recorder/schema.hpp"

namespace fivebar::recorder {

/// A topic of a log file with the extent of its messages.
struct TopicRecord {
  std::int64_t id = 0;
  TopicInfo info;
  std::uint64_t count = 0;    ///< messages
  std::int64_t first_ns = 0;  ///< receive time of the first message [ns since the epoch]
  std::int64_t last_ns = 0;   ///< receive time of the last message
  std::uint64_t bytes = 0;    ///< serialized size of its messages, summed
  /// Mean message rate [Hz]: (count - 1) over the time between first and last; 0 below two
  /// messages.
  double rate() const noexcept;
};

/// One stored message; data lives until the cursor moves on.
struct MessageView {
  std::int64_t topic_id = 0;
  std::int64_t timestamp_ns = 0;    ///< receive time [ns since the epoch]
  std::span<const std::byte> data;  ///< serialized CDR as received
};

/// Reads a log file of either format, told apart by its first bytes (not its name). The constructor
/// checks it is one and reads it all: an MCAP file record by record (chunk CRCs checked; a file
/// whose writer was killed reads up to its last whole record, end_time_ns then at least its last
/// message), an SQLite file whole with the tables, columns of schema.hpp. Both need the format and
/// schema version of schema.hpp. Throws RecorderError saying what is wrong otherwise: missing,
/// empty, neither format, truncated, damaged, other schema.
class LogReader {
 public:
  explicit LogReader(std::filesystem::path path);
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;
  ~LogReader();

  /// Messages in receive-time order (ties in insertion order).
  class Cursor {
   public:
    Cursor(Cursor&&) noexcept;
    ~Cursor();
    /// The next message, false at the end; throws RecorderError when the file is damaged there.
    bool next(MessageView& message);
    /// Starts again from the first message.
    void rewind();

   private:
    friend class LogReader;
    struct Impl;
    explicit Cursor(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
  };

  /// Messages of the given topic ids (every topic when empty) received at from_ns or later.
  Cursor messages(std::span<const std::int64_t> topic_ids = {},
                  std::int64_t from_ns = std::numeric_limits<std::int64_t>::min()) const;

  const std::filesystem::path& path() const noexcept { return path_; }
  LogFormat format() const noexcept { return format_; }
  const std::vector<TopicRecord>& topics() const noexcept { return topics_; }
  /// The topic of that name, nullptr when the file has none.
  const TopicRecord* find_topic(std::string_view name) const noexcept;
  const Metadata& metadata() const noexcept { return metadata_; }
  /// A metadata value, empty when the key is absent.
  std::string_view metadata_value(std::string_view key) const noexcept;
  std::uint64_t message_count() const noexcept;
  std::int64_t first_ns() const noexcept {
    return first_ns_;
  }                                                           ///< first receive time, 0 when empty
  std::int64_t last_ns() const noexcept { return last_ns_; }  ///< last receive time, 0 when empty
  /// Time from the first to the last message [s].
  double duration() const noexcept { return static_cast<double>(last_ns_ - first_ns_) * 1e-9; }
  /// Samples the recorder counted as lost (metadata lost_samples), 0 when it says nothing.
  std::uint64_t lost_samples() const noexcept;

 private:
  struct Impl;
  std::filesystem::path path_;
  LogFormat format_ = LogFormat::Sqlite;
  std::unique_ptr<Impl> impl_;
  std::vector<TopicRecord> topics_;
  Metadata metadata_;
  std::int64_t first_ns_ = 0;
  std::int64_t last_ns_ = 0;
};

}  // namespace fivebar::recorder
