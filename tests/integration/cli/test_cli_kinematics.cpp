// `fivebar ik`, `fivebar dk`, `--help` and `--version`, run as a person would run them.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../../support/absurd_robot.hpp"
#include "../../support/run_command.hpp"

namespace {

using fivebar::test::run_command;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string cli(const std::string& arguments) {
  return std::string(FIVEBAR_CLI) + " " + arguments;
}

TEST(CliIk, JsonHasOneSolutionPerModeInRadians) {
  const auto result = run_command(cli("ik 0 330 --mm --deg --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  ASSERT_EQ(doc["solutions"].size(), 4u);
  for (const auto& solution : doc["solutions"]) {
    const std::string mode = solution["mode"];
    if (mode == "-+") {
      EXPECT_NEAR(solution["q"][0].get<double>(), 106.378 * kDeg, 1e-5);
      EXPECT_NEAR(solution["q"][1].get<double>(), 73.622 * kDeg, 1e-5);
      EXPECT_TRUE(solution["valid"].get<bool>());
      EXPECT_EQ(solution["state"], "free");
    }
    if (mode == "+-") {
      EXPECT_FALSE(solution["valid"].get<bool>());
    }
  }
}

TEST(CliIk, OutOfReachGivesNoSolution) {
  const auto result = run_command(cli("ik 0 2 --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(nlohmann::json::parse(result.out)["solutions"].empty());
}

TEST(CliDk, JsonGivesThePointModeAndVerdict) {
  const auto result = run_command(cli("dk 106.378 73.622 --deg --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  EXPECT_NEAR(doc["assembly_positive"]["x"].get<double>(), 0.0, 1e-4);
  EXPECT_NEAR(doc["assembly_positive"]["y"].get<double>(), 0.330, 1e-4);
  EXPECT_EQ(doc["mode"], "-+");
  EXPECT_NEAR(doc["distal_angle"].get<double>(), 123.23 * kDeg, 1e-3);
  EXPECT_NEAR(doc["proximal_gap"].get<double>(), 0.275, 1e-3);
  EXPECT_EQ(doc["state"], "free");
}

TEST(CliDk, DisassembledGivesNull) {
  const auto result = run_command(cli("dk 3.14159 0 --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  EXPECT_TRUE(doc["assembly_positive"].is_null());
  EXPECT_EQ(doc["state"], "blocked");
  EXPECT_EQ(doc["reason"], "disassembled");
}

TEST(CliDk, RobotFromFile) {
  const auto result =
      run_command(cli("dk 1.0 2.0 --json --robot " FIVEBAR_SOURCE_DIR "/deploy/robots/rp5ah.yaml"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(nlohmann::json::parse(result.out).contains("mode"));
}

// Issue 18: such a robot was accepted, and `ik` answered q: [null, null] as "free".
TEST(CliIk, ARobotFileWithLengthsOf1e308IsRefused) {
  const auto file = fivebar::test::write_absurd_robot("fivebar_cli_absurd_robot");
  for (const std::string command : {"ik 0 0.33 --json", "ik 0 0.33", "dk 1.0 2.0 --json"}) {
    const auto result = run_command(cli(command + " --robot " + file.string()));
    EXPECT_EQ(result.exit_code, 2) << command << ": " << result.out;
    EXPECT_NE(result.err.find(file.string() + fivebar::test::kAbsurdRobotError), std::string::npos)
        << command << ": " << result.err;
    EXPECT_TRUE(result.out.empty()) << command << ": " << result.out;
  }
  std::filesystem::remove(file);
}

TEST(CliIk, NoAnswerThatIsNotANumberIsEverFree) {
  for (const char* point : {"1e300 1e300", "-1.7e308 0", "4.9e-324 0.33", "0 1e-300", "0.46 0"}) {
    const auto result = run_command(cli(std::string("ik ") + point + " --json"));
    ASSERT_EQ(result.exit_code, 0) << point << ": " << result.err;
    const auto answer = nlohmann::json::parse(result.out);
    for (const auto& solution : answer.at("solutions")) {
      EXPECT_TRUE(solution["q"][0].is_number() && solution["q"][1].is_number())
          << point << ": " << solution.dump();
    }
  }
}

TEST(CliErrors, BadArgumentsExitWithStatusTwo) {
  for (const char* arguments : {"ik abc 3", "ik 1", "dk 1 nan", "ik 0 0.3 --robot nosuch",
                                "frobnicate", "ik 0 0.3 --unknown", "bench nosuchsuite"}) {
    const auto result = run_command(cli(arguments));
    EXPECT_EQ(result.exit_code, 2) << arguments;
    EXPECT_FALSE(result.err.empty()) << arguments;
    EXPECT_TRUE(result.out.empty() || result.out.find('{') == std::string::npos) << arguments;
  }
}

// Benchmarks stay on loopback: without CYCLONEDDS_URI, `fivebar bench` takes deploy/'s
// loopback.xml, and a DDS suite without that file refuses to run rather than use the host's
// interfaces.
TEST(CliBench, WithoutCycloneConfigUsesTheLoopbackFileOrRefuses) {
  const std::string unset = "env -u CYCLONEDDS_URI ";
  const auto listed = run_command(unset + cli("bench mesh -- --benchmark_list_tests=true"));
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.err.find("file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml"),
            std::string::npos)
      << listed.err;
  EXPECT_NE(listed.out.find("mesh/plan_round_trip"), std::string::npos) << listed.out;

  const auto refused =
      run_command(unset + cli("bench mesh --deploy /nonexistent -- --benchmark_list_tests=true"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("CYCLONEDDS_URI is not set"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.out.find("mesh/"), std::string::npos) << refused.out;

  const auto no_dds = run_command(
      unset + cli("bench kinematics --deploy /nonexistent -- --benchmark_list_tests=true"));
  EXPECT_EQ(no_dds.exit_code, 0) << no_dds.err;

  const auto configured =
      run_command("env CYCLONEDDS_URI=file:///given.xml " +
                  cli("bench mesh --deploy /nonexistent -- --benchmark_list_tests=true"));
  EXPECT_EQ(configured.exit_code, 0) << configured.err;
  EXPECT_EQ(configured.err.find("loopback"), std::string::npos) << configured.err;
}

TEST(CliHelp, ListsCommandsAndVersionNamesCommit) {
  const auto help = run_command(cli("--help"));
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("ik"), std::string::npos);
  EXPECT_NE(help.out.find("dk"), std::string::npos);
  const auto version = run_command(cli("--version"));
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("commit"), std::string::npos);
}

}  // namespace
