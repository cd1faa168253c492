#include "fivebar/execution/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace fivebar::execution {
namespace {

constexpr std::int64_t kNanoseconds = 1'000'000'000;

timespec to_timespec(std::int64_t ns) noexcept {
  return {static_cast<time_t>(ns / kNanoseconds), static_cast<long>(ns % kNanoseconds)};
}

/// Touches a stack area so that its pages are mapped (and locked) before the loop needs them.
void prefault_stack() noexcept {
  constexpr std::size_t kBytes = 64 * 1024;
  unsigned char area[kBytes];
  std::memset(area, 0, kBytes);
  __asm__ __volatile__("" : : "r"(area) : "memory");  // the writes must happen
}

}  // namespace

std::int64_t monotonic_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * kNanoseconds + now.tv_nsec;
}

void RealtimeOptions::validate() const {
  if (priority < 0 || priority > 99) {
    throw std::invalid_argument("real-time priority must be in [0, 99] (0: no SCHED_FIFO)");
  }
}

std::string RealtimeReport::describe() const {
  std::string text =
      fifo ? "SCHED_FIFO " + std::to_string(priority) : "plain scheduling (SCHED_OTHER)";
  text += memory_locked ? ", memory locked" : ", memory not locked";
  if (!problems.empty()) text += " (" + problems + ")";
  return text;
}

RealtimeReport enter_realtime(const RealtimeOptions& options) {
  options.validate();
  RealtimeReport report;
  const auto refused = [&](const char* what, int error) {
    if (!report.problems.empty()) report.problems += "; ";
    report.problems += std::string(what) + ": " + std::strerror(error);
  };
  if (options.priority > 0) {
    const sched_param parameters{options.priority};
    if (const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &parameters);
        error == 0) {
      report.fifo = true;
      report.priority = options.priority;
    } else {
      refused("SCHED_FIFO refused", error);
    }
  }
  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report.memory_locked = true;
    } else {
      refused("mlockall refused", errno);
    }
  }
  prefault_stack();
  return report;
}

PeriodicTimer::PeriodicTimer(std::int64_t period_ns) : period_(period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("timer period must be positive");
}

void PeriodicTimer::start() noexcept {
  next_ = monotonic_ns() + period_;
}

Wakeup PeriodicTimer::wait() noexcept {
  const timespec deadline = to_timespec(next_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
  return {next_, monotonic_ns()};
}

std::int64_t PeriodicTimer::finish() noexcept {
  next_ += period_;
  const std::int64_t now = monotonic_ns();
  if (now < next_) return 0;
  const std::int64_t missed = (now - next_) / period_ + 1;
  next_ += missed * period_;
  return missed;
}

}  // namespace fivebar::execution
