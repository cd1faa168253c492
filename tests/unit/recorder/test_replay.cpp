// Replay scheduling: order, selection, offsets, loops, stopping, and its lateness statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/recorder/replay.hpp"
#include "recorder_support.hpp"

namespace fivebar::recorder {
namespace {

using test::payload;
using test::ScratchDir;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;
constexpr std::int64_t kMs = 1'000'000;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// 200 ms of topic 1 at 1 kHz and topic 2 at 100 Hz.
std::filesystem::path make_log(const ScratchDir& dir) {
  const auto file = dir / "replay.db3";
  LogWriter writer(file, {});
  writer.add_topic(1, {"a", "A", "cdr", ""});
  writer.add_topic(2, {"b", "B", "cdr", ""});
  Batch batch;
  for (std::uint64_t i = 0; i <= 200; ++i) {
    batch.add(1, kT0 + static_cast<std::int64_t>(i) * kMs, payload(1, i));
    if (i % 10 == 0) batch.add(2, kT0 + static_cast<std::int64_t>(i) * kMs, payload(2, i));
  }
  writer.commit(batch);
  writer.close();
  return file;
}

struct Seen {
  std::vector<std::int64_t> topics;
  std::vector<std::int64_t> times;
};

ReplaySink collect(Seen& seen) {
  return [&seen](const MessageView& m) {
    seen.topics.push_back(m.topic_id);
    seen.times.push_back(m.timestamp_ns);
    return true;
  };
}

TEST(Replay, HandsOverEveryMessageInOrderWithoutEverRunningAhead) {
  ScratchDir dir;
  const LogReader log(make_log(dir));
  Seen seen;
  ReplayOptions options;
  options.rate = 4.0;  // 200 ms of log in 50 ms
  const std::atomic<bool> stop{false};
  const auto report = replay(log, options, collect(seen), stop);
  EXPECT_EQ(report.published, 222u);
  EXPECT_EQ(report.failed, 0u);
  EXPECT_EQ(report.passes, 1u);
  EXPECT_FALSE(report.stopped);
  EXPECT_TRUE(std::is_sorted(seen.times.begin(), seen.times.end()));
  EXPECT_EQ(std::count(seen.topics.begin(), seen.topics.end(), 2), 21);
  // The schedule is a lower bound: the last message cannot go before 200 ms / 4 have passed.
  EXPECT_GE(report.wall_time, 0.050);
  EXPECT_NEAR(report.recorded_time, 0.2, 1e-12);
  EXPECT_EQ(report.lateness.count(), 222u);
}

TEST(Replay, SelectsTopicsStartOffsetAndRunsAtMaximumSpeed) {
  ScratchDir dir;
  const LogReader log(make_log(dir));
  Seen seen;
  ReplayOptions options;
  options.rate = kInfinity;
  options.topic_ids = {2};
  options.start_offset = 0.1;
  const std::atomic<bool> stop{false};
  const auto report = replay(log, options, collect(seen), stop);
  EXPECT_EQ(report.published, 11u);  // 100 ms .. 200 ms at 100 Hz
  EXPECT_EQ(seen.times.front(), kT0 + 100 * kMs);
  EXPECT_TRUE(std::all_of(seen.topics.begin(), seen.topics.end(), [](auto id) { return id == 2; }));
  EXPECT_EQ(report.lateness.count(), 0u);  // nothing is scheduled at infinite rate
  EXPECT_NEAR(report.recorded_time, 0.1, 1e-12);
}

TEST(Replay, LoopsUntilStoppedAndCountsRefusedMessages) {
  ScratchDir dir;
  const LogReader log(make_log(dir));
  ReplayOptions options;
  options.rate = kInfinity;
  options.loop = true;
  std::atomic<bool> stop{false};
  std::uint64_t handed = 0;
  const auto report = replay(
      log, options,
      [&](const MessageView&) {
        if (++handed == 3 * 222 + 5) stop = true;
        return handed % 2 == 0;
      },
      stop);
  EXPECT_TRUE(report.stopped);
  EXPECT_EQ(report.passes, 3u);
  EXPECT_EQ(report.published + report.failed, 3u * 222 + 5);
  EXPECT_EQ(report.failed, (3u * 222 + 5 + 1) / 2);
}

TEST(Replay, StopsWhileWaiting) {
  ScratchDir dir;
  const LogReader log(make_log(dir));
  ReplayOptions options;
  options.rate = 0.001;  // 200 s
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop = true;
  });
  Seen seen;
  const auto report = replay(log, options, collect(seen), stop);
  stopper.join();
  EXPECT_TRUE(report.stopped);
  EXPECT_EQ(report.published, 2u);  // both messages at t = 0
  EXPECT_LT(report.wall_time, 10.0);
}

TEST(Replay, RejectsBadOptions) {
  ScratchDir dir;
  const LogReader log(make_log(dir));
  const std::atomic<bool> stop{false};
  Seen seen;
  for (const double rate : {0.0, -1.0, std::nan("")}) {
    ReplayOptions options;
    options.rate = rate;
    EXPECT_THROW(replay(log, options, collect(seen), stop), RecorderError) << rate;
  }
  ReplayOptions options;
  options.start_offset = -0.5;
  EXPECT_THROW(replay(log, options, collect(seen), stop), RecorderError);
  EXPECT_TRUE(seen.times.empty());
}

TEST(LatenessHistogram, QuantilesMatchASortedSample) {
  std::mt19937_64 random(21);
  std::exponential_distribution<double> lateness(1.0 / 80e-6);  // mean 80 us
  LatenessHistogram histogram;
  std::vector<double> values;
  for (int i = 0; i < 20000; ++i) {
    values.push_back(lateness(random));
    histogram.add(values.back());
  }
  histogram.add(0.5);  // beyond the bins
  values.push_back(0.5);
  std::sort(values.begin(), values.end());
  for (const double q : {0.5, 0.9, 0.99}) {
    const double exact =
        values[static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1];
    EXPECT_NEAR(histogram.quantile(q), exact, 1.01e-6) << q;
  }
  EXPECT_EQ(histogram.max(), 0.5);
  EXPECT_EQ(histogram.quantile(1.0), 0.5);
  EXPECT_EQ(histogram.count(), 20001u);
  EXPECT_EQ(LatenessHistogram().quantile(0.5), 0.0);
}

}  // namespace
}  // namespace fivebar::recorder
