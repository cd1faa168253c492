#pragma once

// Owners of an SQLite connection and of its prepared statements, errors turned into RecorderError
// naming the file. Private to libs/recorder.

#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "fivebar/recorder/schema.hpp"

namespace fivebar::recorder::sqlite {

/// "FILE: what: SQLite's message", with a plain word for the codes that mean a bad file.
std::string describe(const std::filesystem::path& path, std::string_view what, int code,
                     std::string_view message);

class Database;

/// A prepared statement; reset and its bindings cleared before every reuse.
class Statement {
 public:
  Statement(const Database& database, std::string_view sql);
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  ~Statement();

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, std::span<const std::byte> blob);
  /// One step: true while it yields a row, false when done; throws RecorderError on an error.
  bool step();
  /// Steps to the end (statements without rows).
  void run();
  void reset() noexcept;

  std::int64_t column_int(int index) const;
  std::string column_text(int index) const;
  std::span<const std::byte> column_blob(int index) const;

 private:
  const Database* database_;
  sqlite3_stmt* statement_ = nullptr;
};

/// An open connection; closed in the destructor.
class Database {
 public:
  Database(const std::filesystem::path& path, int flags);
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  /// Runs SQL without results (several statements allowed).
  void exec(std::string_view sql, std::string_view what = "execute") const;
  /// The first column of the first row of a query, as text ("" when there is no row).
  std::string query_text(std::string_view sql) const;
  std::int64_t query_int(std::string_view sql) const;
  /// Throws RecorderError from the connection's last error when code is not one of the ok codes.
  void check(int code, std::string_view what) const;
  /// Closes now; errors after a successful close are reported by the destructor no more.
  void close();

  sqlite3* handle() const noexcept { return db_; }
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace fivebar::recorder::sqlite
