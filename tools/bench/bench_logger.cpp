// Suite "logger": the run log's ingest rate (recorder::Batch + LogWriter, 100-row commits as at
// 1 kHz with the default 100 ms window), in MCAP and in SQLite, against a plain SQLite insert loop
// of the same rows into the same schema with the same pragmas, measured in turns in one run; and
// replay (from either format) through DDS
// (SerializedWriter, a matched reader in the process, domain 228, loopback via CYCLONEDDS_URI):
// lateness against the recorded schedule at 1x, and the speed-up at maximum rate.
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/recorder/replay.hpp"
#include "fivebar/topics.h"

namespace {

namespace contract = fivebar::contract;

namespace dds = fivebar::dds;
namespace recorder = fivebar::recorder;
using Clock = std::chrono::steady_clock;

constexpr dds_domainid_t kBenchDomain = 228;
constexpr std::size_t kRowsPerCommit = 100;  // 100 ms of 1 kHz joint states
constexpr std::int64_t kPeriodNs = 1'000'000;

/// A scratch directory, removed on destruction.
struct ScratchDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("fivebar_bench_logger_" + std::to_string(::getpid()));
  ScratchDir() { std::filesystem::create_directories(path); }
  ~ScratchDir() { std::filesystem::remove_all(path); }
  std::filesystem::path fresh(const std::string& name) {
    const auto file = path / name;
    std::filesystem::remove(file);
    return file;
  }
};

/// n serialized joint states of one robot, as logd receives them at 1 kHz.
std::vector<std::vector<std::byte>> joint_states(std::size_t n) {
  std::vector<std::vector<std::byte>> rows;
  fivebar_JointState state{};
  std::snprintf(state.robot_id, sizeof state.robot_id, "dextar");
  for (std::size_t i = 0; i < n; ++i) {
    state.sequence_number = i + 1;
    state.stamp = static_cast<double>(i) * 1e-3;
    for (int k = 0; k < 2; ++k) {
      state.position[k] = std::sin(state.stamp + k);
      state.velocity[k] = std::cos(state.stamp + k);
      state.effort[k] = 0.1 * static_cast<double>(k);
    }
    rows.push_back(dds::serialize(state));
  }
  return rows;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The recorder's path: rows into a Batch, a LogWriter commit every kRowsPerCommit rows, and the
/// close (MCAP writes its summary then).
double ingest_recorder(const std::filesystem::path& file,
                       const std::vector<std::vector<std::byte>>& rows,
                       recorder::LogFormat format) {
  recorder::LogWriter writer(file, {}, format);
  writer.add_topic(1, {"fivebar/joint_state", "fivebar::JointState", "cdr", ""});
  recorder::Batch batch;
  const auto start = Clock::now();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    batch.add(1, static_cast<std::int64_t>(i) * kPeriodNs, rows[i]);
    if (batch.size() == kRowsPerCommit || i + 1 == rows.size()) {
      writer.commit(batch);
      batch.clear();
    }
  }
  writer.close();
  return seconds_since(start);
}

void check(int code, sqlite3* db) {
  if (code != SQLITE_OK && code != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db));
}

/// The same rows with nothing but SQLite: same schema and pragmas, one prepared insert, a
/// transaction every kRowsPerCommit rows.
double ingest_raw(const std::filesystem::path& file,
                  const std::vector<std::vector<std::byte>>& rows) {
  sqlite3* db = nullptr;
  check(sqlite3_open(file.c_str(), &db), db);
  check(sqlite3_exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;", nullptr, nullptr,
                     nullptr),
        db);
  check(sqlite3_exec(db, std::string(recorder::kSchemaSql).c_str(), nullptr, nullptr, nullptr), db);
  check(
      sqlite3_exec(
          db,
          "INSERT INTO topics VALUES (1, 'fivebar/joint_state', 'fivebar::JointState', 'cdr', '')",
          nullptr, nullptr, nullptr),
      db);
  sqlite3_stmt* insert = nullptr;
  check(
      sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (1, ?1, ?2)",
                         -1, &insert, nullptr),
      db);
  const auto start = Clock::now();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i % kRowsPerCommit == 0) check(sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr), db);
    sqlite3_bind_int64(insert, 1, static_cast<sqlite3_int64>(i) * kPeriodNs);
    sqlite3_bind_blob64(insert, 2, rows[i].data(), rows[i].size(), SQLITE_STATIC);
    check(sqlite3_step(insert), db);
    sqlite3_reset(insert);
    if ((i + 1) % kRowsPerCommit == 0 || i + 1 == rows.size()) {
      check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db);
    }
  }
  const double elapsed = seconds_since(start);
  sqlite3_finalize(insert);
  sqlite3_close(db);
  return elapsed;
}

