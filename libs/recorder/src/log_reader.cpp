#include "fivebar/recorder/log_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>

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

/// What the file's first bytes and size say, before SQLite sees it: the errors SQLite would report
/// vaguely ("file is not a database", "malformed") or only later in a query.
void check_file(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw RecorderError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(status))
    throw RecorderError(path.string() + ": not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path);
  if (size == 0) throw RecorderError(path.string() + ": empty file, not a fivebar log");
  std::array<unsigned char, kHeaderSize> header{};
  std::ifstream file(path, std::ios::binary);
  if (!file) throw RecorderError(path.string() + ": cannot be read");
  file.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header.size()));
  if (static_cast<std::size_t>(file.gcount()) < kHeaderSize ||
      std::memcmp(header.data(), kMagic, sizeof kMagic) != 0) {
    throw RecorderError(path.string() +
                        ": not an SQLite database (no SQLite header), so not a fivebar log");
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

struct LogReader::Impl {
  explicit Impl(const std::filesystem::path& path)
      : db(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX) {}
  sqlite::Database db;
};

struct LogReader::Cursor::Impl {
  sqlite::Statement statement;
  std::int64_t from_ns;
};

LogReader::LogReader(std::filesystem::path path) : path_(std::move(path)) {
  check_file(path_);
  impl_ = std::make_unique<Impl>(path_);
  const sqlite::Database& db = impl_->db;
  check_table(db, "metadata", {"key", "value"});
  sqlite::Statement metadata(db, "SELECT key, value FROM metadata");
  while (metadata.step()) metadata_.emplace(metadata.column_text(0), metadata.column_text(1));
  if (metadata_value(keys::kFormat) != kFormat) {
    throw RecorderError(path_.string() + ": not a fivebar log: metadata format is '" +
                        std::string(metadata_value(keys::kFormat)) + "', not '" +
                        std::string(kFormat) + "'");
  }
  if (metadata_value(keys::kSchemaVersion) != std::to_string(kSchemaVersion)) {
    throw RecorderError(path_.string() + ": fivebar log schema version " +
                        std::string(metadata_value(keys::kSchemaVersion)) +
                        ", this build reads version " + std::to_string(kSchemaVersion));
  }
  check_table(db, "topics", {"id", "name", "type", "serialization_format", "offered_qos_profiles"});
  check_table(db, "messages", {"id", "topic_id", "timestamp", "data"});
  sqlite::Statement topics(
      db,
      "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id");
  while (topics.step()) {
    topics_.push_back({topics.column_int(0),
                       {topics.column_text(1), topics.column_text(2), topics.column_text(3),
                        topics.column_text(4)}});
  }
  // Reads every row: a damaged file fails here, before any command has printed anything.
  sqlite::Statement counts(
      db,
      "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp), SUM(LENGTH(data)) "
      "FROM messages GROUP BY topic_id");
  bool any = false;
  while (counts.step()) {
    const std::int64_t id = counts.column_int(0);
    auto it = std::find_if(topics_.begin(), topics_.end(),
                           [&](const TopicRecord& t) { return t.id == id; });
    if (it == topics_.end()) {
      throw RecorderError(path_.string() + ": damaged log: messages of topic id " +
                          std::to_string(id) + ", which the topics table does not have");
    }
    it->count = static_cast<std::uint64_t>(counts.column_int(1));
    it->first_ns = counts.column_int(2);
    it->last_ns = counts.column_int(3);
    it->bytes = static_cast<std::uint64_t>(counts.column_int(4));
    first_ns_ = any ? std::min(first_ns_, it->first_ns) : it->first_ns;
    last_ns_ = any ? std::max(last_ns_, it->last_ns) : it->last_ns;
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
  std::string sql = "SELECT topic_id, timestamp, data FROM messages WHERE timestamp >= ?1";
  if (!topic_ids.empty()) {
    sql += " AND topic_id IN (";
    for (std::size_t i = 0; i < topic_ids.size(); ++i)
      sql += (i == 0 ? "" : ",") + std::to_string(topic_ids[i]);
    sql += ")";
  }
  sql += " ORDER BY timestamp, id";
  auto impl =
      std::make_unique<Cursor::Impl>(Cursor::Impl{sqlite::Statement(impl_->db, sql), from_ns});
  impl->statement.bind(1, from_ns);
  return Cursor(std::move(impl));
}

LogReader::Cursor::Cursor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LogReader::Cursor::Cursor(Cursor&&) noexcept = default;
LogReader::Cursor::~Cursor() = default;

bool LogReader::Cursor::next(MessageView& message) {
  if (!impl_->statement.step()) return false;
  message.topic_id = impl_->statement.column_int(0);
  message.timestamp_ns = impl_->statement.column_int(1);
  message.data = impl_->statement.column_blob(2);
  return true;
}

void LogReader::Cursor::rewind() {
  impl_->statement.reset();
  impl_->statement.bind(1, impl_->from_ns);
}

}  // namespace fivebar::recorder
