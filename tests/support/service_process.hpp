#pragma once

// A service binary run by a test: started with its arguments (stderr and stdout to a log file),
// waited for until its log shows a line, and stopped (SIGTERM, then SIGKILL) in the destructor,
// so no process outlives a test, even a failing one. The child also dies with the test process
// (PR_SET_PDEATHSIG).

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "run_command.hpp"

namespace fivebar::test {

class ServiceProcess {
 public:
  ServiceProcess(std::string binary, std::vector<std::string> args, std::filesystem::path log)
      : log_(std::move(log)) {
    std::vector<std::string> argv_strings{binary};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& arg : argv_strings) argv.push_back(arg.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;
  ~ServiceProcess() { stop(); }

  /// True once the log holds `text` `occurrence` times, false on timeout or exit.
  bool wait_for_log(const std::string& text,
                    std::chrono::milliseconds timeout = std::chrono::seconds(30),
                    std::size_t occurrence = 1) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (count(log_text(), text) >= occurrence) return true;
      if (!running()) return count(log_text(), text) >= occurrence;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  std::string log_text() const { return read_all(log_); }
  bool running() const {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == 0) return true;
    exit_code_ = decode(status);
    pid_ = -1;  // reaped: never signal a pid that may be reused
    return false;
  }
  /// SIGTERM, waits up to 10 s (then SIGKILL); returns the exit status (-1 when killed).
  int stop() { return end(SIGTERM); }
  /// SIGKILL at once, as a crash would.
  void kill() { end(SIGKILL); }
  pid_t pid() const { return pid_; }

 private:
  static std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  }
  static int decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

  int end(int signal) {
    if (pid_ <= 0) return exit_code_;
    ::kill(pid_, signal);
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
    exit_code_ = decode(status);
    return exit_code_;
  }

  std::filesystem::path log_;
  mutable pid_t pid_ = -1;
  mutable int exit_code_ = -1;
};

/// envd's arguments with `--state-dir dir` added unless they name one: a test's envd keeps its
/// state in the test's directory, never in the machine's /var/lib/fivebar, whose directory per
/// domain the first envd to open it locks.
inline void give_envd_state_dir(std::vector<std::string>& args, const std::filesystem::path& dir) {
  for (const std::string& arg : args) {
    if (arg == "--state-dir") return;
  }
  args.insert(args.end(), {"--state-dir", dir.string()});
}

}  // namespace fivebar::test