void ingest_vs_raw(benchmark::State& state) {
  const auto rows = joint_states(static_cast<std::size_t>(state.range(0)));
  ScratchDir dir;
  double recorder_time = 0.0;
  double mcap_time = 0.0;
  double raw_time = 0.0;
  int turn = 0;
  for (auto _ : state) {
    // Rotate the order so that none always runs on a warm page cache.
    double t = 0.0;
    for (int k = 0; k < 3; ++k) {
      switch ((turn + k) % 3) {
        case 0:
          raw_time += ingest_raw(dir.fresh("raw.db3"), rows);
          break;
        case 1:
          t = ingest_recorder(dir.fresh("recorder.db3"), rows, recorder::LogFormat::Sqlite);
          recorder_time += t;
          break;
        default:
          mcap_time += ingest_recorder(dir.fresh("recorder.mcap"), rows, recorder::LogFormat::Mcap);
      }
    }
    ++turn;
    state.SetIterationTime(t);
  }
  const double n = static_cast<double>(rows.size() * state.iterations());
  state.counters["recorder_rows_per_s"] = n / recorder_time;
  state.counters["mcap_rows_per_s"] = n / mcap_time;
  state.counters["raw_rows_per_s"] = n / raw_time;
  state.counters["ratio_to_raw"] = raw_time / recorder_time;
  state.counters["mcap_to_sqlite"] = recorder_time / mcap_time;
  state.counters["mcap_bytes_per_row"] =
      static_cast<double>(std::filesystem::file_size(dir.path / "recorder.mcap")) /
      static_cast<double>(rows.size());
  state.counters["sqlite_bytes_per_row"] =
      static_cast<double>(std::filesystem::file_size(dir.path / "recorder.db3")) /
      static_cast<double>(rows.size());
}
BENCHMARK(ingest_vs_raw)
    ->Name("logger/ingest_vs_raw")
    ->Arg(20'000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

/// A log of `seconds` of 1 kHz joint states and 10 Hz execution status, in a scratch file.
std::filesystem::path make_log(ScratchDir& dir, double seconds,
                               recorder::LogFormat format = recorder::LogFormat::Sqlite) {
  const auto file =
      dir.fresh(std::string("replay") + std::string(recorder::file_extension(format)));
  const auto n = static_cast<std::size_t>(seconds * 1000);
  const auto states = joint_states(n);
  recorder::LogWriter writer(file, {}, format);
  writer.add_topic(1, {fivebar_topic_names_JOINT_STATE, "fivebar::JointState", "cdr", ""});
  writer.add_topic(2,
                   {fivebar_topic_names_EXECUTION_STATUS, "fivebar::ExecutionStatus", "cdr", ""});
  fivebar_ExecutionStatus status{};
  std::snprintf(status.robot_id, sizeof status.robot_id, "dextar");
  const auto status_bytes = dds::serialize(status);
  recorder::Batch batch;
  const std::int64_t start = recorder::wall_clock_ns();
  for (std::size_t i = 0; i < n; ++i) {
    batch.add(1, start + static_cast<std::int64_t>(i) * kPeriodNs, states[i]);
    if (i % 100 == 0) batch.add(2, start + static_cast<std::int64_t>(i) * kPeriodNs, status_bytes);
  }
  writer.commit(batch);
  writer.close();
  return file;
}

/// Replays a log through DDS writers with a reader of each topic taking in the background.
recorder::ReplayReport replay_through_dds(const std::filesystem::path& file, double rate) {
  const recorder::LogReader log(file);
  dds::Participant participant(kBenchDomain);
  const dds::Publisher publisher(participant, {"replay"});
  const dds::Subscriber subscriber(participant, {"replay"});
  dds::UntypedTopic joint_topic(participant,
                                *contract::find_topic(fivebar_topic_names_JOINT_STATE));
  dds::UntypedTopic status_topic(participant,
                                 *contract::find_topic(fivebar_topic_names_EXECUTION_STATUS));
  dds::SerializedWriter joints(publisher, joint_topic, dds::writer_qos(dds::Profile::State));
  dds::SerializedWriter statuses(publisher, status_topic, dds::writer_qos(dds::Profile::State));
  dds::SerializedReader joint_reader(subscriber, joint_topic,
                                     dds::reader_qos(dds::Profile::State).keep_all());
  dds::SerializedReader status_reader(subscriber, status_topic,
                                      dds::reader_qos(dds::Profile::State).keep_all());
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while ((joints.matched() == 0 || statuses.matched() == 0) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::atomic<bool> stop{false};
  std::uint64_t received = 0;
  std::thread taker([&] {
    auto count = [&](dds::SerializedView, const dds_sample_info_t&) { ++received; };
    while (!stop) {
      joint_reader.take(count);
      status_reader.take(count);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  recorder::ReplayOptions options;
  options.rate = rate;
  const std::atomic<bool> never{false};
  const auto report = recorder::replay(
      log, options,
      [&](const recorder::MessageView& message) {
        return (message.topic_id == 1 ? joints : statuses).write(message.data) == dds::Retcode::Ok;
      },
      never);
  stop = true;
  taker.join();
  benchmark::DoNotOptimize(received);
  return report;
}

void replay_1x(benchmark::State& state) {
  ScratchDir dir;
  const auto file = make_log(dir, 2.0);
  recorder::ReplayReport report;
  for (auto _ : state) {
    report = replay_through_dds(file, 1.0);
    state.SetIterationTime(report.wall_time);
  }
  state.counters["lateness_p50_us"] = report.lateness.quantile(0.5) * 1e6;
  state.counters["lateness_p99_us"] = report.lateness.quantile(0.99) * 1e6;
  state.counters["lateness_max_us"] = report.lateness.max() * 1e6;
  state.counters["messages"] = static_cast<double>(report.published);
}
BENCHMARK(replay_1x)
    ->Name("logger/replay_1x")
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

/// Argument 0: from an SQLite log, 1: from an MCAP log.
void replay_max(benchmark::State& state) {
  ScratchDir dir;
  const auto file = make_log(
      dir, 20.0, state.range(0) == 1 ? recorder::LogFormat::Mcap : recorder::LogFormat::Sqlite);
  recorder::ReplayReport report;
  for (auto _ : state) {
    report = replay_through_dds(file, std::numeric_limits<double>::infinity());
    state.SetIterationTime(report.wall_time);
  }
  state.counters["speed_x_real_time"] = report.speed();
  state.counters["messages_per_s"] = static_cast<double>(report.published) / report.wall_time;
}
BENCHMARK(replay_max)
    ->Name("logger/replay_max")
    ->ArgName("mcap")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
