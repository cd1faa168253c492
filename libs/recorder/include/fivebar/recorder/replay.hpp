#pragma once

// Replay of a log file's messages with their recorded timing, into any sink (the CLI's sink
// publishes them on DDS).

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "fivebar/recorder/log_reader.hpp"

namespace fivebar::recorder {

struct ReplayOptions {
  double rate = 1.0;          ///< playback speed relative to the recording; infinity: no waiting
  bool loop = false;          ///< start again after the last message, until stopped
  double start_offset = 0.0;  ///< skip this much of the recording's start [s]
  std::vector<std::int64_t> topic_ids;  ///< topics replayed; empty: every topic
  /// The last part of every wait is spent spinning instead of sleeping, for timing precision.
  std::chrono::microseconds spin{200};
  /// Throws RecorderError unless rate > 0 (finite or infinity), start_offset >= 0 and spin >= 0.
  void validate() const;
};

/// Lateness of publications compared with their schedule, in 1 us bins up to 100 ms.
class LatenessHistogram {
 public:
  LatenessHistogram();
  void add(double lateness) noexcept;  ///< [s]; early (negative) counts as 0
  std::uint64_t count() const noexcept { return count_; }
  /// The q-quantile, q in [0, 1] [s]; 0 when empty. Resolution 1 us; beyond 100 ms, the maximum.
  double quantile(double q) const noexcept;
  double max() const noexcept { return max_; }  ///< [s]

 private:
  static constexpr std::size_t kBins = 100'000;
  std::vector<std::uint32_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

struct ReplayReport {
  std::uint64_t published = 0;  ///< messages the sink accepted
  std::uint64_t failed = 0;     ///< messages the sink refused
  std::uint64_t passes = 0;     ///< complete passes over the log
  bool stopped = false;         ///< ended by the stop flag
  double wall_time = 0.0;       ///< from start to end [s]
  double recorded_time = 0.0;   ///< of recording replayed, summed over passes [s]
  LatenessHistogram lateness;   ///< publication time minus schedule (finite rates only)
  /// Recorded time per wall time: 1 at rate 1, as high as the sink allows at infinite rate.
  double speed() const noexcept { return wall_time > 0.0 ? recorded_time / wall_time : 0.0; }
};

/// Hands a message over; returns false when it could not be published.
using ReplaySink = std::function<bool(const MessageView& message)>;

/// Calls sink with each message at its recorded receive time (relative to the first one after the
/// start offset) divided by rate, on the monotonic clock. Returns when the log ends (without
/// loop) or once stop is set (checked between messages and at least every 50 ms of waiting).
/// Throws RecorderError for bad options or a damaged file.
ReplayReport replay(const LogReader& log, const ReplayOptions& options, const ReplaySink& sink,
                    const std::atomic<bool>& stop);

}  // namespace fivebar::recorder
