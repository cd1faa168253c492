// What the benchmark suites that start services share: child processes, their CPU time, the
// binaries beside the CLI, medians.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

extern char** environ;

namespace fivebar::bench {

/// A child process (stdout and stderr to /dev/null), ended (SIGTERM, then waited for) on
/// destruction. `environment`: "NAME=value" entries set for it on top of ours.
class Child {
 public:
  explicit Child(std::vector<std::string> args, const std::vector<std::string>& environment = {}) {
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_strings = environment;
    for (char** entry = environ; *entry != nullptr; ++entry) {
      const std::string_view text(*entry);
      const auto overridden = [&](const std::string& set) {
        return text.substr(0, text.find('=') + 1) ==
               std::string_view(set).substr(0, set.find('=') + 1);
      };
      if (std::none_of(environment.begin(), environment.end(), overridden))
        env_strings.emplace_back(text);
    }
    std::vector<char*> envp;
    for (std::string& entry : env_strings) envp.push_back(entry.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int error = posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (error != 0) throw std::runtime_error("bench: cannot start " + args[0]);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
  pid_t pid() const noexcept { return pid_; }

 private:
  pid_t pid_ = -1;
};

/// CPU time [s] the threads of process pid have run so far (their schedstat, ns); 0 when gone.
inline double cpu_seconds(pid_t pid) {
  std::uint64_t total_ns = 0;
  std::error_code error;
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", error)) {
    std::ifstream schedstat(task.path() / "schedstat");
    std::uint64_t on_cpu_ns = 0;
    if (schedstat >> on_cpu_ns) total_ns += on_cpu_ns;
  }
  return 1e-9 * static_cast<double>(total_ns);
}

/// A binary beside the running one (build/bin/).
inline std::string sibling(const char* name) {
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / name).string();
}

/// The value of rank round(q (n - 1)) among the n values, NaN for none.
inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return NAN;
  const auto rank = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + rank, values.end());
  return values[static_cast<std::size_t>(rank)];
}
inline double median(std::vector<double> values) {
  return quantile(std::move(values), 0.5);
}

}  // namespace fivebar::bench
