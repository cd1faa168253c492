// The log file: writer, reader, the sqlite3 tool's view of it, crashes and bad files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <random>

#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/recorder/sequence_gaps.hpp"
#include "recorder_support.hpp"

namespace fivebar::recorder {
namespace {

using test::payload;
using test::ScratchDir;
using test::sqlite3_query;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // ns since the epoch
constexpr std::int64_t kMs = 1'000'000;

/// A file with two topics: 300 messages of topic 1 every ms and 30 of topic 2 every 10 ms, in
/// commits of 50 rows, closed.
void write_two_topics(const std::filesystem::path& file) {
  LogWriter writer(file, {{"run_id", "test-run"}});
  writer.add_topic(1,
                   {"fivebar/joint_state", "fivebar::JointState", "cdr", "reliability: reliable"});
  writer.add_topic(2, {"fivebar/execution_status", "fivebar::ExecutionStatus", "cdr", ""});
  Batch batch;
  for (std::uint64_t i = 0; i < 300; ++i) {
    batch.add(1, kT0 + static_cast<std::int64_t>(i) * kMs, payload(1, i));
    if (i % 10 == 5) batch.add(2, kT0 + static_cast<std::int64_t>(i) * kMs, payload(2, i / 10));
    if (batch.size() >= 50) {
      writer.commit(batch, {{std::string(keys::kLostSamples), "3"}});
      batch.clear();
    }
  }
  writer.commit(batch, {{std::string(keys::kRobots), "dextar"}});
  EXPECT_EQ(writer.messages(), 330u);
  writer.close();
}

TEST(LogFile, ReaderSeesWhatTheWriterCommitted) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  LogReader log(file);
  ASSERT_EQ(log.topics().size(), 2u);
  const TopicRecord* joints = log.find_topic("fivebar/joint_state");
  ASSERT_NE(joints, nullptr);
  EXPECT_EQ(joints->id, 1);
  EXPECT_EQ(joints->info.type, "fivebar::JointState");
  EXPECT_EQ(joints->info.serialization_format, "cdr");
  EXPECT_EQ(joints->info.offered_qos, "reliability: reliable");
  EXPECT_EQ(joints->count, 300u);
  EXPECT_NEAR(joints->rate(), 1000.0, 1e-9);
  EXPECT_EQ(log.find_topic("fivebar/execution_status")->count, 30u);
  EXPECT_EQ(log.message_count(), 330u);
  EXPECT_EQ(log.first_ns(), kT0);
  EXPECT_EQ(log.last_ns(), kT0 + 299 * kMs);
  EXPECT_NEAR(log.duration(), 0.299, 1e-12);
  EXPECT_EQ(log.lost_samples(), 3u);
  EXPECT_EQ(log.metadata_value(keys::kRobots), "dextar");
  EXPECT_EQ(log.metadata_value(keys::kRunId), "test-run");
  EXPECT_EQ(log.metadata_value(keys::kFormat), kFormat);
  EXPECT_FALSE(log.metadata_value(keys::kEndTime).empty());

  // Every message, in time order, with its bytes as given.
  auto cursor = log.messages();
  MessageView message;
  std::uint64_t seen[3] = {0, 0, 0};
  std::int64_t last = 0;
  while (cursor.next(message)) {
    ASSERT_GE(message.timestamp_ns, last);
    last = message.timestamp_ns;
    const auto expected = payload(message.topic_id, seen[message.topic_id]++);
    ASSERT_TRUE(
        std::equal(message.data.begin(), message.data.end(), expected.begin(), expected.end()));
  }
  EXPECT_EQ(seen[1], 300u);
  EXPECT_EQ(seen[2], 30u);

