#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/recorder/schema.hpp"

namespace fivebar::recorder {

/// Key/value rows of the metadata table.
using Metadata = std::map<std::string, std::string, std::less<>>;

/// Samples waiting for the next commit: topic id, receive time and bytes per row, the bytes in one
/// arena. clear() keeps the memory, so a steady stream stops allocating after the first batches.
class Batch {
 public:
  struct Row {
    std::int64_t topic_id = 0;
    std::int64_t timestamp_ns = 0;  ///< receive time [ns since the epoch]
    std::size_t offset = 0;         ///< into the arena
    std::size_t size = 0;
  };

  void add(std::int64_t topic_id, std::int64_t timestamp_ns, std::span<const std::byte> data);
  void clear() noexcept;
  void swap(Batch& other) noexcept;
  std::size_t size() const noexcept { return rows_.size(); }
  bool empty() const noexcept { return rows_.empty(); }
  std::size_t bytes() const noexcept { return arena_.size(); }  ///< sample bytes held
  std::span<const Row> rows() const noexcept { return rows_; }
  std::span<const std::byte> data(const Row& row) const noexcept {
    return {arena_.data() + row.offset, row.size};
  }

 private:
  std::vector<Row> rows_;
  std::vector<std::byte> arena_;
};

class LogStore;

/// Writes one log file: creates it (never over an existing file), in either format. SQLite: WAL
/// mode with synchronous=NORMAL, one transaction per commit, rollback-journal mode once closed
/// (readers open it read-only and leave nothing beside it). MCAP: one zstd chunk and its message
/// indexes per commit, handed to the kernel (write) before commit returns; close() writes the
/// summary (repair_log writes it for a file whose writer was killed). A process killed at any
/// moment leaves a file holding every committed batch. Not thread-safe: one thread writes.
class LogWriter {
 public:
  /// Creates the file (and its tables); the metadata gets format, schema version, start and end
  /// time, plus `metadata`. Throws RecorderError when the file exists or cannot be made.
  LogWriter(std::filesystem::path path, const Metadata& metadata,
            LogFormat format = LogFormat::Sqlite);
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  ~LogWriter();

  /// Adds a topic under a chosen id (the files of one run keep the same ids); throws RecorderError
  /// for an invalid topic or a name or id already there.
  void add_topic(std::int64_t id, const TopicInfo& topic);
  /// Replaces the offered QoS text of a topic, in the next commit.
  void set_offered_qos(std::int64_t id, std::string qos);
  /// Inserts the batch's rows, the metadata given and end_time_ns (now) in one transaction.
  /// Throws RecorderError (disk full, file removed...); the file then holds the earlier commits.
  void commit(const Batch& batch, const Metadata& metadata = {});
  /// Size of the file [bytes] (SQLite: pages in use times the page size, WAL included).
  std::uint64_t size_bytes() const;
  std::uint64_t messages() const noexcept { return messages_; }  ///< committed rows
  const std::filesystem::path& path() const noexcept { return path_; }
  LogFormat format() const noexcept { return format_; }
  /// Closes the file, self-contained (SQLite: the WAL moved into it; MCAP: with its summary).
  /// Further calls do nothing.
  void close();

 private:
  std::filesystem::path path_;
  LogFormat format_;
  std::unique_ptr<LogStore> store_;
  std::uint64_t messages_ = 0;
};

/// What repair_log did.
struct RepairReport {
  bool repaired = false;        ///< false: the file was whole (closed MCAP, or SQLite)
  std::uint64_t messages = 0;   ///< in the file afterwards
  std::uint64_t chunks = 0;     ///< MCAP chunks kept
  std::uint64_t cut_bytes = 0;  ///< of a record the writer did not finish, dropped
};

/// Finishes an MCAP log whose writer was killed: cuts it after its last whole record and appends
/// what close() would have written (the last chunk's missing message indexes, the metadata with
/// end_time_ns at its last message, Data End, summary, footer). A whole file, MCAP or SQLite (whose
/// reader replays the WAL), is left as it is. Throws RecorderError for a file that is not a log.
RepairReport repair_log(const std::filesystem::path& path);

/// Now as ns since the Unix epoch (CLOCK_REALTIME), the clock of receive timestamps.
std::int64_t wall_clock_ns() noexcept;
/// A time [ns since the epoch] in UTC: `pattern` as strftime writes it, then ".mmm" milliseconds.
std::string utc_text(std::int64_t ns, const char* pattern);

}  // namespace fivebar::recorder
