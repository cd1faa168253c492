// fivebar-logd as a process on loopback, fed by the test publisher (1 kHz joint states and 10 Hz
// execution status, the executor's topics and QoS). Domains 210-216 and 80 (MCAP after kill -9).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "logger_fixture.hpp"
#include "sanitizers.hpp"

namespace fivebar::test {
namespace {

using recorder::LogReader;

/// True once fivebar-logd's heartbeat says `state` (looked at every 100 ms for up to 5 s).
bool logd_heartbeat_says(contract::ServiceMonitor& monitor, fivebar_ServiceState state) {
  for (int i = 0; i < 50; ++i) {
    for (const auto& service : monitor.alive()) {
      if (service.service_name == "fivebar-logd" && service.state == state) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(Logd, RecordsOneKilohertzForAMinuteWithoutLoss) {
  LoggerMesh mesh(211);
  auto logd = mesh.logd({"--format", "sqlite"});  // sqlite3 counts below, as a second reader
  auto publisher = mesh.publisher({"--rate", "1000", "--duration", "60", "--status-rate", "10"});
  const auto report = LoggerMesh::report_of(*publisher, 150);
  ASSERT_TRUE(report.value("acked", false)) << report.dump();
  const std::uint64_t published = report["joint_state"];
  EXPECT_EQ(published, 60000u);
  EXPECT_EQ(logd->stop(), 0) << logd->log_text();

  const auto files = mesh.files();
  ASSERT_EQ(files.size(), 1u);
  EXPECT_NE(logd->log_text().find("recording to " + files[0].string()), std::string::npos)
      << logd->log_text();
  const LogReader log(files[0]);
  const auto sequence = joint_sequence(log);
  EXPECT_EQ(sequence.size(), published);
  EXPECT_TRUE(contiguous(sequence));
  EXPECT_EQ(sequence.front(), 1u);
  EXPECT_EQ(log.find_topic(fivebar_topic_names_EXECUTION_STATUS)->count,
            report["execution_status"].get<std::uint64_t>());
  EXPECT_EQ(log.lost_samples(), 0u);
  EXPECT_EQ(sqlite3_count(files[0], fivebar_topic_names_JOINT_STATE), published);
  const auto* joints = log.find_topic(fivebar_topic_names_JOINT_STATE);
  EXPECT_NE(joints->info.offered_qos.find("reliability: reliable"), std::string::npos)
      << joints->info.offered_qos;
  EXPECT_EQ(log.metadata_value(recorder::keys::kRobots), "sim");
}

/// logd in that format is killed (kill -9) while recording: its file keeps every committed sample
/// (an MCAP file also once `fivebar log repair` wrote its summary), a restart starts a new file.
void kill_nine_keeps_every_committed_sample(long domain, const std::string& format) {
  LoggerMesh mesh(domain);
  StatusWatcher status(mesh.participant());
  auto logd = mesh.logd({"--format", format});
  // Long enough to still publish once the restarted logd records.
  auto publisher = mesh.publisher({"--rate", "1000", "--duration", std::to_string(6 * kSlowdown)});
  // Let it commit a good part, then kill it between two status reports.
  ASSERT_TRUE(
      status.wait([](const auto& s) { return s.samples >= 2000; }, std::chrono::seconds(20)));
  const std::uint64_t committed = status.committed(fivebar_topic_names_JOINT_STATE);
  logd->kill();
  const auto first_files = mesh.files();
  ASSERT_EQ(first_files.size(), 1u);
  const auto first = first_files[0];
  EXPECT_EQ(dds::view(status.latest().file_name), first.string());
  EXPECT_EQ(dds::view(status.latest().directory), mesh.logs().string());
  EXPECT_EQ(status.latest().files, 1u);

  if (format == "sqlite") {
    EXPECT_EQ(run_command("sqlite3 '" + first.string() + "' 'PRAGMA integrity_check'").out, "ok\n");
  }
  std::uint64_t kept = 0;
  {
    const LogReader log(first);
    const auto sequence = joint_sequence(log);
    kept = sequence.size();
    EXPECT_GE(kept, committed);
    EXPECT_TRUE(contiguous(sequence));
  }
  const CommandResult repair = run_command(mesh.cli("log repair " + first.string()), 60);
  EXPECT_EQ(repair.exit_code, 0) << repair.err;
  EXPECT_NE(repair.out.find(format == "mcap" ? "repaired" : "whole"), std::string::npos)
      << repair.out;
  EXPECT_EQ(LogReader(first).find_topic(fivebar_topic_names_JOINT_STATE)->count, kept);

  auto restarted = mesh.logd({"--format", format}, "logs", "logd_restarted");
  const auto report = LoggerMesh::report_of(*publisher);
  EXPECT_EQ(restarted->stop(), 0) << restarted->log_text();
  const auto files = mesh.files();
  ASSERT_EQ(files.size(), 2u) << restarted->log_text();
  const auto second = files[0] == first ? files[1] : files[0];
  EXPECT_NE(restarted->log_text().find("recording to " + second.string()), std::string::npos);
  EXPECT_EQ(LogReader(first).find_topic(fivebar_topic_names_JOINT_STATE)->count,
            kept);  // left as it was
  const LogReader next(second);
  const auto sequence = joint_sequence(next);
  ASSERT_FALSE(sequence.empty());
  EXPECT_TRUE(contiguous(sequence));
  EXPECT_GT(sequence.front(), kept);
  EXPECT_EQ(sequence.back(), report["last_sequence"].get<std::uint64_t>());
}

TEST(Logd, KillNineKeepsEveryCommittedSampleAndARestartStartsANewFile) {
  kill_nine_keeps_every_committed_sample(212, "sqlite");
}

TEST(Logd, KillNineKeepsEveryCommittedMcapChunkAndRepairWritesItsSummary) {
  kill_nine_keeps_every_committed_sample(80, "mcap");
}

TEST(Logd, SplitsBySizeAndByDurationWithoutLosingASample) {
  LoggerMesh mesh(213);
  auto by_time = mesh.logd({"--split-duration", "1"}, "by_time", "logd_time");
  auto by_size = mesh.logd({"--split-size", "0.2", "--topics", "joint_state", "--format", "sqlite"},
                           "by_size", "logd_size");
  // zstd packs a 100 ms batch of joint states into a few kB: a smaller limit for as many files.
  auto by_mcap_size =
      mesh.logd({"--split-size", "0.05", "--topics", "joint_state"}, "by_mcap_size", "logd_mcap");
  auto publisher = mesh.publisher(
      {"--rate", "1000", "--duration", "3.5", "--readers", "3", "--status-rate", "0"});
  const auto report = LoggerMesh::report_of(*publisher);
  const std::uint64_t published = report["joint_state"];
  EXPECT_EQ(by_time->stop(), 0);
  EXPECT_EQ(by_size->stop(), 0);
  EXPECT_EQ(by_mcap_size->stop(), 0);
  const std::map<std::string, std::uint64_t> size_limits{{"by_size", 200'000},
                                                         {"by_mcap_size", 50'000}};
  for (const std::string subdir : {"by_time", "by_size", "by_mcap_size"}) {
    SCOPED_TRACE(subdir);
    const auto files = mesh.files(subdir);
    ASSERT_GE(files.size(), 3u);
    std::vector<std::uint64_t> all;
    for (std::size_t i = 0; i < files.size(); ++i) {
      const LogReader log(files[i]);
      EXPECT_EQ(log.metadata_value(recorder::keys::kFileIndex), std::to_string(i));
      const auto part = joint_sequence(log);
      all.insert(all.end(), part.begin(), part.end());
      if (size_limits.contains(subdir) && i + 1 < files.size()) {
        // Past the limit at a commit, so by less than one 100 ms batch of joint states (25 kB
        // uncompressed) and the closing summary; a slower logd commits later, so more.
        const std::uint64_t limit = size_limits.at(subdir);
        EXPECT_GE(std::filesystem::file_size(files[i]), limit);
        EXPECT_LE(std::filesystem::file_size(files[i]), limit + 100'000u * kSlowdown);
        EXPECT_EQ(log.topics().size(), 1u);
      }
    }
    EXPECT_EQ(all.size(), published);
    EXPECT_TRUE(contiguous(all));
  }
}

TEST(Logd, CountsSequenceGapsAsLostInStatusMetadataAndHeartbeat) {
  LoggerMesh mesh(214);
  StatusWatcher status(mesh.participant());
  contract::ServiceMonitor monitor(mesh.participant());
  auto logd = mesh.logd();
  // Cycles 50, 100, ..., 1000 of 1010 left out: 20 gaps, each followed by a sample that shows it.
  auto publisher = mesh.publisher({"--rate", "1000", "--duration", "1.01", "--skip-every", "50"});
  const auto report = LoggerMesh::report_of(*publisher);
  EXPECT_EQ(report["joint_state"].get<std::uint64_t>(), 990u);
  ASSERT_TRUE(status.wait([](const auto& s) { return s.lost == 20 && s.samples >= 990; },
                          std::chrono::seconds(10)))
      << status.latest().lost;
  EXPECT_EQ(status.latest().state, fivebar_LOGGER_RECORDING);
  EXPECT_TRUE(logd_heartbeat_says(monitor, fivebar_SERVICE_DEGRADED));
  EXPECT_EQ(logd->stop(), 0);
  const auto info = run_command(mesh.cli("log info --json " + mesh.files()[0].string()));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto json = nlohmann::json::parse(info.out);
  EXPECT_EQ(json["lost"], 20);
  for (const auto& topic : json["topics"]) {
    if (topic["name"] == fivebar_topic_names_JOINT_STATE) {
      EXPECT_EQ(topic["count"], 990);
      EXPECT_EQ(topic["lost"], 20);
    }
  }
}

TEST(Logd, StartsStopsAndSplitsOnCommand) {
  LoggerMesh mesh(215);
  StatusWatcher status(mesh.participant());
  auto logd = mesh.logd({"--idle", "--instance-id", "logger-a"});
  ASSERT_TRUE(status.wait([](const auto& s) { return s.state == fivebar_LOGGER_IDLE; },
                          std::chrono::seconds(10)));
  EXPECT_TRUE(mesh.files().empty());
  const auto control = [&](const std::string& args) {
    return run_command(mesh.cli("log " + args + mesh.domain_arg()));
  };

  const auto started = control("start --json --file first.db3 --topics joint_state");
  ASSERT_EQ(started.exit_code, 0) << started.out << started.err;
  EXPECT_EQ(nlohmann::json::parse(started.out)["file"], (mesh.logs() / "first.db3").string());
  EXPECT_EQ(control("start").exit_code, 1);  // already recording
  EXPECT_NE(control("start").out.find("already recording"), std::string::npos);
  EXPECT_EQ(control("split --logger someone-else --wait 1").exit_code,
            1);  // no such logger answers
  auto publisher = mesh.publisher({"--rate", "1000", "--duration", "1", "--status-rate", "0"});
  const auto report = LoggerMesh::report_of(*publisher);
  const auto split = control("split --file second.db3 --logger logger-a");
  ASSERT_EQ(split.exit_code, 0) << split.out << split.err;
  EXPECT_EQ(control("split --file second.db3").exit_code, 1);  // exists
  const auto stopped = control("stop --json");
  ASSERT_EQ(stopped.exit_code, 0) << stopped.out << stopped.err;
  EXPECT_EQ(nlohmann::json::parse(stopped.out)["file"], "");
  EXPECT_EQ(control("stop").exit_code, 1);  // not recording
  ASSERT_TRUE(
      status.wait([](const auto& s) { return s.state == fivebar_LOGGER_IDLE && s.files == 2; },
                  std::chrono::seconds(10)));
  EXPECT_EQ(status.latest().samples, report["joint_state"].get<std::uint64_t>());

  const LogReader first(mesh.logs() / "first.db3");
  ASSERT_EQ(first.topics().size(), 1u);
  EXPECT_EQ(first.topics()[0].info.name, fivebar_topic_names_JOINT_STATE);
  EXPECT_EQ(first.topics()[0].count, report["joint_state"].get<std::uint64_t>());
  EXPECT_EQ(LogReader(mesh.logs() / "second.db3").message_count(), 0u);
  EXPECT_EQ(control("start --topics no_such_topic").exit_code, 1);
  EXPECT_EQ(logd->stop(), 0);
}

/// A tmpfs of `size` mounted on dir for the test's lifetime (needs root and CAP_SYS_ADMIN, as in
/// CI).
class SmallDisk {
 public:
  SmallDisk(const std::filesystem::path& dir, const std::string& size) : dir_(dir) {
    const auto mount =
        run_command("mount -t tmpfs -o size=" + size + " fivebar-test '" + dir.string() + "'");
    mounted_ = mount.exit_code == 0;
    error_ = mount.err;
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  ~SmallDisk() {
    if (mounted_) static_cast<void>(run_command("umount '" + dir_.string() + "'"));
  }
  /// Gives the file system a new size (an administrator making room); false when refused.
  bool resize(const std::string& size) {
    return run_command("mount -o remount,size=" + size + " '" + dir_.string() + "'").exit_code == 0;
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  std::string error_;
};

TEST(Logd, AFullDiskIsAFaultThatKeepsEveryCommittedSampleAndRecordsAgainOnceFreed) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  LoggerMesh mesh(210);
  const auto copy = mesh.dir() / "copy.db3";
  {
    SmallDisk disk(mesh.logs("small"), "256k");
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.error();
    StatusWatcher status(mesh.participant());
    contract::ServiceMonitor monitor(mesh.participant());
    auto logd = mesh.logd(
        {"--topics", fivebar_topic_names_JOINT_STATE, "--batch-ms", "50", "--format", "sqlite"},
        "small");  // the SQLite file and its WAL, below
    auto publisher = mesh.publisher({"--rate", "2000", "--duration", "20", "--status-rate", "0"});
    ASSERT_TRUE(status.wait([](const auto& s) { return s.state == fivebar_LOGGER_FAULT; },
                            std::chrono::seconds(30)))
        << "state " << status.latest().state << ", " << status.latest().samples << " samples";
    EXPECT_NE(dds::view(status.latest().message).find("disk full"), std::string::npos)
        << dds::view(status.latest().message);
    EXPECT_TRUE(logd_heartbeat_says(monitor, fivebar_SERVICE_FAULT));
    EXPECT_TRUE(logd->running()) << logd->log_text();  // it reports, it does not die
    publisher->stop();
    EXPECT_NE(logd->log_text().find("disk full"), std::string::npos) << logd->log_text();
    const auto files = mesh.files("small");
    ASSERT_EQ(files.size(), 1u);
    // The disk had no room to copy the write-ahead log back: the run is the file and its -wal.
    std::filesystem::path wal = files[0];
    wal += "-wal";
    ASSERT_TRUE(std::filesystem::exists(wal));
    std::filesystem::copy_file(files[0], copy);  // both read off the small disk, to free it
    std::filesystem::copy_file(wal, copy.string() + "-wal");
    for (const auto& entry : std::filesystem::directory_iterator(mesh.dir() / "small")) {
      std::filesystem::remove(entry.path());
    }
    ASSERT_TRUE(disk.resize("8m"));

    // Room made, a start command records again, without restarting logd.
    const auto started = run_command(
        mesh.cli("log start --json --topics joint_state --file again.db3" + mesh.domain_arg()));
    ASSERT_EQ(started.exit_code, 0) << started.out << started.err;
    auto burst = mesh.publisher({"--rate", "1000", "--duration", "0.2", "--status-rate", "0"});
    EXPECT_EQ(LoggerMesh::report_of(*burst)["joint_state"].get<std::uint64_t>(), 200u);
    ASSERT_TRUE(status.wait(
        [](const auto& s) { return s.state == fivebar_LOGGER_RECORDING && s.samples >= 200; },
        std::chrono::seconds(10)))
        << "state " << status.latest().state << ", " << status.latest().samples << " samples";
    EXPECT_EQ(run_command(mesh.cli("log stop" + mesh.domain_arg())).exit_code, 0);
    EXPECT_EQ(logd->stop(), 0) << logd->log_text();
    const recorder::LogReader again(mesh.dir() / "small" / "again.db3");
    const auto resumed = joint_sequence(again);
    EXPECT_EQ(resumed.size(), 200u);
    EXPECT_TRUE(contiguous(resumed));
  }
  // What was committed before the disk filled is a valid run file, in order; its only holes are
  // samples the file counts as lost (none written after a failed batch).
  const auto info = run_command(mesh.cli("log info --json " + copy.string()));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  std::uint64_t lost = 0;
  const auto report = nlohmann::json::parse(info.out);
  for (const auto& topic : report.at("topics")) {
    if (topic["name"] == fivebar_topic_names_JOINT_STATE) lost = topic["lost"].get<std::uint64_t>();
  }
  const recorder::LogReader log(copy);
  const auto sequence = joint_sequence(log);
  ASSERT_FALSE(sequence.empty());
  EXPECT_EQ(sequence.front(), 1u);
  EXPECT_TRUE(std::is_sorted(sequence.begin(), sequence.end()));
  EXPECT_LE(sequence.back() - sequence.front() + 1 - sequence.size(), lost)
      << sequence.size() << " samples";
}

TEST(Logd, RejectsBadOptions) {
  LoggerMesh mesh(216);
  const auto logd = [&](const std::string& args) {
    return run_command(kBin + "/fivebar-logd " + args + mesh.domain_arg());
  };
  const std::string dir = mesh.logs().string();
  EXPECT_EQ(logd("").exit_code, 2);  // --dir is required
  const auto missing = logd("--dir " + dir + "/nope");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("not a directory"), std::string::npos) << missing.err;
  const auto topic = logd("--dir " + dir + " --topics fivebar/nope");
  EXPECT_EQ(topic.exit_code, 2);
  EXPECT_NE(topic.err.find("unknown topic 'fivebar/nope'"), std::string::npos) << topic.err;
  EXPECT_EQ(logd("--dir " + dir + " --batch-ms 0").exit_code, 2);
  EXPECT_EQ(logd("--dir " + dir + " --split-size -1").exit_code, 2);
  const auto format = logd("--dir " + dir + " --format rosbag");
  EXPECT_EQ(format.exit_code, 2);
  EXPECT_NE(format.err.find("unknown log format 'rosbag'"), std::string::npos) << format.err;
  EXPECT_TRUE(mesh.files().empty());
}

}  // namespace
}  // namespace fivebar::test
