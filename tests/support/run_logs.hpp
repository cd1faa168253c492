#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

namespace fivebar::test {

/// True for a run log of fivebar-logd by its name: .mcap (the default format) or .db3 (SQLite).
inline bool is_run_log(const std::filesystem::path& path) {
  return path.extension() == ".mcap" || path.extension() == ".db3";
}

/// The run log fivebar-logd wrote into `dir`; empty, with a failure, unless there is one only.
inline std::filesystem::path the_run_log(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (is_run_log(entry.path())) files.push_back(entry.path());
  }
  EXPECT_EQ(files.size(), 1u);
  return files.empty() ? std::filesystem::path() : files.front();
}

}  // namespace fivebar::test
