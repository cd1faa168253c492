// The loop's building blocks: the wait-free ring, the duration window against a sorted copy, the
// loop statistics, and the timer's skipping of missed deadlines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "fivebar/execution/loop_statistics.hpp"
#include "fivebar/execution/realtime.hpp"
#include "fivebar/execution/spsc_ring.hpp"

namespace {

using namespace fivebar::execution;

TEST(SpscRing, KeepsOrderAndRefusesWhenFullOrEmpty) {
  SpscRing<int> ring(4);
  int out = 0;
  EXPECT_FALSE(ring.try_pop(out));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.try_pop(out));
  EXPECT_THROW(SpscRing<int>(6), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1), std::invalid_argument);
}

TEST(SpscRing, TwoThreadsPassEveryValueInOrder) {
  SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t kCount = 200'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (ring.try_push(i)) ++i;
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t value = 0;
  while (expected < kCount) {
    if (!ring.try_pop(value)) continue;
    ASSERT_EQ(value, expected);
    ++expected;
  }
  producer.join();
  EXPECT_EQ(ring.size(), 0u);
}

/// The p-quantile of samples as DurationWindow defines it: the ceil(p n)-th smallest.
double sorted_quantile(std::vector<double> samples, double p) {
  std::sort(samples.begin(), samples.end());
  const auto rank = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(samples.size()))));
  return samples[rank - 1];
}

TEST(DurationWindow, QuantilesMatchASortedCopyWithinABin) {
  std::mt19937_64 random(3);
  std::lognormal_distribution<double> lateness(std::log(30e-6), 0.8);  // tens of us, a long tail
  DurationWindow window(5000);
  std::vector<double> samples;
  for (int i = 0; i < 5000; ++i) {
    samples.push_back(std::min(lateness(random), 9e-3));
    window.add(samples.back());
  }
  for (const double p : {0.01, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const double exact = sorted_quantile(samples, p);
    const double bin = exact < 1e-3 ? 1e-6 : 10e-6;
    EXPECT_GE(window.quantile(p), exact) << p;
    EXPECT_LE(window.quantile(p), exact + bin + 1e-12) << p;
  }
}

TEST(DurationWindow, ForgetsSamplesOlderThanTheWindow) {
  DurationWindow window(100);
  for (int i = 0; i < 100; ++i) window.add(5e-3);
  EXPECT_NEAR(window.quantile(0.5), 5.01e-3, 1e-9);
  for (int i = 0; i < 100; ++i) window.add(2e-6);
  EXPECT_EQ(window.count(), 100u);
  EXPECT_NEAR(window.quantile(1.0), 3e-6, 1e-12);
  // Beyond the histogram, the largest such sample.
  window.add(0.25);
  EXPECT_EQ(window.quantile(1.0), 0.25);
  EXPECT_EQ(DurationWindow(1).quantile(0.5), 0.0);
  EXPECT_THROW(DurationWindow(0), std::invalid_argument);
}

TEST(LoopStatistics, CountsCyclesOverrunsMeanAndMaximum) {
  LoopStatistics statistics(1e-3, 10);
  const std::int64_t lateness_ns[] = {10'000, 30'000, 20'000};
  const std::int64_t compute_ns[] = {5'000, 7'000, 2'000'000};
  for (int i = 0; i < 3; ++i) {
    statistics.add({1'000'000 * i, 1'000'000 * i + lateness_ns[i]}, compute_ns[i], i == 2 ? 1 : 0);
  }
  statistics.refresh_quantiles();
  const LoopTiming& t = statistics.timing();
  EXPECT_EQ(t.cycles, 3u);
  EXPECT_EQ(t.overruns, 1u);
  EXPECT_NEAR(t.lateness_mean, 20e-6, 1e-12);
  EXPECT_NEAR(t.lateness_max, 30e-6, 1e-12);
  EXPECT_NEAR(t.lateness_last, 20e-6, 1e-12);
  EXPECT_NEAR(t.lateness_p50, 21e-6, 1e-12);  // upper edge of the 20 us bin
  EXPECT_NEAR(t.compute_max, 2e-3, 1e-12);
  EXPECT_EQ(t.period, 1e-3);
  EXPECT_THROW(LoopStatistics(0.0, 10), std::invalid_argument);
}

TEST(PeriodicTimer, SkipsTheDeadlinesABodyMissed) {
  constexpr std::int64_t kPeriod = 2'000'000;  // 2 ms
  PeriodicTimer timer(kPeriod);
  timer.start();
  const Wakeup first = timer.wait();
  EXPECT_GE(first.woke, first.deadline);
  std::this_thread::sleep_for(std::chrono::nanoseconds(3 * kPeriod + kPeriod / 2));
  const std::int64_t before = monotonic_ns();
  const std::int64_t missed = timer.finish();
  EXPECT_GE(missed, 3);  // slept past at least three deadlines
  const Wakeup second = timer.wait();
  // The missed deadlines are skipped, not caught up: the next one lies ahead, on the same grid.
  EXPECT_EQ(second.deadline - first.deadline, (missed + 1) * kPeriod);
  EXPECT_GT(second.deadline, before);
  EXPECT_GE(second.woke, second.deadline);
  EXPECT_THROW(PeriodicTimer(0), std::invalid_argument);
}

TEST(Realtime, ReportsWhatWasGrantedAndRefusesBadPriorities) {
  const RealtimeReport plain = enter_realtime({0, false});
  EXPECT_FALSE(plain.fifo);
  EXPECT_FALSE(plain.memory_locked);
  EXPECT_EQ(plain.describe(), "plain scheduling (SCHED_OTHER), memory not locked");
  EXPECT_THROW(enter_realtime({100, false}), std::invalid_argument);
  EXPECT_THROW(enter_realtime({-1, false}), std::invalid_argument);
}

}  // namespace
