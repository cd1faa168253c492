// `fivebar plan --offline`: the planner in the CLI's own process, as a person would run it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../../support/run_command.hpp"

namespace {

using fivebar::test::run_command;

std::string cli(const std::string& arguments) {
  return std::string(FIVEBAR_CLI) + " " + arguments;
}

TEST(CliPlanOffline, ThesisMoveOneJsonIsAValidTrajectory) {
  const auto result = run_command(cli("plan --offline --from -20,40 --to 280,-70 --mm --json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  EXPECT_EQ(doc["status"], "ok");
  const auto& points = doc["points"];
  ASSERT_GT(points.size(), 100u);
  EXPECT_NEAR(points.back()["t"].get<double>(), doc["duration"].get<double>(), 1e-12);
  double previous = -1.0;
  for (const auto& p : points) {
    EXPECT_GT(p["t"].get<double>(), previous);
    previous = p["t"].get<double>();
    for (const char* key : {"q", "qd", "qdd", "tau"}) {
      ASSERT_EQ(p[key].size(), 2u);
      EXPECT_TRUE(std::isfinite(p[key][0].get<double>()) && std::isfinite(p[key][1].get<double>()));
    }
    EXPECT_LE(std::abs(p["qd"][0].get<double>()), 52.0 * (1 + 1e-6));
    EXPECT_LE(std::abs(p["tau"][1].get<double>()), 20.0 * (1 + 1e-6));
  }
  for (const auto* end : {&points.front(), &points.back()}) {
    EXPECT_LT(std::abs((*end)["qd"][0].get<double>()) + std::abs((*end)["qd"][1].get<double>()),
              1e-9);
  }
}

TEST(CliPlanOffline, MethodsObstaclesAndCircle) {
  for (const char* arguments :
       {"--from -308,-55 --to 308,-55 --mm --method nlp",
        "--from -150,225 --to 150,225 --mm --method straight-smooth",
        "--from -180,300 --to 180,300 --mm --method splines-fixed --obstacles " FIVEBAR_SOURCE_DIR
        "/deploy/obstacles/move4.yaml",
        "--from -180,300 --to 180,300 --mm --method time-optimal --obstacles " FIVEBAR_SOURCE_DIR
        "/deploy/obstacles/move4.yaml",
        "--from -155,-70 --circle -230,-70,75 --mm --start-mode -+"}) {
    const auto result = run_command(cli(std::string("plan --offline --json ") + arguments));
    EXPECT_EQ(result.exit_code, 0) << arguments << ": " << result.out << result.err;
    EXPECT_EQ(nlohmann::json::parse(result.out)["status"], "ok") << arguments;
  }
}

TEST(CliPlanOffline, RefusalsAndBadArguments) {
  // Planned but refused: a status in the JSON and exit 1.
  const auto far = run_command(cli("plan --offline --from -20,40 --to 0,900 --mm --json"));
  EXPECT_EQ(far.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(far.out)["status"], "unreachable");
  const auto blocked =
      run_command(cli("plan --offline --from -180,300 --to 180,300 --mm --method straight --json "
                      "--obstacles " FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml"));
  EXPECT_EQ(blocked.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(blocked.out)["status"], "no_path");
  // Bad arguments: a message and exit 2.
  for (const char* arguments :
       {"--from -20,40 --mm", "--from -20,40 --to 1,nan", "--to 0,0.3",
        "--from 0,0.3 --to 0,0.35 --method fastest",
        "--from 0,0.3 --to 0,0.35 --obstacles /nonexistent.yaml", "--from 0,0.3 --circle 1,2"}) {
    const auto result = run_command(cli(std::string("plan --offline ") + arguments));
    EXPECT_EQ(result.exit_code, 2) << arguments << ": " << result.out;
    EXPECT_FALSE(result.err.empty()) << arguments;
  }
}

// Issue 24: limits where a user sets them. --max-velocity (deg/s with --deg) and --max-jerk are
// honoured by every sample (AUTO answered a trapezoid of unbounded jerk to a jerk limit); above
// the robot's limits, or negative, they are refused.
TEST(CliPlanOffline, LimitsFromTheCommandLineBoundEverySampleAndBadOnesAreRefused) {
  const std::string move = "plan --offline --from -20,40 --to 280,-70 --mm --json ";
  const auto free = run_command(cli(move));
  ASSERT_EQ(free.exit_code, 0) << free.err;
  const auto limited = run_command(cli(move + "--deg --max-velocity 573 --max-jerk 200000"));
  ASSERT_EQ(limited.exit_code, 0) << limited.err;
  const auto doc = nlohmann::json::parse(limited.out);
  EXPECT_GT(doc["duration"].get<double>(),
            nlohmann::json::parse(free.out)["duration"].get<double>());
  const double velocity = 573.0 * M_PI / 180.0;  // [rad/s]
  const double jerk = 200000.0 * M_PI / 180.0;   // [rad/s^3]
  const auto& points = doc["points"];
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int joint = 0; joint < 2; ++joint) {
      EXPECT_LE(std::abs(points[i]["qd"][joint].get<double>()), velocity * (1 + 1e-6));
      if (i == 0) continue;
      const double step = points[i]["t"].get<double>() - points[i - 1]["t"].get<double>();
      EXPECT_LE(std::abs(points[i]["qdd"][joint].get<double>() -
                         points[i - 1]["qdd"][joint].get<double>()),
                jerk * step * (1 + 1e-6));
    }
  }
  const auto above = run_command(cli(move + "--max-velocity 1000"));
  EXPECT_EQ(above.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(above.out)["status"], "invalid_request");
  EXPECT_NE(above.out.find("above the robot's limit"), std::string::npos) << above.out;
  for (const char* bad : {"--max-torque -1", "--max-acceleration nan", "--max-jerk x"}) {
    const auto result = run_command(cli(move + bad));
    EXPECT_EQ(result.exit_code, 2) << bad << ": " << result.out;
    EXPECT_FALSE(result.err.empty()) << bad;
  }
}

// Issue 24: a limit flag takes one value (both motors) or two, MOTOR1,MOTOR2. Per motor, each is
// held to its own limit; a third value, a negative one, NaN or one above the robot's limit is
// refused with a message naming the flag (and the motor) and nothing is planned.
TEST(CliPlanOffline, LimitFlagsTakeAValuePerMotorAndBadOnesAreRefused) {
  const std::string move = "plan --offline --from -20,40 --to 280,-70 --mm --json ";
  const auto per_motor = run_command(cli(move + "--method time-optimal --max-velocity 0,10"));
  ASSERT_EQ(per_motor.exit_code, 0) << per_motor.err;
  const auto doc = nlohmann::json::parse(per_motor.out);
  double motor1 = 0.0, motor2 = 0.0;  // peaks [rad/s]
  for (const auto& p : doc["points"]) {
    motor1 = std::max(motor1, std::abs(p["qd"][0].get<double>()));
    motor2 = std::max(motor2, std::abs(p["qd"][1].get<double>()));
  }
  EXPECT_LE(motor2, 10.0 * (1 + 1e-6));
  EXPECT_GT(motor1, 10.0);
  for (const auto& [bad, message] :
       {std::pair{"--max-velocity 10,0,3",
                  "--max-velocity takes one value (both motors) or two, MOTOR1,MOTOR2; not 3"},
        std::pair{"--max-velocity 10,-1", "--max-velocity of motor 2 must be a number >= 0"},
        std::pair{"--max-jerk nan,1000", "--max-jerk of motor 1 must be a number >= 0"},
        std::pair{"--max-torque -1", "--max-torque must be a number >= 0"}}) {
    const auto result = run_command(cli(move + bad));
    EXPECT_EQ(result.exit_code, 2) << bad << ": " << result.out;
    EXPECT_NE(result.err.find(message), std::string::npos) << bad << ": " << result.err;
    EXPECT_TRUE(result.out.empty()) << bad;  // nothing planned
  }
  const auto above = run_command(cli(move + "--max-velocity 10,60"));
  EXPECT_EQ(above.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(above.out)["status"], "invalid_request");
  EXPECT_NE(above.out.find("limits.max_velocity of motor 2 60 rad/s is above the robot's limit"),
            std::string::npos)
      << above.out;
}

TEST(CliBenchThesis, WritesTheFourTablesAndPictures) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("fivebar_thesis_" + std::to_string(::getpid()));
  const auto result = run_command(cli("bench thesis --out " + dir.string()), 300);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string report = fivebar::test::read_all(dir / "thesis.md");
  for (int move = 1; move <= 4; ++move) {
    EXPECT_NE(report.find("### move " + std::to_string(move)), std::string::npos) << move;
    const auto png = dir / ("move" + std::to_string(move) + ".png");
    EXPECT_TRUE(std::filesystem::exists(png)) << png;
    EXPECT_GT(std::filesystem::file_size(png), 10000u) << png;
  }
  // Moves 3 and 4 have no straight line in joint space (thesis tables 16 and 19).
  const auto move3 = report.find("### move 3");
  EXPECT_NE(report.find("| straight | no_path | impossible", move3), std::string::npos);
  EXPECT_NE(report.find("| splines-fixed | 0.", move3), std::string::npos);
  EXPECT_NE(report.find("| time-optimal | 0.", move3), std::string::npos);
  EXPECT_NE(report.find("| auto (time-optimal) | 0.", move3), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
