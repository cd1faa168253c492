// The log file: writer, reader, the sqlite3 tool's view of it, crashes and bad files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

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

constexpr std::string_view kJointStateIdl =
    "module fivebar { struct JointState { unsigned long long x; }; };";

/// A file with two topics: 300 messages of topic 1 every ms and 30 of topic 2 every 10 ms, in
/// commits of 50 rows, closed.
void write_two_topics(const std::filesystem::path& file, LogFormat format = LogFormat::Sqlite) {
  LogWriter writer(file, {{"run_id", "test-run"}}, format);
  writer.add_topic(1, {"fivebar/joint_state", "fivebar::JointState", "cdr", "reliability: reliable",
                       std::string(kJointStateIdl)});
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

/// What write_two_topics wrote, read back.
void expect_two_topics(const LogReader& log) {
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

TEST(LogFile, ReaderSeesWhatTheWriterCommitted) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  expect_two_topics(LogReader(file));
}

// Readers (`fivebar log export`, `replay`, `info`) open a closed log read-only: a log left in WAL
// mode got a -wal and a -shm beside it that the reader could not remove.
TEST(LogFile, ReadingAClosedSqliteLogLeavesNoFileBesideIt) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  expect_two_topics(LogReader(file));
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(names, std::vector<std::string>{"run_0.db3"});
}

TEST(McapFile, ReaderSeesWhatTheWriterCommitted) {
  ScratchDir dir;
  const auto file = dir / "run_0.mcap";
  write_two_topics(file, LogFormat::Mcap);
  const LogReader log(file);
  expect_two_topics(log);
  EXPECT_EQ(log.find_topic("fivebar/joint_state")->info.schema, kJointStateIdl);
  EXPECT_EQ(log.find_topic("fivebar/execution_status")->info.schema, "");
  // The QoS is kept in the MCAP metadata record, shown as the topic's, not as metadata.
  for (const auto& [key, value] : log.metadata()) EXPECT_FALSE(key.starts_with("offered_qos/"));
  EXPECT_EQ(repair_log(file).repaired, false);  // closed: whole
}

// A topic given without an IDL text lost its type name: the type lived only in the Schema record,
// and none was written without a text.
TEST(McapFile, ATopicWithoutSchemaTextKeepsItsType) {
  ScratchDir dir;
  write_two_topics(dir / "run.mcap", LogFormat::Mcap);
  const LogReader log(dir / "run.mcap");
  EXPECT_EQ(log.find_topic("fivebar/execution_status")->info.type, "fivebar::ExecutionStatus");
  EXPECT_EQ(log.find_topic("fivebar/joint_state")->info.type, "fivebar::JointState");
}

TEST(McapFile, ReadByItsMagicBytesWhateverItsName) {
  ScratchDir dir;
  write_two_topics(dir / "mcap.db3", LogFormat::Mcap);
  write_two_topics(dir / "sqlite.mcap", LogFormat::Sqlite);
  EXPECT_EQ(LogReader(dir / "mcap.db3").message_count(), 330u);
  EXPECT_EQ(LogReader(dir / "sqlite.mcap").message_count(), 330u);
  std::ifstream mcap(dir / "mcap.db3", std::ios::binary);
  std::string magic(8, '\0');
  mcap.read(magic.data(), 8);
  EXPECT_EQ(magic, std::string("\x89MCAP0\r\n", 8));
}

/// The little-endian integer of n bytes at offset in bytes.
std::uint64_t little_endian(const std::string& bytes, std::size_t offset, std::size_t n) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < n; ++i)
    value |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  return value;
}

std::string file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(McapFile, EndsWithASummaryOfChunkIndexesAndStatistics) {
  ScratchDir dir;
  const auto file = dir / "run.mcap";
  write_two_topics(file, LogFormat::Mcap);
  const std::string bytes = file_bytes(file);
  ASSERT_GT(bytes.size(), 8u + 29u + 8u);
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n", 8));
  const std::size_t footer = bytes.size() - 8 - 29;
  ASSERT_EQ(bytes[footer], '\x02');
  const std::uint64_t summary_start = little_endian(bytes, footer + 9, 8);
  const std::uint64_t summary_offset_start = little_endian(bytes, footer + 17, 8);
  ASSERT_GT(summary_start, 0u);
  ASSERT_GT(summary_offset_start, summary_start);
  // The records of the summary, by opcode: Schema 3, Channel 4, Statistics 11, Metadata Index 13,
  // Chunk Index 8; the Statistics record counts what the file holds.
  std::map<int, int> records;
  for (std::size_t at = summary_start; at < summary_offset_start;) {
    const int op = static_cast<unsigned char>(bytes[at]);
    const std::uint64_t length = little_endian(bytes, at + 1, 8);
    ++records[op];
    if (op == 0x0b) {
      EXPECT_EQ(little_endian(bytes, at + 9, 8), 330u);  // messages
      EXPECT_EQ(little_endian(bytes, at + 17, 2), 2u);   // schemas: one per type
      EXPECT_EQ(little_endian(bytes, at + 19, 4), 2u);   // channels
      EXPECT_EQ(little_endian(bytes, at + 31, 4), 7u);   // chunks: one per commit
      EXPECT_EQ(little_endian(bytes, at + 35, 8), static_cast<std::uint64_t>(kT0));
      EXPECT_EQ(little_endian(bytes, at + 43, 8), static_cast<std::uint64_t>(kT0 + 299 * kMs));
    }
    at += 9 + length;
  }
  EXPECT_EQ(records, (std::map<int, int>{{0x03, 2}, {0x04, 2}, {0x08, 7}, {0x0b, 1}, {0x0d, 4}}));
}

