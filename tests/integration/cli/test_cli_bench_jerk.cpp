// `fivebar bench jerk`: the report a user reads, with what the ramps from and to rest cost.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <unistd.h>

#include "../../support/run_command.hpp"

namespace {

using fivebar::test::run_command;

TEST(CliBenchJerk, EachMoveSaysWhatTheRampsFromAndToRestCostAndWhatIsBeyondThem) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("fivebar_bench_jerk_" + std::to_string(::getpid()));
  const auto result = run_command(std::string(FIVEBAR_CLI) + " bench jerk --moves 6 --out " +
                                      out.string() + " --deploy " + FIVEBAR_SOURCE_DIR + "/deploy",
                                  120);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::ifstream file(out / "jerk.md");
  std::stringstream text;
  text << file.rdbuf();
  const std::string report = text.str();
  std::filesystem::remove_all(out);
  EXPECT_NE(report.find("| ramps from and to rest | beyond them |"), std::string::npos) << report;
  // Thesis moves 1-4: | move | unbounded | jerk-limited | longer by | ramps | beyond | ms | ms |
  const std::regex row(
      R"(\| ([1-4])[^|]* \| ([0-9.]+) \| ([0-9.]+) \| \+([0-9.]+) % \| \+([0-9.]+) % \| ([-+][0-9.]+) % \|)");
  int rows = 0;
  for (std::sregex_iterator it(report.begin(), report.end(), row), end; it != end; ++it, ++rows) {
    const double unbounded = std::stod((*it)[2]), bounded = std::stod((*it)[3]);
    const double longer = std::stod((*it)[4]), ramps = std::stod((*it)[5]);
    const double beyond = std::stod((*it)[6]);
    EXPECT_GT(bounded, unbounded) << (*it)[0];
    // DexTAR: 60000 rad/s^3 at up to 500 rad/s^2 is 8.3 ms in all, of motions of 0.15-0.2 s.
    EXPECT_GT(ramps, 3.0) << (*it)[0];
    EXPECT_LT(ramps, 6.0) << (*it)[0];
    EXPECT_NEAR(longer, ramps + beyond, 0.11) << (*it)[0];
    EXPECT_LT(beyond, 3.0) << (*it)[0];
  }
  EXPECT_EQ(rows, 4) << report;
  EXPECT_NE(report.find("| 6 random moves (seed 2026) |"), std::string::npos) << report;
  EXPECT_TRUE(std::regex_search(
      report, std::regex(R"(\d of the random moves are within 5 % with the jerk limit; on \d the )"
                         R"(ramps from and to rest alone cost more than 5 %\.)")))
      << report;
}

}  // namespace
