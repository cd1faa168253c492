#pragma once

// The two file formats behind LogWriter and LogReader: each format writes through a LogStore and
// reads through a LogSource, so that neither class (nor their users) cares which format a file is.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/recorder/log_writer.hpp"

namespace fivebar::recorder {

/// One log file being written (LogWriter's operations, in one format).
class LogStore {
 public:
  virtual ~LogStore() = default;
  virtual void add_topic(std::int64_t id, const TopicInfo& topic) = 0;
  virtual void set_offered_qos(std::int64_t id, std::string qos) = 0;
  /// The batch and the metadata given, end_time_ns set to now.
  virtual void commit(const Batch& batch, const Metadata& metadata) = 0;
  virtual std::uint64_t size_bytes() const = 0;
  virtual void close() = 0;
};

/// The stores of each format, on a file just created (empty); `metadata` is the first metadata.
std::unique_ptr<LogStore> make_sqlite_store(const std::filesystem::path& path,
                                            const Metadata& metadata);
std::unique_ptr<LogStore> make_mcap_store(const std::filesystem::path& path,
                                          const Metadata& metadata);

/// Messages of a log file in receive-time order (LogReader::Cursor's operations).
class MessageSource {
 public:
  virtual ~MessageSource() = default;
  virtual bool next(MessageView& message) = 0;
  virtual void rewind() = 0;
};

/// An open log file (LogReader's operations).
class LogSource {
 public:
  virtual ~LogSource() = default;
  virtual std::unique_ptr<MessageSource> messages(std::span<const std::int64_t> topic_ids,
                                                  std::int64_t from_ns) const = 0;
};

/// Opens a file of each format, filling its topics (with their counts, by id) and metadata; throws
/// RecorderError naming the file and the reason when it is not a whole log of that format.
std::unique_ptr<LogSource> open_sqlite_source(const std::filesystem::path& path,
                                              std::vector<TopicRecord>& topics, Metadata& metadata);
std::unique_ptr<LogSource> open_mcap_source(const std::filesystem::path& path,
                                            std::vector<TopicRecord>& topics, Metadata& metadata);

/// Throws unless the metadata has the format and schema version of schema.hpp.
void check_format(const std::filesystem::path& path, const Metadata& metadata);

}  // namespace fivebar::recorder
