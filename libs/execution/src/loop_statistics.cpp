#include "fivebar/execution/loop_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fivebar::execution {
namespace {

constexpr std::size_t kFineBins = 1000;   ///< 1 us each, below 1 ms
constexpr std::size_t kCoarseBins = 900;  ///< 10 us each, 1 ms to 10 ms
constexpr std::size_t kOverflow = kFineBins + kCoarseBins;
constexpr double kMicro = 1e-6;

std::uint16_t bin_of(double seconds) noexcept {
  const double us = std::max(seconds, 0.0) / kMicro;
  if (us < static_cast<double>(kFineBins)) return static_cast<std::uint16_t>(us);
  const double coarse = (us - static_cast<double>(kFineBins)) / 10.0;
  if (coarse < static_cast<double>(kCoarseBins)) {
    return static_cast<std::uint16_t>(kFineBins + static_cast<std::size_t>(coarse));
  }
  return static_cast<std::uint16_t>(kOverflow);
}

/// Upper edge of a bin below the overflow [s].
double upper_edge(std::size_t bin) noexcept {
  if (bin < kFineBins) return static_cast<double>(bin + 1) * kMicro;
  return (static_cast<double>(kFineBins) + static_cast<double>(bin - kFineBins + 1) * 10.0) *
         kMicro;
}

}  // namespace

DurationWindow::DurationWindow(std::size_t window) : bins_(kOverflow + 1, 0), ring_(window, 0) {
  if (window == 0) throw std::invalid_argument("a duration window needs at least one sample");
}

void DurationWindow::add(double seconds) noexcept {
  const std::uint16_t bin = bin_of(seconds);
  if (bin == kOverflow) overflow_max_ = std::max(overflow_max_, seconds);
  if (count_ == ring_.size()) {
    --bins_[ring_[next_]];
  } else {
    ++count_;
  }
  ring_[next_] = bin;
  ++bins_[bin];
  next_ = (next_ + 1) % ring_.size();
}

double DurationWindow::quantile(double p) const noexcept {
  if (count_ == 0) return 0.0;
  const double rank = std::clamp(p, 0.0, 1.0) * static_cast<double>(count_);
  const auto needed = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(rank)));
  std::size_t seen = 0;
  for (std::size_t bin = 0; bin < kOverflow; ++bin) {
    seen += bins_[bin];
    if (seen >= needed) return upper_edge(bin);
  }
  return overflow_max_;
}

LoopStatistics::LoopStatistics(double period, std::size_t window)
    : lateness_(window), compute_(window) {
  if (!(std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("loop statistics: the period must be positive");
  }
  timing_.period = period;
}

void LoopStatistics::add(const Wakeup& wakeup, std::int64_t compute_ns,
                         std::int64_t missed) noexcept {
  const double lateness = static_cast<double>(wakeup.lateness()) * 1e-9;
  const double compute = static_cast<double>(compute_ns) * 1e-9;
  lateness_.add(lateness);
  compute_.add(compute);
  lateness_sum_ += lateness;
  ++timing_.cycles;
  if (missed > 0) ++timing_.overruns;
  timing_.lateness_last = lateness;
  timing_.lateness_mean = lateness_sum_ / static_cast<double>(timing_.cycles);
  timing_.lateness_max = std::max(timing_.lateness_max, lateness);
  timing_.compute_last = compute;
  timing_.compute_max = std::max(timing_.compute_max, compute);
}

void LoopStatistics::refresh_quantiles() noexcept {
  timing_.lateness_p50 = lateness_.quantile(0.5);
  timing_.lateness_p99 = lateness_.quantile(0.99);
  timing_.compute_p50 = compute_.quantile(0.5);
}

}  // namespace fivebar::execution