TEST(McapFile, ReaderRefusesAChunkThatFailsItsCrc) {
  ScratchDir dir;
  const auto file = dir / "run.mcap";
  write_two_topics(file, LogFormat::Mcap);
  std::string bytes = file_bytes(file);
  ASSERT_NE(bytes.find("zstd"), std::string::npos);
  bytes[bytes.find("zstd") + 20] ^= 0x5a;  // inside the compressed records of the first chunk
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  try {
    LogReader log(file);
    FAIL() << "accepted";
  } catch (const RecorderError& error) {
    EXPECT_NE(std::string(error.what()).find("damaged MCAP file"), std::string::npos)
        << error.what();
  }
}

TEST(LogFile, Sqlite3AloneReadsIt) {
  ScratchDir dir;
  const auto file = dir / "run_0.db3";
  write_two_topics(file);
  EXPECT_EQ(sqlite3_query(file, "PRAGMA integrity_check"), "ok");
  // WAL while it was written; closed, a rollback-journal database.
  EXPECT_EQ(sqlite3_query(file, "PRAGMA journal_mode"), "delete");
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

constexpr int kCommitted = 20;
constexpr std::uint64_t kRows = 100;

/// A child process writes kCommitted commits of kRows rows, adds more rows and is killed (kill -9)
/// before committing them.
void write_and_die(const std::filesystem::path& file, LogFormat format) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // No gtest macros here: the child only writes and dies.
    LogWriter writer(file, {}, format);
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
}

/// The log holds the first `rows` rows write_and_die wrote, in order, with their bytes.
void expect_rows(const std::filesystem::path& file, std::uint64_t rows) {
  LogReader log(file);
  EXPECT_EQ(log.message_count(), rows);
  auto cursor = log.messages();
  MessageView message;
  std::uint64_t i = 0;
  while (cursor.next(message)) {
    const auto expected = payload(1, i++);
    ASSERT_TRUE(
        std::equal(message.data.begin(), message.data.end(), expected.begin(), expected.end()))
        << i;
  }
  EXPECT_EQ(i, rows);
}

TEST(LogFile, KilledWriterLeavesAValidFileWithEveryCommittedBatch) {
  ScratchDir dir;
  const auto file = dir / "crash.db3";
  write_and_die(file, LogFormat::Sqlite);
  EXPECT_TRUE(std::filesystem::exists(file.string() + "-wal"));  // the commits live in the WAL
  EXPECT_EQ(sqlite3_query(file, "PRAGMA integrity_check"), "ok");
  expect_rows(file, kCommitted * kRows);
  EXPECT_FALSE(repair_log(file).repaired);
}

TEST(McapFile, KilledWriterLeavesEveryCommittedChunkAndRepairWritesTheSummary) {
  ScratchDir dir;
  const auto file = dir / "crash.mcap";
  write_and_die(file, LogFormat::Mcap);
  expect_rows(file, kCommitted * kRows);  // no summary yet: read record by record
  const auto size = std::filesystem::file_size(file);
  const RepairReport repaired = repair_log(file);
  EXPECT_TRUE(repaired.repaired);
  EXPECT_EQ(repaired.messages, kCommitted * kRows);
  EXPECT_EQ(repaired.chunks, static_cast<std::uint64_t>(kCommitted));
  EXPECT_EQ(repaired.cut_bytes, 0u);
  EXPECT_GT(std::filesystem::file_size(file), size);
  expect_rows(file, kCommitted * kRows);
  EXPECT_FALSE(repair_log(file).repaired);  // now whole
  const std::string bytes = file_bytes(file);
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n", 8));
}

TEST(McapFile, AFileCutInsideAChunkKeepsTheChunksBeforeAndRepairs) {
  ScratchDir dir;
  const auto file = dir / "cut.mcap";
  write_and_die(file, LogFormat::Mcap);
  // The last chunk's message index and half of the chunk gone: a writer stopped inside a write.
  std::string bytes = file_bytes(file);
  const std::size_t last_chunk = bytes.rfind("zstd") - 4 - 28 - 9;
  ASSERT_EQ(bytes[last_chunk], '\x06');
  std::filesystem::resize_file(file, last_chunk + 100);
  expect_rows(file, (kCommitted - 1) * kRows);
  const RepairReport repaired = repair_log(file);
  EXPECT_TRUE(repaired.repaired);
  EXPECT_EQ(repaired.cut_bytes, 100u);
  expect_rows(file, (kCommitted - 1) * kRows);
  // Cut just after a chunk, before its message index: repair writes the index.
  write_and_die(dir / "no_index.mcap", LogFormat::Mcap);
  bytes = file_bytes(dir / "no_index.mcap");
  const std::size_t index = bytes.size() - (9 + 2 + 4 + kRows * 16);  // the file's last record
  ASSERT_EQ(bytes[index], '\x07');
  std::filesystem::resize_file(dir / "no_index.mcap", index);
  expect_rows(dir / "no_index.mcap", kCommitted * kRows);
  EXPECT_TRUE(repair_log(dir / "no_index.mcap").repaired);
  expect_rows(dir / "no_index.mcap", kCommitted * kRows);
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

TEST(McapFile, ReaderRefusesBadFilesClearly) {
  ScratchDir dir;
  std::ofstream(dir / "magic_only.mcap", std::ios::binary)
      << std::string("\x89MCAP0\r\n", 8) << std::string(40, 'x');
  expect_refused(dir / "magic_only.mcap", "not a fivebar log");
  write_two_topics(dir / "whole.mcap", LogFormat::Mcap);
  std::string bytes = file_bytes(dir / "whole.mcap");
  bytes[8] = '\x05';  // a Message where the Header must be
  std::ofstream(dir / "no_header.mcap", std::ios::binary) << bytes;
  expect_refused(dir / "no_header.mcap", "no Header record first");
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
