#pragma once

#include <cstdint>
#include <string>

namespace fivebar::execution {

/// CLOCK_MONOTONIC now [ns].
std::int64_t monotonic_ns() noexcept;

/// What a real-time thread asks of the system.
struct RealtimeOptions {
  int priority = 80;        ///< SCHED_FIFO priority in [1, 99]; 0: stay SCHED_OTHER
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) for the process

  /// Throws std::invalid_argument unless priority is in [0, 99].
  void validate() const;
};

/// What the system granted.
struct RealtimeReport {
  bool fifo = false;           ///< the thread runs SCHED_FIFO
  int priority = 0;            ///< its priority when fifo
  bool memory_locked = false;  ///< the process memory is locked
  std::string problems;        ///< why something asked for was refused, empty otherwise

  /// "SCHED_FIFO 80, memory locked" or "plain scheduling (SCHED_OTHER), memory not locked: ...".
  std::string describe() const;
};

/// Asks SCHED_FIFO for the calling thread and locks the process memory, as far as permitted
/// (prefaults some stack too); never throws for a refusal, the report says what was granted.
RealtimeReport enter_realtime(const RealtimeOptions& options);

/// Timing of one wake-up of a PeriodicTimer.
struct Wakeup {
  std::int64_t deadline = 0;  ///< the deadline slept to, CLOCK_MONOTONIC [ns]
  std::int64_t woke = 0;      ///< when the thread ran again [ns]
  std::int64_t lateness() const noexcept { return woke - deadline; }
};

/// Periodic wake-ups on absolute deadlines (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC),
/// so that the period does not drift with the time the body takes. A body that runs past the
/// next deadline is an overrun: the missed deadlines are skipped, not caught up. No allocation.
class PeriodicTimer {
 public:
  /// Throws std::invalid_argument unless period_ns > 0.
  explicit PeriodicTimer(std::int64_t period_ns);

  /// First deadline one period from now.
  void start() noexcept;
  /// Sleeps until the next deadline (returns at once when it has passed).
  Wakeup wait() noexcept;
  /// After the body: moves to the next deadline; the number of deadlines missed (0 on time).
  std::int64_t finish() noexcept;

  std::int64_t period_ns() const noexcept { return period_; }

 private:
  std::int64_t period_;
  std::int64_t next_ = 0;
};

}  // namespace fivebar::execution
