// The MCAP format of the log files: its store (writer), its source (reader) and repair_log.

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "log_formats.hpp"
#include "mcap.hpp"

namespace fivebar::recorder {
namespace {

std::string system_error(const std::filesystem::path& path, const char* what) {
  return path.string() + ": " + what + ": " + std::strerror(errno);
}

/// Writes all of bytes at the file's end; throws RecorderError (disk full...).
void write_all(int fd, const std::filesystem::path& path, std::span<const std::byte> bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == ENOSPC) {
      throw RecorderError(path.string() +
                          ": cannot write the log (disk full: the samples committed before stay "
                          "in the file)");
    }
    if (n < 0) throw RecorderError(system_error(path, "cannot write the log"));
    bytes = bytes.subspan(static_cast<std::size_t>(n));
  }
}

/// The metadata end_time_ns says, or the last message's time when that is later: a writer that
/// was killed wrote the metadata record only when something other than the time changed.
void end_at_last_message(Metadata& metadata, std::uint64_t last_message_ns) {
  std::string& end = metadata[std::string(keys::kEndTime)];
  std::int64_t end_ns = 0;
  try {
    end_ns = end.empty() ? 0 : std::stoll(end);
  } catch (const std::exception&) {
    end_ns = 0;
  }
  end = std::to_string(std::max(end_ns, static_cast<std::int64_t>(last_message_ns)));
}

class McapStore final : public LogStore {
 public:
  McapStore(const std::filesystem::path& path, const Metadata& metadata)
      : path_(path), metadata_(metadata) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw RecorderError(system_error(path, "cannot open the log"));
    out_.assign(mcap::kMagic.begin(), mcap::kMagic.end());
    const auto recorder = metadata.find(keys::kRecorder);
    mcap::RecordBuilder(out_)
        .begin(mcap::Op::Header)
        .string("")  // profile: none of the well-known ones
        .string(recorder == metadata.end() ? "fivebar recorder" : recorder->second)
        .end();
    append_metadata();
    flush();
  }
  McapStore(const McapStore&) = delete;
  McapStore& operator=(const McapStore&) = delete;
  ~McapStore() override {
    if (fd_ >= 0) ::close(fd_);
  }

  void add_topic(std::int64_t id, const TopicInfo& topic) override {
    if (id < 1 || id > UINT16_MAX) {
      throw RecorderError(path_.string() + ": topic id " + std::to_string(id) +
                          " outside the MCAP channel ids [1, 65535]");
    }
    const auto channel = static_cast<std::uint16_t>(id);
    if (topics_.contains(channel) ||
        std::any_of(topics_.begin(), topics_.end(),
                    [&](const auto& entry) { return entry.second == topic.name; })) {
      throw RecorderError(path_.string() + ": topic '" + topic.name + "' or id " +
                          std::to_string(id) + " is already there");
    }
    mcap::RecordBuilder record(out_);
    // A Schema record for every type, so that the type name is kept: without an IDL text its
    // encoding is empty (the specification's "no schema available").
    std::uint16_t schema_id = 0;
    const auto known = schema_ids_.find(topic.type);
    if (known != schema_ids_.end()) {
      schema_id = known->second;
    } else {
      schema_id = static_cast<std::uint16_t>(schema_ids_.size() + 1);
      schema_ids_.emplace(topic.type, schema_id);
      const std::size_t start = out_.size();
      record.begin(mcap::Op::Schema)
          .u16(schema_id)
          .string(topic.type)
          .string(topic.schema.empty() ? "" : "omgidl")
          .string(topic.schema)
          .end();
      summary_.schemas.insert(summary_.schemas.end(), out_.begin() + static_cast<long>(start),
                              out_.end());
      ++summary_.schema_count;
    }
    const std::size_t start = out_.size();
    record.begin(mcap::Op::Channel)
        .u16(channel)
        .u16(schema_id)
        .string(topic.name)
        .string(topic.serialization_format)
        .string_map({})
        .end();
    summary_.channels.insert(summary_.channels.end(), out_.begin() + static_cast<long>(start),
                             out_.end());
    ++summary_.channel_count;
    topics_.emplace(channel, topic.name);
    flush();
    set_offered_qos(id, topic.offered_qos);
  }

  void set_offered_qos(std::int64_t id, std::string qos) override {
    const auto topic = topics_.find(static_cast<std::uint16_t>(id));
    if (topic != topics_.end()) set(std::string(keys::kOfferedQosPrefix) + topic->second, qos);
  }

  void commit(const Batch& batch, const Metadata& metadata) override {
    if (broken_) throw RecorderError(path_.string() + ": an earlier write failed");
    if (!batch.empty()) encoder_.append(out_, offset_, batch, summary_);
    for (const auto& [key, value] : metadata) set(key, value);
    metadata_[std::string(keys::kEndTime)] = std::to_string(wall_clock_ns());
    if (metadata_changed_) append_metadata();
    flush();
  }

  std::uint64_t size_bytes() const override { return offset_; }

  void close() override {
    if (fd_ < 0) return;
    const int fd = fd_;
    fd_ = -1;
    if (broken_) {
      // Back to the end of the last whole commit: the file reads (and repairs) without the rest.
      const bool cut = ::ftruncate(fd, static_cast<off_t>(offset_)) == 0;
      ::close(fd);
      if (!cut) throw RecorderError(system_error(path_, "cannot cut a failed write off the log"));
      return;
    }
    metadata_[std::string(keys::kEndTime)] = std::to_string(wall_clock_ns());
    append_metadata();
    mcap::append_end(out_, offset_, summary_, data_crc_);
    fd_ = fd;
    flush();
    fd_ = -1;
    const bool synced = ::fsync(fd) == 0;
    ::close(fd);
    if (!synced) throw RecorderError(system_error(path_, "cannot sync the log"));
  }

 private:
  void set(const std::string& key, const std::string& value) {
    auto [it, inserted] = metadata_.try_emplace(key, value);
    if (inserted) {
      metadata_changed_ = true;
    } else if (it->second != value) {
      it->second = value;
      metadata_changed_ = true;
    }
  }

  void append_metadata() {
    const std::size_t start = out_.size();
    mcap::append_metadata(out_, metadata_);
    summary_.metadata.push_back({offset_ + start, out_.size() - start});
    metadata_changed_ = false;
  }

  /// Hands the records built so far to the kernel: from then on they survive the process.
  void flush() {
    try {
      write_all(fd_, path_, out_);
    } catch (const RecorderError&) {
      broken_ = true;
      out_.clear();
      throw;
    }
    data_crc_ = mcap::crc32(out_, data_crc_);
    offset_ += out_.size();
    out_.clear();
  }

  std::filesystem::path path_;
  int fd_ = -1;
  std::vector<std::byte> out_;  ///< records not yet written
  std::uint64_t offset_ = 0;    ///< bytes in the file
  std::uint32_t data_crc_ = 0;  ///< of those bytes
  bool broken_ = false;         ///< a write failed: the file ends at offset_ plus a part record
  Metadata metadata_;
  bool metadata_changed_ = false;  ///< since the last metadata record, end_time_ns aside
  std::map<std::uint16_t, std::string> topics_;  ///< channel id -> topic name
  std::map<std::string, std::uint16_t> schema_ids_;
  mcap::ChunkEncoder encoder_;
  mcap::Summary summary_;
};

