#pragma once

// A test's mesh in the virtual lab (issue 20, docs/lab.md): the lab's network (lab_net.hpp), the
// services started in its PCs with one of the lab's Cyclone DDS templates, and the test itself as
// the client PC pc4 (its thread enters pc4's namespace before any participant exists). Each test
// runs with both templates: deploy/cyclonedds/lab.xml (multicast discovery) and lab-unicast.xml
// (multicast off, the PCs as Peers). Measurements go to stdout as one line per test,
// `LAB-FIGURE test=... config=... name=value ...`, for `fivebar bench lab` and docs/.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../integration/services/mesh_fixture.hpp"
#include "lab_net.hpp"

namespace fivebar::test::lab {

/// One of deploy/cyclonedds's lab templates.
struct LabConfig {
  std::string name;  ///< "multicast" or "unicast": the test name's suffix
  std::string file;  ///< in deploy/cyclonedds/
  int index = 0;     ///< added to a test's first domain id
};
inline const std::vector<LabConfig> kLabConfigs{{"multicast", "lab.xml", 0},
                                                {"unicast", "lab-unicast.xml", 1}};
inline std::string config_uri(const std::string& file) {
  return "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/" + file;
}

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}
inline double maximum(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

/// name=value pairs of a LAB-FIGURE line; times in seconds (`_s`).
class Figures {
 public:
  Figures& add(const std::string& name, double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", value);
    pairs_.emplace_back(name, text);
    return *this;
  }
  /// Prints `LAB-FIGURE test=Suite.Test config=NAME name=value ...` and records each pair as a
  /// test property (ctest's XML output).
  void print(const std::string& config) const {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::ostringstream line;
    line << "LAB-FIGURE test=" << info->test_suite_name() << "." << info->name()
         << " config=" << config;
    for (const auto& [name, value] : pairs_) {
      line << " " << name << "=" << value;
      ::testing::Test::RecordProperty(name, value);
    }
    std::printf("%s\n", line.str().c_str());
    std::fflush(stdout);
  }

 private:
  std::vector<std::pair<std::string, std::string>> pairs_;
};

/// The lab, the config of its services and the test as the client PC pc4.
class LabMesh {
 public:
  LabMesh(const LabConfig& config, long domain)
      : config_(config), domain_(domain), in_client_pc_(net_.ns("pc4")) {
    ::setenv("FIVEBAR_DDS_INTERFACE", kInterface, 1);
    use_config(config.file);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string suite = info->test_suite_name();  // "Lab/LabPlanning": one directory name
    std::replace(suite.begin(), suite.end(), '/', '_');
    dir_ = std::filesystem::temp_directory_path() /
           ("fivebar_" + suite + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  LabMesh(const LabMesh&) = delete;
  LabMesh& operator=(const LabMesh&) = delete;
  ~LabMesh() {
    participant_.reset();
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir_);
  }

  /// The Cyclone config (file in deploy/cyclonedds/) of the services and participants made from
  /// now on.
  void use_config(const std::string& file) const {
    ::setenv("CYCLONEDDS_URI", config_uri(file).c_str(), 1);
  }

  /// A service of build/bin in a PC, on the test's domain; envd keeps its state in the test's
  /// directory, one per PC (not in the machine's /var/lib/fivebar), unless told.
  std::unique_ptr<ServiceProcess> start(const std::string& pc, const std::string& service,
                                        std::vector<std::string> args,
                                        const std::string& log_name) const {
    args.insert(args.end(), {"--domain", std::to_string(domain_)});
    if (service == "fivebar-envd") give_envd_state_dir(args, dir_ / ("envd-state-" + pc));
    return net_.start(pc, kBin + "/" + service, std::move(args), dir_ / (log_name + ".log"));
  }
  /// As start(), waited for until the service says it is ready.
  std::unique_ptr<ServiceProcess> ready(const std::string& pc, const std::string& service,
                                        std::vector<std::string> args,
                                        const std::string& log_name) const {
    auto process = start(pc, service, std::move(args), log_name);
    EXPECT_TRUE(process->wait_for_log("ready: instance")) << process->log_text();
    return process;
  }

  /// The test's participant on pc4, made on first use with the config in use then.
  const dds::Participant& participant() {
    if (!participant_)
      participant_ = std::make_unique<dds::Participant>(static_cast<dds_domainid_t>(domain_));
    return *participant_;
  }
  void drop_participant() { participant_.reset(); }

  /// `fivebar ARGS` on pc4, on the test's domain.
  CommandResult cli(const std::string& args, int time_limit = 60) const {
    return net_.run("pc4",
                    std::string(FIVEBAR_CLI) + " " + args + " --domain " + std::to_string(domain_),
                    time_limit);
  }

  const LabNet& net() const { return net_; }
  const LabConfig& config() const { return config_; }
  const std::filesystem::path& dir() const { return dir_; }
  long domain() const { return domain_; }

 private:
  LabConfig config_;
  long domain_;
  LabNet net_;
  NetnsScope in_client_pc_;
  std::filesystem::path dir_;
  std::unique_ptr<dds::Participant> participant_;
};

/// A lab test, once per template; skipped where the lab cannot run.
class LabTest : public ::testing::TestWithParam<LabConfig> {
 protected:
  void SetUp() override {
    if (const auto reason = lab_unavailable()) GTEST_SKIP() << *reason;
  }
};

inline std::string config_name(const ::testing::TestParamInfo<LabConfig>& info) {
  return info.param.name;
}

}  // namespace fivebar::test::lab
