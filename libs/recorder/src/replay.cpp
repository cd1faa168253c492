#include "fivebar/recorder/replay.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace fivebar::recorder {
namespace {

using Clock = std::chrono::steady_clock;

/// Waits until target: sleeps (in slices of at most 50 ms, watching stop) until spin before it,
/// then spins. False when stop was set.
bool wait_until(Clock::time_point target, std::chrono::microseconds spin,
                const std::atomic<bool>& stop) {
  constexpr auto kSlice = std::chrono::milliseconds(50);
  for (Clock::time_point now = Clock::now(); now < target; now = Clock::now()) {
    if (stop.load(std::memory_order_relaxed)) return false;
    if (target - now > spin) std::this_thread::sleep_until(std::min(target - spin, now + kSlice));
  }
  return true;
}

}  // namespace

void ReplayOptions::validate() const {
  if (!(rate > 0.0)) throw RecorderError("replay rate must be > 0 (infinity: as fast as possible)");
  if (!(start_offset >= 0.0) || !std::isfinite(start_offset))
    throw RecorderError("replay start offset must be >= 0 s");
  if (spin.count() < 0) throw RecorderError("replay spin time must be >= 0");
}

LatenessHistogram::LatenessHistogram() : bins_(kBins, 0) {}

void LatenessHistogram::add(double lateness) noexcept {
  const double clamped = std::max(lateness, 0.0);
  const auto bin = static_cast<std::size_t>(clamped * 1e6);
  if (bin < kBins) {
    ++bins_[bin];
  } else {
    ++overflow_;
  }
  max_ = std::max(max_, clamped);
  ++count_;
}

double LatenessHistogram::quantile(double q) const noexcept {
  if (count_ == 0) return 0.0;
  const auto rank =
      static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= std::max<std::uint64_t>(rank, 1))
      return std::min(static_cast<double>(bin + 1) * 1e-6, max_);
  }
  return max_;
}

ReplayReport replay(const LogReader& log, const ReplayOptions& options, const ReplaySink& sink,
                    const std::atomic<bool>& stop) {
  options.validate();
  ReplayReport report;
  const auto offset_ns = static_cast<std::int64_t>(options.start_offset * 1e9);
  const std::int64_t base_ns = log.first_ns() + offset_ns;
  const bool timed = std::isfinite(options.rate);
  const auto started = Clock::now();
  auto schedule = [&](Clock::time_point pass_start, std::int64_t timestamp_ns) {
    const double delay = static_cast<double>(timestamp_ns - base_ns) * 1e-9 / options.rate;
    return pass_start +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay));
  };
  LogReader::Cursor cursor = log.messages(options.topic_ids, base_ns);
  Clock::time_point pass_start = started;
  const double pass_length = std::max(log.duration() - options.start_offset, 0.0);
  MessageView message;
  while (!report.stopped) {
    std::uint64_t in_pass = 0;
    std::int64_t reached_ns = base_ns;  // receive time of the last message handed over in this pass
    while (cursor.next(message)) {
      if (stop.load(std::memory_order_relaxed)) {
        report.stopped = true;
        break;
      }
      if (timed) {
        const Clock::time_point target = schedule(pass_start, message.timestamp_ns);
        if (!wait_until(target, options.spin, stop)) {
          report.stopped = true;
          break;
        }
        report.lateness.add(std::chrono::duration<double>(Clock::now() - target).count());
      }
      ++in_pass;
      reached_ns = message.timestamp_ns;
      if (sink(message)) {
        ++report.published;
      } else {
        ++report.failed;
      }
    }
    if (report.stopped) {
      report.recorded_time += static_cast<double>(reached_ns - base_ns) * 1e-9;
      break;
    }
    ++report.passes;
    report.recorded_time += pass_length;
    if (!options.loop || in_pass == 0) break;
    if (timed) pass_start = schedule(pass_start, log.last_ns());
    cursor.rewind();
  }
  report.wall_time = std::chrono::duration<double>(Clock::now() - started).count();
  return report;
}

}  // namespace fivebar::recorder
