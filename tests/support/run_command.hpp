#pragma once

#include <sys/wait.h>

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fivebar::test {

/// What a finished command left behind.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_all(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

/// Runs `command` through the shell with a time limit [s]; captures stdout and stderr.
inline CommandResult run_command(const std::string& command, int time_limit_seconds = 120) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("fivebar_cmd_" + std::to_string(::getpid()) + "_" + std::to_string(std::rand()));
  std::filesystem::create_directories(dir);
  const std::string full = "timeout " + std::to_string(time_limit_seconds) + " " + command + " >" +
                           (dir / "out").string() + " 2>" + (dir / "err").string() + " </dev/null";
  const int status = std::system(full.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read_all(dir / "out");
  result.err = read_all(dir / "err");
  std::filesystem::remove_all(dir);
  return result;
}

}  // namespace fivebar::test