  // A topic filter and a start time; rewind starts again.
  const std::int64_t status_only[] = {2};
  auto later = log.messages(status_only, kT0 + 100 * kMs);
  std::uint64_t n = 0;
  while (later.next(message)) {
    EXPECT_EQ(message.topic_id, 2);
    EXPECT_GE(message.timestamp_ns, kT0 + 100 * kMs);
    ++n;
  }
  EXPECT_EQ(n, 20u);
  later.rewind();
  ASSERT_TRUE(later.next(message));
  EXPECT_EQ(message.timestamp_ns, kT0 + 105 * kMs);
}

TEST(LogFile, Sqlite3AloneReadsIt) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  EXPECT_EQ(sqlite3_query(file, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(sqlite3_query(file, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(sqlite3_query(
                file,
                "SELECT name, type, serialization_format, COUNT(*) FROM messages JOIN topics ON "
                "topics.id = topic_id GROUP BY name ORDER BY name"),
            "fivebar/execution_status|fivebar::ExecutionStatus|cdr|30\nfivebar/"
            "joint_state|fivebar::JointState|cdr|300");
  EXPECT_EQ(
      sqlite3_query(file,
                    "SELECT hex(data) FROM messages WHERE topic_id = 1 ORDER BY timestamp LIMIT 1"),
      [] {
        std::string hex;
        for (std::byte b : payload(1, 0)) {
          char two[3];
          std::snprintf(two, sizeof two, "%02X", std::to_integer<unsigned>(b));
          hex += two;
        }
        return hex;
      }());
  EXPECT_EQ(sqlite3_query(file, "SELECT value FROM metadata WHERE key = 'format'"), "fivebar-log");
  // Closed cleanly: no WAL left beside it, one self-contained file.
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-wal"));
}

TEST(LogFile, WriterNeverOverwrites) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  const auto size = std::filesystem::file_size(file);
  try {
    LogWriter again(file, {});
    FAIL() << "opened an existing file";
  } catch (const RecorderError& error) {
    EXPECT_NE(std::string(error.what()).find("exists"), std::string::npos) << error.what();
  }
  EXPECT_EQ(std::filesystem::file_size(file), size);
  EXPECT_EQ(LogReader(file).message_count(), 330u);
  std::ofstream(dir / "other.db3-wal") << "x";
  EXPECT_THROW(LogWriter(dir / "other.db3", {}), RecorderError);
  EXPECT_FALSE(std::filesystem::exists(dir / "other.db3"));
  EXPECT_THROW(LogWriter(dir / "no_such_dir" / "x.db3", {}), RecorderError);
}

TEST(LogFile, WriterRejectsBadTopics) {
  ScratchDir dir;
  LogWriter writer(dir / "x.db3", {});
  EXPECT_THROW(writer.add_topic(1, {"", "fivebar::JointState", "cdr", ""}), RecorderError);
  EXPECT_THROW(writer.add_topic(1, {"fivebar/joint_state", "", "cdr", ""}), RecorderError);
  writer.add_topic(1, {"fivebar/joint_state", "fivebar::JointState", "cdr", ""});
  EXPECT_THROW(writer.add_topic(1, {"fivebar/other", "fivebar::JointState", "cdr", ""}),
               RecorderError);
  EXPECT_THROW(writer.add_topic(2, {"fivebar/joint_state", "fivebar::JointState", "cdr", ""}),
               RecorderError);
  writer.close();
  EXPECT_EQ(LogReader(dir / "x.db3").topics().size(), 1u);
}

TEST(LogFile, KilledWriterLeavesAValidFileWithEveryCommittedBatch) {
  ScratchDir dir;
  const auto file = dir / "crash.db3";
  constexpr int kCommitted = 20;
  constexpr std::uint64_t kRows = 100;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // No gtest macros here: the child only writes and dies.
    LogWriter writer(file, {});
    writer.add_topic(1, {"fivebar/joint_state", "fivebar::JointState", "cdr", ""});
    Batch batch;
    std::uint64_t i = 0;
    for (int commit = 0; commit < kCommitted; ++commit) {
      for (std::uint64_t k = 0; k < kRows; ++k, ++i)
        batch.add(1, kT0 + static_cast<std::int64_t>(i) * kMs, payload(1, i));
      writer.commit(batch);
      batch.clear();
    }
    // Rows added but never committed, then death in the middle of nowhere.
    for (std::uint64_t k = 0; k < kRows; ++k, ++i)
      batch.add(1, kT0 + static_cast<std::int64_t>(i) * kMs, payload(1, i));
    ::kill(::getpid(), SIGKILL);
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  EXPECT_TRUE(std::filesystem::exists(file.string() + "-wal"));  // the commits live in the WAL
  EXPECT_EQ(sqlite3_query(file, "PRAGMA integrity_check"), "ok");
  LogReader log(file);
  EXPECT_EQ(log.message_count(), kCommitted * kRows);
  auto cursor = log.messages();
  MessageView message;
  std::uint64_t i = 0;
  while (cursor.next(message)) {
    const auto expected = payload(1, i++);
    ASSERT_TRUE(
        std::equal(message.data.begin(), message.data.end(), expected.begin(), expected.end()))
        << i;
  }
  EXPECT_EQ(i, kCommitted * kRows);
}

/// Expects LogReader to refuse the file with a message naming it and containing `words`.
void expect_refused(const std::filesystem::path& file, const std::string& words) {
  try {
    LogReader log(file);
    FAIL() << file << " was accepted";
  } catch (const RecorderError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
  }
}

TEST(LogFile, ReaderRefusesBadFilesClearly) {
  ScratchDir dir;
  expect_refused(dir / "missing.db3", "no such file");
  expect_refused(dir.path(), "not a regular file");
  std::ofstream(dir / "empty.db3").close();
  expect_refused(dir / "empty.db3", "empty file");
  std::ofstream(dir / "text.db3")
      << "this is not a database, just text that is long enough to fill a header. "
         "this is not a database, just text that is long enough to fill a header.\n";
  expect_refused(dir / "text.db3", "not an SQLite database");

  // A valid log cut in half, and cut inside a page.
  write_two_topics(dir / "whole.db3");
  const auto size = std::filesystem::file_size(dir / "whole.db3");
  ASSERT_GT(size, 8192u);
  std::filesystem::copy_file(dir / "whole.db3", dir / "half.db3");
  std::filesystem::resize_file(dir / "half.db3", size / 2 / 4096 * 4096);
  expect_refused(dir / "half.db3", "truncated");
  std::filesystem::copy_file(dir / "whole.db3", dir / "ragged.db3");
  std::filesystem::resize_file(dir / "ragged.db3", size - 100);
  expect_refused(dir / "ragged.db3", "truncated");

  // SQLite files of other schemas.
  test::sqlite3_query(dir / "other.db3",
                      "CREATE TABLE messages (id INTEGER PRIMARY KEY, data BLOB)");
  expect_refused(dir / "other.db3", "no table 'metadata'");
  test::sqlite3_query(dir / "format.db3",
                      "CREATE TABLE metadata (key TEXT, value TEXT); "
                      "INSERT INTO metadata VALUES ('format', 'rosbag2')");
  expect_refused(dir / "format.db3", "metadata format is 'rosbag2'");
  std::filesystem::copy_file(dir / "whole.db3", dir / "version.db3");
  test::sqlite3_query(dir / "version.db3",
                      "UPDATE metadata SET value = '99' WHERE key = 'schema_version'");
  expect_refused(dir / "version.db3", "schema version 99");
  std::filesystem::copy_file(dir / "whole.db3", dir / "columns.db3");
  test::sqlite3_query(dir / "columns.db3", "ALTER TABLE topics DROP COLUMN offered_qos_profiles");
  expect_refused(dir / "columns.db3", "has no column 'offered_qos_profiles'");
  std::filesystem::copy_file(dir / "whole.db3", dir / "orphans.db3");
  test::sqlite3_query(dir / "orphans.db3", "DELETE FROM topics WHERE id = 2");
  expect_refused(dir / "orphans.db3", "topic id 2");
}

TEST(GapCounter, CountsMissingNumbersPerStream) {
  GapCounter gaps;
  EXPECT_EQ(gaps.observe("a", 10), 0u);  // first of a stream
  EXPECT_EQ(gaps.observe("a", 11), 0u);
  EXPECT_EQ(gaps.observe("a", 15), 3u);
  EXPECT_EQ(gaps.observe("a", 15), 0u);  // repeat
  EXPECT_EQ(gaps.observe("b", 1), 0u);
  EXPECT_EQ(gaps.observe("b", 3), 1u);
  EXPECT_EQ(gaps.observe("a", 2), 0u);  // restarted source
  EXPECT_EQ(gaps.observe("a", 4), 1u);
  EXPECT_EQ(gaps.lost(), 5u);
  // Against a brute-force count over a random stream with holes.
  std::mt19937_64 random(8);
  GapCounter counted;
  std::uint64_t expected = 0;
  std::uint64_t sequence = 1;
  counted.observe("r", sequence);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t skip = random() % 10 == 0 ? random() % 5 : 0;
    expected += skip;
    sequence += skip + 1;
    counted.observe("r", sequence);
  }
  EXPECT_EQ(counted.lost(), expected);
}

}  // namespace
}  // namespace fivebar::recorder
