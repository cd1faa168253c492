#pragma once

// Shared parts of the recorder tests: scratch directories, rows with recognisable bytes, and the
// sqlite3 tool as the independent reader of a file.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fivebar/recorder/log_writer.hpp"
#include "run_command.hpp"

namespace fivebar::recorder::test {

/// A directory of the test's own, removed when the test passed.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("fivebar_recorder_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_);
  }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Bytes of message i of a topic: its size and contents depend on both.
inline std::vector<std::byte> payload(std::int64_t topic, std::uint64_t i) {
  std::vector<std::byte> bytes(16 + (i * 7 + static_cast<std::uint64_t>(topic)) % 200);
  for (std::size_t k = 0; k < bytes.size(); ++k)
    bytes[k] = std::byte(static_cast<unsigned char>(i * 31 + k + topic));
  return bytes;
}

/// The sqlite3 tool's answer to one query (trailing newline removed); fails the test on an error.
inline std::string sqlite3_query(const std::filesystem::path& file, const std::string& sql) {
  const auto result =
      fivebar::test::run_command("sqlite3 '" + file.string() + "' \"" + sql + "\"", 30);
  EXPECT_EQ(result.exit_code, 0) << result.err;
  std::string out = result.out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

}  // namespace fivebar::recorder::test
