#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fivebar/execution/realtime.hpp"

namespace fivebar::execution {

/// Distribution of a duration over the last `window` samples: a histogram (1 us bins below 1 ms,
/// 10 us bins up to 10 ms, one bin beyond) fed and emptied through a ring of the samples.
/// Allocates only in the constructor.
class DurationWindow {
 public:
  /// Throws std::invalid_argument unless window >= 1.
  explicit DurationWindow(std::size_t window);

  /// Adds a sample [s] (negative counts as 0), dropping the oldest once the window is full.
  void add(double seconds) noexcept;
  /// The p-quantile (p in [0, 1]) of the window [s]: the upper edge of its bin; in the bin beyond
  /// 10 ms, the largest sample that bin ever held. 0 when empty.
  double quantile(double p) const noexcept;
  std::size_t count() const noexcept { return count_; }

 private:
  std::vector<std::uint32_t> bins_;
  std::vector<std::uint16_t> ring_;  ///< bin of each sample of the window
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double overflow_max_ = 0.0;
};

/// Timing of a periodic loop (the wire LoopTiming, plus medians and compute statistics).
struct LoopTiming {
  double period = 0.0;         ///< nominal [s]
  double lateness_last = 0.0;  ///< wake-up minus deadline, last cycle [s]
  double lateness_mean = 0.0;  ///< since the start [s]
  double lateness_p50 = 0.0;   ///< over the window [s]
  double lateness_p99 = 0.0;   ///< over the window [s]
  double lateness_max = 0.0;   ///< since the start [s]
  double compute_last = 0.0;   ///< cycle body, last cycle [s]
  double compute_p50 = 0.0;    ///< over the window [s]
  double compute_max = 0.0;    ///< since the start [s]
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;  ///< cycles whose body ran past the next deadline
};

/// Running statistics of a periodic loop: counters since the start, quantiles over a window of
/// recent cycles, refreshed on demand (a scan of the histograms: a few microseconds). No
/// allocation after construction.
class LoopStatistics {
 public:
  /// period [s] > 0; window in cycles >= 1. Throws std::invalid_argument otherwise.
  LoopStatistics(double period, std::size_t window);

  /// One cycle: its wake-up, the time its body took [ns] and the deadlines it missed.
  void add(const Wakeup& wakeup, std::int64_t compute_ns, std::int64_t missed) noexcept;
  /// Recomputes the window quantiles of timing().
  void refresh_quantiles() noexcept;
  /// Counters as of the last add(); quantiles as of the last refresh_quantiles().
  const LoopTiming& timing() const noexcept { return timing_; }

 private:
  LoopTiming timing_;
  DurationWindow lateness_;
  DurationWindow compute_;
  double lateness_sum_ = 0.0;
};

}  // namespace fivebar::execution
