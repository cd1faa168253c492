// `fivebar dynamics`, run as a person would run it.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../../support/run_command.hpp"

namespace {

using fivebar::test::run_command;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string cli(const std::string& arguments) {
  return std::string(FIVEBAR_CLI) + " " + arguments;
}

nlohmann::json run_json(const std::string& arguments) {
  const auto result = run_command(cli(arguments));
  EXPECT_EQ(result.exit_code, 0) << arguments << ": " << result.err;
  return nlohmann::json::parse(result.out);
}

TEST(CliDynamics, JsonTorqueIsMassTimesAccelerationPlusCoriolis) {
  // DexTAR, C = (0, 0.330) m in mode -+ (DESIGN.md §2).
  const auto doc = run_json("dynamics --q 1.8566,1.2849 --qd 3,-2 --qdd 40,25 --json");
  const auto& m = doc["mass_matrix"];
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[0][1].get<double>(), m[1][0].get<double>());
  EXPECT_GT(m[0][0].get<double>(), 0.0);
  EXPECT_GT(m[0][0].get<double>() * m[1][1].get<double>() - std::pow(m[0][1].get<double>(), 2),
            0.0);
  const double qdd[2] = {40.0, 25.0};
  for (int j = 0; j < 2; ++j) {
    const double expected = m[j][0].get<double>() * qdd[0] + m[j][1].get<double>() * qdd[1] +
                            doc["coriolis"][j].get<double>();
    EXPECT_NEAR(doc["tau"][j].get<double>(), expected, 1e-12);
  }
  EXPECT_NE(doc["coriolis"][0].get<double>(), 0.0);
}

TEST(CliDynamics, DegreesGiveTheSameSiResult) {
  const auto si = run_json("dynamics --q 1.8566,1.2849 --qd 3,-2 --qdd 40,25 --json");
  const std::string deg_args = "dynamics --deg --json --q " + std::to_string(1.8566 / kDeg) + "," +
                               std::to_string(1.2849 / kDeg) + " --qd " +
                               std::to_string(3.0 / kDeg) + "," + std::to_string(-2.0 / kDeg) +
                               " --qdd " + std::to_string(40.0 / kDeg) + "," +
                               std::to_string(25.0 / kDeg);
  const auto deg = run_json(deg_args);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(deg["tau"][j].get<double>(), si["tau"][j].get<double>(), 1e-5);
    EXPECT_NEAR(deg["mass_matrix"][j][j].get<double>(), si["mass_matrix"][j][j].get<double>(),
                1e-6);
  }
}

TEST(CliDynamics, AtRestCoriolisIsZeroAndTorqueIsAColumnOfM) {
  const auto doc = run_json("dynamics --q=-0.4,2.1 --qdd 1,0 --json --robot rp5ah");
  EXPECT_EQ(doc["coriolis"][0].get<double>(), 0.0);
  EXPECT_EQ(doc["coriolis"][1].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(doc["tau"][0].get<double>(), doc["mass_matrix"][0][0].get<double>());
  EXPECT_DOUBLE_EQ(doc["tau"][1].get<double>(), doc["mass_matrix"][1][0].get<double>());
}

TEST(CliDynamics, PlainTextNamesTheQuantitiesAndUnits) {
  const auto result = run_command(cli("dynamics --q 1.8566,1.2849 --qd 1,1"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* word : {"dextar", "tau", "N m", "kg m^2", "rad/s"}) {
    EXPECT_NE(result.out.find(word), std::string::npos) << word;
  }
}

TEST(CliDynamics, BadInputExitsWithStatusTwo) {
  // Aligned distal links (distal angle pi) for DexTAR: A_i = (-/+ l2, y), l2 a hair short.
  const double dx = 0.230 - 5e-15 - 0.1375;
  const double y = std::sqrt(0.230 * 0.230 - dx * dx);
  char singular[128];
  std::snprintf(singular, sizeof singular, "dynamics --q %.17g,%.17g", std::atan2(y, -dx),
                std::atan2(y, dx));
  for (const std::string& arguments :
       {std::string("dynamics --q 1,nan"), std::string("dynamics --q 1"),
        std::string("dynamics --q 1,2,3"), std::string("dynamics --q 1.8,1.3 --qd 1"),
        std::string("dynamics --q 1.8,1.3 --qdd inf,0"), std::string("dynamics --q 3.14159,0"),
        std::string("dynamics --q 1,abc"), std::string("dynamics --qd 1,1"),
        std::string("dynamics --q 1.8,1.3 --robot nosuch"), std::string(singular)}) {
    const auto result = run_command(cli(arguments));
    EXPECT_EQ(result.exit_code, 2) << arguments;
    EXPECT_FALSE(result.err.empty()) << arguments;
    EXPECT_TRUE(result.out.find('{') == std::string::npos) << arguments;
  }
  const auto disassembled = run_command(cli("dynamics --q 3.14159,0 --json"));
  EXPECT_NE(disassembled.err.find("disassembled"), std::string::npos) << disassembled.err;
  const auto singular_run = run_command(cli(singular));
  EXPECT_NE(singular_run.err.find("type-2"), std::string::npos) << singular_run.err;
}

TEST(CliBench, DynamicsSuiteRunsEveryBenchmark) {
  const auto result = run_command(cli("bench dynamics -- --benchmark_min_time=0.001"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* name :
       {"dynamics/dk", "dynamics/mass_matrix", "dynamics/inverse", "dynamics/forward", "x_dk"}) {
    EXPECT_NE(result.out.find(name), std::string::npos) << name;
  }
}

}  // namespace
