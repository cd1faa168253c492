#pragma once

#include <spdlog/logger.h>
#include <chrono>
#include <csignal>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace fivebar::service {

/// Blocks SIGINT and SIGTERM in every thread created after it, and reports them through a
/// signalfd: services poll `stop_requested()` or wait in `wait(timeout)`. One per process, made
/// first thing in main().
class ShutdownSignal {
 public:
  ShutdownSignal();
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// Waits up to `timeout` for SIGINT/SIGTERM; true once one has arrived.
  bool wait(std::chrono::milliseconds timeout);
  /// True once SIGINT or SIGTERM has arrived (does not wait).
  bool stop_requested();
  /// The signal that asked to stop, 0 before.
  int signal_number() const { return received_; }

 private:
  int fd_ = -1;
  int received_ = 0;
  sigset_t previous_mask_{};
};

/// Thrown by a service that must not run beside another one already doing its work (fivebar-execd:
/// its robot is served by another executor); the service exits with kExitRefusedToStart.
class RefusedToStart : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
inline constexpr int kExitRefusedToStart = 3;

/// The values of a log level (`--log-level`).
inline const std::vector<std::string> kLogLevels{"trace", "debug", "info", "warn", "error", "off"};

/// A logger that writes to stderr, one line per message; under systemd (JOURNAL_STREAM set) each
/// line starts with the sd-daemon priority prefix (<3> error ... <7> debug) and has no timestamp,
/// since journald adds its own. `level`: one of kLogLevels.
std::shared_ptr<spdlog::logger> make_logger(const std::string& name, const std::string& level);

/// How long a service's DDS teardown (the participant's deletion, after its own stop) may take.
inline constexpr std::chrono::milliseconds kDdsTeardownDeadline{1000};

/// Runs `teardown` on the calling thread; should it take longer than `deadline`, logs "DDS
/// teardown did not finish within X s: exiting anyway" and ends the process at once (_exit) with
/// `exit_status`, the status the service would have had. For Cyclone's participant deletion, which
/// joins its receive threads: once the interface is gone (a USB adapter unplugged) the packet that
/// wakes them cannot be sent and they wait in recvmsg for good.
void run_with_deadline(const std::function<void()>& teardown, std::chrono::milliseconds deadline,
                       spdlog::logger& logger, int exit_status);

/// systemd notifications; each is a no-op unless the service runs under systemd (NOTIFY_SOCKET).
void notify_ready(const std::string& status);
void notify_status(const std::string& status);
void notify_stopping();

}  // namespace fivebar::service
