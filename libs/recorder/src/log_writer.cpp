#include "fivebar/recorder/log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>

#include "log_formats.hpp"
#include "sqlite.hpp"

namespace fivebar::recorder {

std::string_view format_name(LogFormat format) noexcept {
  return format == LogFormat::Mcap ? "mcap" : "sqlite";
}

LogFormat parse_log_format(std::string_view name) {
  for (LogFormat format : {LogFormat::Mcap, LogFormat::Sqlite}) {
    if (name == format_name(format)) return format;
  }
  throw RecorderError("unknown log format '" + std::string(name) + "' (mcap or sqlite)");
}

std::string_view file_extension(LogFormat format) noexcept {
  return format == LogFormat::Mcap ? ".mcap" : ".db3";
}

void TopicInfo::validate() const {
  if (name.empty()) throw RecorderError("a recorded topic needs a name");
  if (type.empty()) throw RecorderError("topic '" + name + "' needs a type name");
}

void Batch::add(std::int64_t topic_id, std::int64_t timestamp_ns, std::span<const std::byte> data) {
  rows_.push_back({topic_id, timestamp_ns, arena_.size(), data.size()});
  arena_.insert(arena_.end(), data.begin(), data.end());
}

void Batch::clear() noexcept {
  rows_.clear();
  arena_.clear();
}

void Batch::swap(Batch& other) noexcept {
  rows_.swap(other.rows_);
  arena_.swap(other.arena_);
}

std::int64_t wall_clock_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::string utc_text(std::int64_t ns, const char* pattern) {
  const auto seconds = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[96];
  const std::size_t n = std::strftime(text, sizeof text, pattern, &utc);
  char milliseconds[8];
  std::snprintf(milliseconds, sizeof milliseconds, ".%03d",
                static_cast<int>(ns / 1'000'000 % 1000));
  return std::string(text, n) + milliseconds;
}

namespace {

/// Makes the file, failing when it (or a WAL of an earlier database by that name) exists.
void create_exclusively(const std::filesystem::path& path) {
  for (const char* suffix : {"-wal", "-journal"}) {
    if (std::filesystem::exists(path.string() + suffix)) {
      throw RecorderError(path.string() + ": cannot create the log: " + path.filename().string() +
                          suffix + " of an earlier database is in the way");
    }
  }
  const int fd = ::open(path.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw RecorderError(
        path.string() + ": cannot create the log: " +
        (errno == EEXIST ? std::string("the file exists") : std::string(std::strerror(errno))));
  }
  ::close(fd);
}

class SqliteStore final : public LogStore {
 public:
  SqliteStore(const std::filesystem::path& path, const Metadata& metadata)
      : db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX) {
    if (db.query_text("PRAGMA journal_mode=WAL") != "wal") {
      throw RecorderError(path.string() + ": the file system does not support SQLite's WAL mode");
    }
    db.exec("PRAGMA synchronous=NORMAL", "set synchronous=NORMAL");
    db.exec(std::string("BEGIN;") + std::string(kSchemaSql) + "COMMIT;", "create the tables");
    insert_message.emplace(db,
                           "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)");
    upsert_metadata.emplace(db,
                            "INSERT INTO metadata (key, value) VALUES (?1, ?2) "
                            "ON CONFLICT (key) DO UPDATE SET value = excluded.value");
    update_qos.emplace(db, "UPDATE topics SET offered_qos_profiles = ?2 WHERE id = ?1");
    db.exec("BEGIN");
    write_metadata(metadata);
    db.exec("COMMIT");
  }

  void add_topic(std::int64_t id, const TopicInfo& topic) override {
    sqlite::Statement insert(db,
                             "INSERT INTO topics (id, name, type, serialization_format, "
                             "offered_qos_profiles) VALUES (?1, ?2, ?3, ?4, ?5)");
    insert.bind(1, id)
        .bind(2, topic.name)
        .bind(3, topic.type)
        .bind(4, topic.serialization_format)
        .bind(5, topic.offered_qos);
    insert.run();
  }

  void set_offered_qos(std::int64_t id, std::string qos) override {
    pending_qos[id] = std::move(qos);
  }

