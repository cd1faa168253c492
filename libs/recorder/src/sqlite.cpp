#include "sqlite.hpp"

#include <utility>

namespace fivebar::recorder::sqlite {

std::string describe(const std::filesystem::path& path, std::string_view what, int code,
                     std::string_view message) {
  std::string text = path.string() + ": " + std::string(what) + ": " + std::string(message);
  switch (code & 0xff) {
    case SQLITE_NOTADB:
      return text + " (not an SQLite database)";
    case SQLITE_CORRUPT:
      return text + " (the file is damaged or truncated)";
    case SQLITE_FULL:
      return text + " (disk full: the samples committed before stay in the file and its -wal file)";
    case SQLITE_CANTOPEN:
      return text + " (cannot open the file)";
    default:
      return text;
  }
}

Statement::Statement(const Database& database, std::string_view sql) : database_(&database) {
  database.check(sqlite3_prepare_v2(database.handle(), sql.data(), static_cast<int>(sql.size()),
                                    &statement_, nullptr),
                 "prepare '" + std::string(sql.substr(0, 40)) + "'");
}

Statement::Statement(Statement&& other) noexcept
    : database_(other.database_), statement_(std::exchange(other.statement_, nullptr)) {}

Statement::~Statement() {
  sqlite3_finalize(statement_);
}

Statement& Statement::bind(int index, std::int64_t value) {
  database_->check(sqlite3_bind_int64(statement_, index, value), "bind");
  return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
  database_->check(sqlite3_bind_text(statement_, index, text.data(), static_cast<int>(text.size()),
                                     SQLITE_TRANSIENT),
                   "bind");
  return *this;
}

Statement& Statement::bind(int index, std::span<const std::byte> blob) {
  // SQLITE_STATIC: the caller keeps the bytes alive until the step.
  database_->check(sqlite3_bind_blob64(statement_, index, blob.data(), blob.size(), SQLITE_STATIC),
                   "bind");
  return *this;
}

bool Statement::step() {
  const int code = sqlite3_step(statement_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  // Reset at once, so the statement can be used again after the caller handled the error.
  const std::string message = sqlite3_errmsg(database_->handle());
  reset();
  throw RecorderError(describe(database_->path(), "read or write", code, message));
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() noexcept {
  sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
}

std::int64_t Statement::column_int(int index) const {
  return sqlite3_column_int64(statement_, index);
}

std::string Statement::column_text(int index) const {
  const auto* text = sqlite3_column_text(statement_, index);
  return text == nullptr
             ? std::string()
             : std::string(reinterpret_cast<const char*>(text),
                           static_cast<std::size_t>(sqlite3_column_bytes(statement_, index)));
}

std::span<const std::byte> Statement::column_blob(int index) const {
  const void* data = sqlite3_column_blob(statement_, index);
  const int size = sqlite3_column_bytes(statement_, index);
  return {static_cast<const std::byte*>(data), static_cast<std::size_t>(size)};
}

Database::Database(const std::filesystem::path& path, int flags) : path_(path) {
  const int code = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (code != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecorderError(describe(path, "open", code, message));
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, 2000);
}

Database::~Database() {
  sqlite3_close_v2(db_);
}

void Database::close() {
  if (db_ == nullptr) return;
  const int code = sqlite3_close(db_);
  if (code != SQLITE_OK) check(code, "close");
  db_ = nullptr;
}

void Database::check(int code, std::string_view what) const {
  if (code == SQLITE_OK || code == SQLITE_ROW || code == SQLITE_DONE) return;
  throw RecorderError(
      describe(path_, what, code, db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(code)));
}

void Database::exec(std::string_view sql, std::string_view what) const {
  const std::string text(sql);
  check(sqlite3_exec(db_, text.c_str(), nullptr, nullptr, nullptr), what);
}

std::string Database::query_text(std::string_view sql) const {
  Statement statement(*this, sql);
  return statement.step() ? statement.column_text(0) : std::string();
}

std::int64_t Database::query_int(std::string_view sql) const {
  Statement statement(*this, sql);
  return statement.step() ? statement.column_int(0) : 0;
}

}  // namespace fivebar::recorder::sqlite