/// Messages of a scanned file in time order (ties in file order), chunks decompressed as needed.
class McapMessages final : public MessageSource {
 public:
  McapMessages(const std::filesystem::path& path, std::span<const std::byte> file,
               const mcap::Scan& scan, std::vector<std::uint32_t> order)
      : path_(path), file_(file), scan_(scan), order_(std::move(order)) {}

  bool next(MessageView& message) override {
    if (position_ == order_.size()) return false;
    const mcap::ScannedMessage& found = scan_.messages[order_[position_++]];
    if (found.chunk != loaded_) {
      mcap::read_chunk(path_, file_, scan_.chunks[found.chunk], chunk_);
      loaded_ = found.chunk;
    }
    message.topic_id = found.channel;
    message.timestamp_ns = found.log_time;
    message.data = std::span<const std::byte>(chunk_).subspan(found.offset, found.size);
    return true;
  }

  void rewind() override { position_ = 0; }

 private:
  const std::filesystem::path& path_;
  std::span<const std::byte> file_;
  const mcap::Scan& scan_;
  std::vector<std::uint32_t> order_;  ///< into scan_.messages
  std::size_t position_ = 0;
  std::uint32_t loaded_ = UINT32_MAX;  ///< chunk in chunk_
  std::vector<std::byte> chunk_;
};

class McapSource final : public LogSource {
 public:
  explicit McapSource(const std::filesystem::path& path)
      : path_(path), file_(path), scan_(mcap::scan(path, file_.bytes())) {}

