#pragma once

// Shared parts of the logger tests: a domain and scratch directory per test, fivebar-logd and the
// test publisher as processes, and independent readings of the files they leave.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fivebar/contract/types.hpp"
#include "fivebar/topics.h"
#include "run_log_reading.hpp"
#include "run_logs.hpp"
#include "service_process.hpp"

namespace fivebar::test {

inline const std::string kBin = FIVEBAR_BIN_DIR;

/// The last line of text that is a JSON object (a process's report among its log lines).
inline nlohmann::json last_json_line(const std::string& text) {
  std::istringstream lines(text);
  std::string last;
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("{")) last = line;
  }
  if (last.empty()) {
    ADD_FAILURE() << "no JSON line in: " << text;
    return {};
  }
  return nlohmann::json::parse(last);
}

/// One test's mesh: its own domain (211-219), a scratch directory, a participant of the test's own.
class LoggerMesh {
 public:
  explicit LoggerMesh(long domain) : domain_(domain) {
    ::setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml", 1);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("fivebar_logger_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    participant_ = std::make_unique<dds::Participant>(static_cast<dds_domainid_t>(domain));
  }
  ~LoggerMesh() {
    participant_.reset();
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir_);
  }

  /// A directory for run files under the scratch directory.
  std::filesystem::path logs(const std::string& name = "logs") const {
    std::filesystem::create_directories(dir_ / name);
    return dir_ / name;
  }
  /// fivebar-logd writing into logs(subdir), waited for until it is ready.
  std::unique_ptr<ServiceProcess> logd(std::vector<std::string> args = {},
                                       const std::string& subdir = "logs",
                                       const std::string& log_name = "logd") const {
    args.insert(args.begin(),
                {"--dir", logs(subdir).string(), "--domain", std::to_string(domain_)});
    auto process = std::make_unique<ServiceProcess>(kBin + "/fivebar-logd", std::move(args),
                                                    dir_ / (log_name + ".log"));
    EXPECT_TRUE(process->wait_for_log("ready: instance")) << process->log_text();
    return process;
  }
  /// The test publisher, running in the background.
  std::unique_ptr<ServiceProcess> publisher(std::vector<std::string> args,
                                            const std::string& log_name = "publisher") const {
    args.insert(args.begin(), {"--domain", std::to_string(domain_)});
    return std::make_unique<ServiceProcess>(FIVEBAR_TEST_PUBLISHER, std::move(args),
                                            dir_ / (log_name + ".log"));
  }
  /// Waits for a publisher to finish; its report (the JSON line it printed).
  static nlohmann::json report_of(ServiceProcess& publisher, int time_limit_s = 120) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(time_limit_s);
    while (publisher.running() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_EQ(publisher.stop(), 0) << publisher.log_text();
    return last_json_line(publisher.log_text());
  }
  /// The run files in a directory, by name.
  std::vector<std::filesystem::path> files(const std::string& subdir = "logs") const {
    std::vector<std::filesystem::path> found;
    for (const auto& entry : std::filesystem::directory_iterator(dir_ / subdir)) {
      if (is_run_log(entry.path())) found.push_back(entry.path());
    }
    std::sort(found.begin(), found.end());
    return found;
  }
  std::string cli(const std::string& args) const { return std::string(FIVEBAR_CLI) + " " + args; }
  std::string domain_arg() const { return " --domain " + std::to_string(domain_); }
  const dds::Participant& participant() const { return *participant_; }
  const std::filesystem::path& dir() const { return dir_; }
  long domain() const { return domain_; }

 private:
  long domain_;
  std::filesystem::path dir_;
  std::unique_ptr<dds::Participant> participant_;
};

/// Count of messages of a topic in a file according to the sqlite3 tool.
inline std::uint64_t sqlite3_count(const std::filesystem::path& file, const std::string& topic) {
  const auto result = run_command(
      "sqlite3 '" + file.string() +
      "' \"SELECT COUNT(*) FROM messages JOIN topics ON topics.id = topic_id WHERE name = '" +
      topic + "'\"");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return std::stoull(result.out.empty() ? "0" : result.out);
}

}  // namespace fivebar::test
