#include "fivebar/recorder/log_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>

#include "log_formats.hpp"
#include "mcap.hpp"
#include "sqlite.hpp"

namespace fivebar::recorder {
namespace {

constexpr std::size_t kHeaderSize = 100;
constexpr char kMagic[] = "SQLite format 3";  // and its NUL: 16 bytes

std::uint32_t big_endian(const unsigned char* bytes, std::size_t n) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < n; ++i) value = (value << 8) | bytes[i];
  return value;
}

/// The file's first bytes (up to the SQLite header's size); throws for a missing or empty file.
std::vector<unsigned char> read_header(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw RecorderError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(status))
    throw RecorderError(path.string() + ": not a regular file");
  if (std::filesystem::file_size(path) == 0)
    throw RecorderError(path.string() + ": empty file, not a fivebar log");
  std::vector<unsigned char> header(kHeaderSize);
  std::ifstream file(path, std::ios::binary);
  if (!file) throw RecorderError(path.string() + ": cannot be read");
  file.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header.size()));
  header.resize(static_cast<std::size_t>(file.gcount()));
  return header;
}

bool is_mcap(const std::vector<unsigned char>& header) {
  return mcap::has_magic(std::as_bytes(std::span(header)));
}

/// What the file's first bytes and size say, before SQLite sees it: the errors SQLite would report
/// vaguely ("file is not a database", "malformed") or only later in a query.
void check_sqlite_file(const std::filesystem::path& path,
                       const std::vector<unsigned char>& header) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path);
  if (header.size() < kHeaderSize || std::memcmp(header.data(), kMagic, sizeof kMagic) != 0) {
    throw RecorderError(path.string() +
                        ": not an MCAP file and not an SQLite database (neither's header), so not "
                        "a fivebar log");
  }
  std::uint32_t page_size = big_endian(&header[16], 2);
  if (page_size == 1) page_size = 65536;
  if (page_size < 512 || (page_size & (page_size - 1)) != 0) {
    throw RecorderError(path.string() + ": damaged SQLite header (page size " +
                        std::to_string(page_size) + ")");
  }
  // Pages committed to the write-ahead log but not yet copied back (the writer stopped before it
  // could, e.g. on a full disk) are read from it: the main file alone may then look short.
  std::filesystem::path wal = path;
  wal += "-wal";
  if (std::filesystem::file_size(wal, error) > 0 && !error) return;
  const std::uint32_t pages = big_endian(&header[28], 4);
  const bool pages_valid = pages != 0 && big_endian(&header[24], 4) == big_endian(&header[92], 4);
  const std::uintmax_t expected = static_cast<std::uintmax_t>(pages) * page_size;
  if (size % page_size != 0 || (pages_valid && size < expected)) {
    throw RecorderError(
        path.string() + ": truncated: " + std::to_string(size) + " bytes, " +
        (pages_valid ? "the header says " + std::to_string(expected)
                     : "not a whole number of " + std::to_string(page_size) + "-byte pages"));
  }
}

/// Throws unless the table exists with at least these columns.
void check_table(const sqlite::Database& db, std::string_view table,
                 std::initializer_list<std::string_view> columns) {
  sqlite::Statement info(db, "PRAGMA table_info(" + std::string(table) + ")");
  std::set<std::string, std::less<>> present;
  while (info.step()) present.insert(info.column_text(1));
  if (present.empty()) {
    throw RecorderError(db.path().string() + ": not a fivebar log: it has no table '" +
                        std::string(table) + "'");
  }
  for (std::string_view column : columns) {
    if (!present.contains(column)) {
      throw RecorderError(db.path().string() + ": not a fivebar log: table '" + std::string(table) +
                          "' has no column '" + std::string(column) + "'");
    }
  }
}

std::uint64_t to_count(std::string_view text) noexcept {
  std::uint64_t value = 0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}

}  // namespace

double TopicRecord::rate() const noexcept {
  if (count < 2 || last_ns <= first_ns) return 0.0;
  return static_cast<double>(count - 1) / (static_cast<double>(last_ns - first_ns) * 1e-9);
}

void check_format(const std::filesystem::path& path, const Metadata& metadata) {
  const auto value = [&](std::string_view key) {
    const auto it = metadata.find(key);
    return it == metadata.end() ? std::string() : it->second;
  };
  if (value(keys::kFormat) != kFormat) {
    throw RecorderError(path.string() + ": not a fivebar log: metadata format is '" +
                        value(keys::kFormat) + "', not '" + std::string(kFormat) + "'");
  }
  if (value(keys::kSchemaVersion) != std::to_string(kSchemaVersion)) {
    throw RecorderError(path.string() + ": fivebar log schema version " +
                        value(keys::kSchemaVersion) + ", this build reads version " +
                        std::to_string(kSchemaVersion));
  }
}

namespace {

class SqliteMessages final : public MessageSource {
 public:
  SqliteMessages(sqlite::Statement statement, std::int64_t from_ns)
      : statement_(std::move(statement)), from_ns_(from_ns) {
    statement_.bind(1, from_ns_);
  }
  bool next(MessageView& message) override {
    if (!statement_.step()) return false;
    message.topic_id = statement_.column_int(0);
    message.timestamp_ns = statement_.column_int(1);
    message.data = statement_.column_blob(2);
    return true;
  }
  void rewind() override {
    statement_.reset();
    statement_.bind(1, from_ns_);
  }