  void commit(const Batch& batch, const Metadata& metadata) override {
    db.exec("BEGIN IMMEDIATE", "begin a batch");
    try {
      for (const Batch::Row& row : batch.rows()) {
        insert_message->bind(1, row.topic_id)
            .bind(2, row.timestamp_ns)
            .bind(3, batch.data(row))
            .run();
      }
      for (const auto& [id, qos] : pending_qos) update_qos->bind(1, id).bind(2, qos).run();
      write_metadata(metadata);
      upsert_metadata->bind(1, keys::kEndTime).bind(2, std::to_string(wall_clock_ns())).run();
      db.exec("COMMIT", "commit a batch");
    } catch (const RecorderError&) {
      sqlite3_exec(db.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
    pending_qos.clear();
  }

  /// Pages in use times the page size (WAL included).
  std::uint64_t size_bytes() const override {
    return static_cast<std::uint64_t>(db.query_int("PRAGMA page_count") *
                                      db.query_int("PRAGMA page_size"));
  }

  /// Moves the WAL into the file, one self-contained file, and leaves WAL mode: a reader opens
  /// the log read-only and cannot remove the -wal and -shm it would make beside a WAL database.
  /// Where that switch fails (a full disk) the log stays in WAL mode, as readable.
  void close() override {
    insert_message.reset();
    upsert_metadata.reset();
    update_qos.reset();
    db.exec("PRAGMA wal_checkpoint(TRUNCATE)", "checkpoint");
    sqlite3_exec(db.handle(), "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
    db.close();
  }

 private:
  void write_metadata(const Metadata& metadata) {
    for (const auto& [key, value] : metadata) upsert_metadata->bind(1, key).bind(2, value).run();
  }

  sqlite::Database db;
  std::optional<sqlite::Statement> insert_message;
  std::optional<sqlite::Statement> upsert_metadata;
  std::optional<sqlite::Statement> update_qos;
  std::map<std::int64_t, std::string> pending_qos;
};

}  // namespace

std::unique_ptr<LogStore> make_sqlite_store(const std::filesystem::path& path,
                                            const Metadata& metadata) {
  return std::make_unique<SqliteStore>(path, metadata);
}

LogWriter::LogWriter(std::filesystem::path path, const Metadata& metadata, LogFormat format)
    : path_(std::move(path)), format_(format) {
  create_exclusively(path_);
  try {
    Metadata initial = metadata;
    const std::string now = std::to_string(wall_clock_ns());
    initial[std::string(keys::kFormat)] = kFormat;
    initial[std::string(keys::kSchemaVersion)] = std::to_string(kSchemaVersion);
    initial.try_emplace(std::string(keys::kStartTime), now);
    initial[std::string(keys::kEndTime)] = now;
    store_ = format == LogFormat::Mcap ? make_mcap_store(path_, initial)
                                       : make_sqlite_store(path_, initial);
  } catch (const RecorderError&) {
    store_.reset();
    std::filesystem::remove(path_);
    throw;
  }
}

LogWriter::~LogWriter() {
  try {
    close();
  } catch (const RecorderError&) {
    // The file keeps its committed batches; nothing more can be done in a destructor.
  }
}

void LogWriter::add_topic(std::int64_t id, const TopicInfo& topic) {
  topic.validate();
  if (!store_) throw RecorderError(path_.string() + ": closed");
  store_->add_topic(id, topic);
}

void LogWriter::set_offered_qos(std::int64_t id, std::string qos) {
  if (store_) store_->set_offered_qos(id, std::move(qos));
}

void LogWriter::commit(const Batch& batch, const Metadata& metadata) {
  if (!store_) throw RecorderError(path_.string() + ": closed");
  store_->commit(batch, metadata);
  messages_ += batch.size();
}

std::uint64_t LogWriter::size_bytes() const {
  if (!store_) return std::filesystem::exists(path_) ? std::filesystem::file_size(path_) : 0;
  return store_->size_bytes();
}

void LogWriter::close() {
  if (!store_) return;
  std::unique_ptr<LogStore> store = std::move(store_);
  store->close();
}

}  // namespace fivebar::recorder
