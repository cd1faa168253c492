#pragma once

#include <filesystem>

namespace fivebar::test {

/// True for a run log of fivebar-logd by its name: .mcap (the default format) or .db3 (SQLite).
inline bool is_run_log(const std::filesystem::path& path) {
  return path.extension() == ".mcap" || path.extension() == ".db3";
}

}  // namespace fivebar::test