 private:
  sqlite::Statement statement_;
  std::int64_t from_ns_;
};

class SqliteSource final : public LogSource {
 public:
  explicit SqliteSource(const std::filesystem::path& path)
      : db_(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX) {}

  void read(std::vector<TopicRecord>& topics, Metadata& metadata) const {
    const std::filesystem::path& path = db_.path();
    check_table(db_, "metadata", {"key", "value"});
    sqlite::Statement rows(db_, "SELECT key, value FROM metadata");
    while (rows.step()) metadata.emplace(rows.column_text(0), rows.column_text(1));
    check_format(path, metadata);
    check_table(db_, "topics",
                {"id", "name", "type", "serialization_format", "offered_qos_profiles"});
    check_table(db_, "messages", {"id", "topic_id", "timestamp", "data"});
    sqlite::Statement topic_rows(db_,
                                 "SELECT id, name, type, serialization_format, "
                                 "offered_qos_profiles FROM topics ORDER BY id");
    while (topic_rows.step()) {
      topics.push_back({topic_rows.column_int(0),
                        {topic_rows.column_text(1),
                         topic_rows.column_text(2),
                         topic_rows.column_text(3),
                         topic_rows.column_text(4),
                         {}}});
    }
    // Reads every row: a damaged file fails here, before any command has printed anything.
    sqlite::Statement counts(
        db_,
        "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp), SUM(LENGTH(data)) "
        "FROM messages GROUP BY topic_id");
    while (counts.step()) {
      const std::int64_t id = counts.column_int(0);
      auto it = std::find_if(topics.begin(), topics.end(),
                             [&](const TopicRecord& t) { return t.id == id; });
      if (it == topics.end()) {
        throw RecorderError(path.string() + ": damaged log: messages of topic id " +
                            std::to_string(id) + ", which the topics table does not have");
      }
      it->count = static_cast<std::uint64_t>(counts.column_int(1));
      it->first_ns = counts.column_int(2);
      it->last_ns = counts.column_int(3);
      it->bytes = static_cast<std::uint64_t>(counts.column_int(4));
    }
  }

  std::unique_ptr<MessageSource> messages(std::span<const std::int64_t> topic_ids,
                                          std::int64_t from_ns) const override {
    std::string sql = "SELECT topic_id, timestamp, data FROM messages WHERE timestamp >= ?1";
    if (!topic_ids.empty()) {
      sql += " AND topic_id IN (";
      for (std::size_t i = 0; i < topic_ids.size(); ++i)
        sql += (i == 0 ? "" : ",") + std::to_string(topic_ids[i]);
      sql += ")";
    }
    sql += " ORDER BY timestamp, id";
    return std::make_unique<SqliteMessages>(sqlite::Statement(db_, sql), from_ns);
  }

 private:
  sqlite::Database db_;
};

}  // namespace

std::unique_ptr<LogSource> open_sqlite_source(const std::filesystem::path& path,
                                              std::vector<TopicRecord>& topics,
                                              Metadata& metadata) {
  auto source = std::make_unique<SqliteSource>(path);
  source->read(topics, metadata);
  return source;
}

struct LogReader::Impl {
  std::unique_ptr<LogSource> source;
};

struct LogReader::Cursor::Impl {
  std::unique_ptr<MessageSource> source;
};

LogReader::LogReader(std::filesystem::path path) : path_(std::move(path)) {
  const std::vector<unsigned char> header = read_header(path_);
  impl_ = std::make_unique<Impl>();
  if (is_mcap(header)) {
    format_ = LogFormat::Mcap;
    impl_->source = open_mcap_source(path_, topics_, metadata_);
  } else {
    check_sqlite_file(path_, header);
    impl_->source = open_sqlite_source(path_, topics_, metadata_);
  }
  bool any = false;
  for (const TopicRecord& topic : topics_) {
    if (topic.count == 0) continue;
    first_ns_ = any ? std::min(first_ns_, topic.first_ns) : topic.first_ns;
    last_ns_ = any ? std::max(last_ns_, topic.last_ns) : topic.last_ns;
    any = true;
  }
}

LogReader::~LogReader() = default;

const TopicRecord* LogReader::find_topic(std::string_view name) const noexcept {
  const auto it = std::find_if(topics_.begin(), topics_.end(),
                               [&](const TopicRecord& t) { return t.info.name == name; });
  return it == topics_.end() ? nullptr : &*it;
}

std::string_view LogReader::metadata_value(std::string_view key) const noexcept {
  const auto it = metadata_.find(key);
  return it == metadata_.end() ? std::string_view() : std::string_view(it->second);
}

std::uint64_t LogReader::message_count() const noexcept {
  std::uint64_t total = 0;
  for (const TopicRecord& topic : topics_) total += topic.count;
  return total;
}

std::uint64_t LogReader::lost_samples() const noexcept {
  return to_count(metadata_value(keys::kLostSamples));
}

LogReader::Cursor LogReader::messages(std::span<const std::int64_t> topic_ids,
                                      std::int64_t from_ns) const {
  return Cursor(
      std::make_unique<Cursor::Impl>(Cursor::Impl{impl_->source->messages(topic_ids, from_ns)}));
}

LogReader::Cursor::Cursor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LogReader::Cursor::Cursor(Cursor&&) noexcept = default;
LogReader::Cursor::~Cursor() = default;

bool LogReader::Cursor::next(MessageView& message) {
  return impl_->source->next(message);
}

void LogReader::Cursor::rewind() {
  impl_->source->rewind();
}

}  // namespace fivebar::recorder
