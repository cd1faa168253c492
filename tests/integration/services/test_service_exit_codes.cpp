// One exit status for every service on bad input (issue 18; services/README.md): a bad file named
// on the command line is bad usage, status 2, and stderr names the file, the line and the field.
// Domain 149 (nothing joins it for long: the services refuse to start).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "absurd_robot.hpp"
#include "run_command.hpp"

namespace fivebar::test {
namespace {

const std::string kBin = FIVEBAR_BIN_DIR;
constexpr const char* kDomain = " --domain 149";

/// `fivebar-NAME ARGS` in domain 149, with the loopback configuration; refused within 30 s. envd
/// gets a state directory of this process's: the tests of this file run in parallel, and envd's
/// default one (/var/lib/fivebar/envd/domain-149) is locked by the first envd that opens it.
CommandResult run_service(const std::string& name, const std::string& args) {
  ::setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml", 1);
  const auto state_dir = std::filesystem::temp_directory_path() /
                         ("fivebar_exit_codes_envd_" + std::to_string(::getpid()));
  const std::string own = name == "envd" ? " --state-dir " + state_dir.string() : "";
  CommandResult result = run_command(kBin + "/fivebar-" + name + kDomain + own + " " + args, 30);
  std::filesystem::remove_all(state_dir);
  return result;
}

/// Options each service needs besides the file under test.
std::string required_options(const std::string& name) {
  return name == "logd" ? "--dir " + std::filesystem::temp_directory_path().string() : "";
}

TEST(ServiceExitCodes, EveryServiceExitsWithTwoOnABadRobotFile) {
  const auto robot = write_absurd_robot("fivebar_services_absurd_robot");
  for (const std::string name : {"envd", "plannerd", "execd"}) {
    const auto result = run_service(name, "--robot " + robot.string());
    EXPECT_EQ(result.exit_code, 2) << name << ": " << result.err;
    EXPECT_NE(result.err.find("fivebar-" + name + ": " + robot.string() + kAbsurdRobotError),
              std::string::npos)
        << name << ": " << result.err;
  }
  std::filesystem::remove(robot);
}

TEST(ServiceExitCodes, EveryServiceExitsWithTwoOnADuplicateKeyInItsConfig) {
  const auto config = std::filesystem::temp_directory_path() /
                      ("fivebar_services_twice_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(config) << "log-level: info\nlog-level: debug\n";
  for (const std::string name : {"envd", "plannerd", "execd", "logd"}) {
    const auto result = run_service(name, required_options(name) + " --config " + config.string());
    EXPECT_EQ(result.exit_code, 2) << name << ": " << result.err;
    EXPECT_NE(
        result.err.find(config.string() + ":2: key 'log-level' given twice (first at line 1)"),
        std::string::npos)
        << name << ": " << result.err;
  }
  std::filesystem::remove(config);
}

TEST(ServiceExitCodes, AnUnknownLogLevelIsBadUsageNotAFailure) {
  for (const std::string name : {"envd", "plannerd", "execd", "logd"}) {
    const auto result = run_service(name, required_options(name) + " --log-level loud");
    EXPECT_EQ(result.exit_code, 2) << name << ": " << result.err;
    EXPECT_NE(result.err.find("--log-level: loud not in {trace,debug,info,warn,error,off}"),
              std::string::npos)
        << name << ": " << result.err;
  }
}

TEST(ServiceExitCodes, AMissingRobotFileIsBadUsageToo) {
  for (const std::string name : {"envd", "plannerd", "execd"}) {
    const auto result = run_service(name, "--robot /nonexistent/robot.yaml");
    EXPECT_EQ(result.exit_code, 2) << name << ": " << result.err;
    EXPECT_NE(result.err.find("/nonexistent/robot.yaml"), std::string::npos)
        << name << ": " << result.err;
  }
}

TEST(ServiceExitCodes, ExecdRefusesADriveItCannotUseAsBadUsage) {
  for (const auto& [drive, error] : std::vector<std::pair<std::string, std::string>>{
           {"q8", "--drive must be sim or playback:FILE, not 'q8'"},
           {"playback:", "--drive must be sim or playback:FILE, not 'playback:'"},
           {"playback:/nonexistent/run.mcap", "--drive playback:/nonexistent/run.mcap: "}}) {
    const auto result = run_service("execd", "--drive " + drive);
    EXPECT_EQ(result.exit_code, 2) << drive << ": " << result.err;
    EXPECT_NE(result.err.find(error), std::string::npos) << drive << ": " << result.err;
  }
}

}  // namespace
}  // namespace fivebar::test