  void read(std::vector<TopicRecord>& topics, Metadata& metadata) const {
    metadata = scan_.metadata;
    check_format(path_, metadata);
    if (!scan_.closed) end_at_last_message(metadata, scan_.summary.end_time);
    for (const mcap::ScannedChannel& channel : scan_.channels) {
      const auto qos = metadata.find(std::string(keys::kOfferedQosPrefix) + channel.topic);
      topics.push_back(
          {channel.id,
           {channel.topic, channel.schema_name, channel.message_encoding,
            qos == metadata.end() ? std::string() : qos->second, channel.schema_text}});
    }
    std::erase_if(metadata, [](const auto& entry) {
      return entry.first.starts_with(keys::kOfferedQosPrefix);
    });
    std::sort(topics.begin(), topics.end(),
              [](const TopicRecord& a, const TopicRecord& b) { return a.id < b.id; });
    for (const mcap::ScannedMessage& message : scan_.messages) {
      TopicRecord& topic = *std::find_if(topics.begin(), topics.end(), [&](const TopicRecord& t) {
        return t.id == message.channel;
      });
      topic.first_ns =
          topic.count == 0 ? message.log_time : std::min(topic.first_ns, message.log_time);
      topic.last_ns = std::max(topic.last_ns, message.log_time);
      topic.bytes += message.size;
      ++topic.count;
    }
  }

  std::unique_ptr<MessageSource> messages(std::span<const std::int64_t> topic_ids,
                                          std::int64_t from_ns) const override {
    std::vector<std::uint32_t> order;
    for (std::uint32_t i = 0; i < scan_.messages.size(); ++i) {
      const mcap::ScannedMessage& message = scan_.messages[i];
      if (message.log_time < from_ns) continue;
      if (!topic_ids.empty() &&
          std::find(topic_ids.begin(), topic_ids.end(), message.channel) == topic_ids.end())
        continue;
      order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return scan_.messages[a].log_time < scan_.messages[b].log_time;
    });
    return std::make_unique<McapMessages>(path_, file_.bytes(), scan_, std::move(order));
  }

 private:
  std::filesystem::path path_;
  mcap::MappedFile file_;
  mcap::Scan scan_;
};

}  // namespace

std::unique_ptr<LogStore> make_mcap_store(const std::filesystem::path& path,
                                          const Metadata& metadata) {
  return std::make_unique<McapStore>(path, metadata);
}

std::unique_ptr<LogSource> open_mcap_source(const std::filesystem::path& path,
                                            std::vector<TopicRecord>& topics, Metadata& metadata) {
  auto source = std::make_unique<McapSource>(path);
  source->read(topics, metadata);
  return source;
}

RepairReport repair_log(const std::filesystem::path& path) {
  RepairReport report;
  std::vector<std::byte> tail;
  std::uint64_t keep = 0;
  {
    const LogReader log(path);  // refuses what is not a log, damaged chunks included
    report.messages = log.message_count();
    const mcap::MappedFile file(path);
    if (!mcap::has_magic(file.bytes())) return report;
    mcap::Scan scan = mcap::scan(path, file.bytes());
    report.chunks = scan.chunks.size();
    if (scan.closed) return report;
    keep = scan.valid_end;
    report.cut_bytes = file.bytes().size() - keep;
    if (!scan.missing_indexes.empty()) {
      mcap::append_message_indexes(tail, keep, scan.missing_indexes, scan.summary.chunks.back());
    }
    end_at_last_message(scan.metadata, scan.summary.end_time);
    const std::size_t start = tail.size();
    mcap::append_metadata(tail, scan.metadata);
    scan.summary.metadata.push_back({keep + start, tail.size() - start});
    mcap::append_end(tail, keep, scan.summary,
                     mcap::crc32(file.bytes().subspan(0, static_cast<std::size_t>(keep))));
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw RecorderError(system_error(path, "cannot open the log to repair it"));
  const bool done = ::ftruncate(fd, static_cast<off_t>(keep)) == 0 &&
                    ::lseek(fd, static_cast<off_t>(keep), SEEK_SET) >= 0;
  try {
    if (!done) throw RecorderError(system_error(path, "cannot cut the log"));
    write_all(fd, path, tail);
    if (::fsync(fd) != 0) throw RecorderError(system_error(path, "cannot sync the log"));
  } catch (const RecorderError&) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  report.repaired = true;
  return report;
}

}  // namespace fivebar::recorder
