#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::model {
namespace {

const std::filesystem::path kRobots = std::filesystem::path(FIVEBAR_SOURCE_DIR) / "deploy/robots";

void expect_same(const RobotModel& a, const RobotModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_DOUBLE_EQ(a.geometry.proximal_1, b.geometry.proximal_1);
  EXPECT_DOUBLE_EQ(a.geometry.distal_2, b.geometry.distal_2);
  EXPECT_DOUBLE_EQ(a.geometry.proximal_3, b.geometry.proximal_3);
  EXPECT_DOUBLE_EQ(a.geometry.distal_4, b.geometry.distal_4);
  EXPECT_DOUBLE_EQ(a.geometry.base_distance, b.geometry.base_distance);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(a.links[i].mass, b.links[i].mass) << "link " << i;
    EXPECT_DOUBLE_EQ(a.links[i].com_x, b.links[i].com_x) << "link " << i;
    EXPECT_DOUBLE_EQ(a.links[i].com_y, b.links[i].com_y) << "link " << i;
    EXPECT_DOUBLE_EQ(a.links[i].inertia_zz, b.links[i].inertia_zz) << "link " << i;
  }
  EXPECT_DOUBLE_EQ(a.rotor_inertia, b.rotor_inertia);
  EXPECT_DOUBLE_EQ(a.interference.distal_angle_min, b.interference.distal_angle_min);
  EXPECT_DOUBLE_EQ(a.interference.restricted_angle_max, b.interference.restricted_angle_max);
  EXPECT_DOUBLE_EQ(a.interference.min_proximal_gap, b.interference.min_proximal_gap);
  EXPECT_DOUBLE_EQ(a.planning.max_acceleration_dynamic, b.planning.max_acceleration_dynamic);
  EXPECT_DOUBLE_EQ(a.robot.max_torque, b.robot.max_torque);
  EXPECT_DOUBLE_EQ(a.restricted.max_torque, b.restricted.max_torque);
  EXPECT_EQ(a.working_modes, b.working_modes);
}

TEST(RobotModel, BuiltInRobotsValidate) {
  EXPECT_NO_THROW(dextar().validate());
  EXPECT_NO_THROW(rp5ah().validate());
  EXPECT_TRUE(dextar().allows(WorkingMode::PlusMinus));
  EXPECT_FALSE(rp5ah().allows(WorkingMode::PlusPlus));
  EXPECT_TRUE(rp5ah().allows(WorkingMode::MinusPlus));
}

TEST(RobotModel, DexTarMatchesDesignTables) {
  const RobotModel robot = dextar();
  EXPECT_DOUBLE_EQ(robot.geometry.base_distance, 0.275);
  EXPECT_DOUBLE_EQ(robot.links[3].com_y, 0.00011);
  EXPECT_DOUBLE_EQ(robot.planning.max_acceleration_kinematic, 220.0);
  EXPECT_DOUBLE_EQ(robot.robot.max_torque, 22.0);
  EXPECT_DOUBLE_EQ(robot.restricted.max_acceleration_dynamic, 10.0);
  EXPECT_NEAR(robot.interference.distal_angle_max * 180.0 / M_PI, 145.0, 1e-12);
  EXPECT_DOUBLE_EQ(robot.rotor_inertia, 0.0);
}

TEST(RobotYaml, DeployedFilesEqualBuiltIns) {
  expect_same(load_robot(kRobots / "dextar.yaml"), dextar());
  expect_same(load_robot(kRobots / "rp5ah.yaml"), rp5ah());
}

TEST(RobotYaml, SaveThenLoadRoundTrips) {
  const auto path = std::filesystem::temp_directory_path() / "fivebar_test_roundtrip.yaml";
  RobotModel robot = dextar();
  robot.rotor_inertia = 1.25e-4;
  robot.links[1].com_y = -0.001;
  save_robot(robot, path);
  expect_same(load_robot(path), robot);
  std::filesystem::remove(path);
}

TEST(RobotYaml, ResolveNamesBuiltInsAndFiles) {
  EXPECT_EQ(resolve_robot("rp5ah").name, "rp5ah");
  EXPECT_EQ(resolve_robot((kRobots / "dextar.yaml").string()).name, "dextar");
  EXPECT_THROW(resolve_robot("no-such-robot"), ModelError);
}

/// Rejection cases: a text edit of the shipped DexTAR file and what the error must say.
struct BadFile {
  const char* name;
  const char* find;
  const char* replace;
  const char* expected;  ///< regular expression the message must match
};

void PrintTo(const BadFile& bad, std::ostream* out) { *out << bad.name; }

class RobotYamlRejects : public ::testing::TestWithParam<BadFile> {};

TEST_P(RobotYamlRejects, NamesFileLineAndField) {
  std::ifstream in(kRobots / "dextar.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(GetParam().find);
  ASSERT_NE(at, std::string::npos) << GetParam().find;
  text.replace(at, std::string(GetParam().find).size(), GetParam().replace);
  try {
    robot_from_yaml(text, "bad.yaml");
    FAIL() << "accepted a bad file: " << GetParam().name;
  } catch (const ModelError& error) {
    EXPECT_TRUE(std::regex_search(error.what(), std::regex(GetParam().expected)))
        << "message: " << error.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, RobotYamlRejects,
    ::testing::Values(
        BadFile{"missing_field", "  base_distance: 0.275  # d, O1 to O2 [m]\n", "",
                R"(^bad\.yaml:3: geometry\.base_distance: missing field)"},
        BadFile{"negative_length", "distal_2: 0.230", "distal_2: -0.230",
                R"(^bad\.yaml:5: geometry\.distal_2: must be positive)"},
        BadFile{"nan", "com_x: 0.09860", "com_x: .nan",
                R"(^bad\.yaml:11: links\.distal_2\.com_x: must be a finite number)"},
        BadFile{"not_a_number", "mass: 0.838,", "mass: heavy,",
                R"(^bad\.yaml:10: links\.proximal_1\.mass: 'heavy' is not a number)"},
        BadFile{"unknown_key", "rotor_inertia: 0.0", "rotor_inertia: 0.0\ngear_ratio: 3",
                R"(^bad\.yaml:15: gear_ratio: unknown key)"},
        BadFile{"unknown_nested_key", "min_proximal_gap: 0.040", "min_proximal_gap: 0.040\n  colour: red",
                R"(^bad\.yaml:20: interference\.colour: unknown key)"},
        BadFile{"limits_inverted", "distal_angle_min_deg: 35", "distal_angle_min_deg: 150",
                R"(^bad\.yaml:\d+: interference\.\w+: limits inverted)"},
        BadFile{"cannot_close", "base_distance: 0.275", "base_distance: 2.0",
                R"(^bad\.yaml:3: geometry: the links cannot close the chain)"},
        BadFile{"bad_mode", R"(["--", "-+", "+-", "++"])", R"(["-+", "x"])",
                R"(^bad\.yaml:16: working_modes: each entry must be one of)"},
        BadFile{"negative_torque", "max_torque: 22}", "max_torque: -1}",
                R"(^bad\.yaml:\d+: constraints\.robot\.max_torque: must be positive)"},
        BadFile{"not_yaml", "geometry:", "geometry: [",
                R"(^bad\.yaml:\d+: )"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(RobotYaml, MissingFileIsNamed) {
  try {
    load_robot("/nonexistent/robot.yaml");
    FAIL();
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/robot.yaml"), std::string::npos);
  }
}

TEST(RobotModel, ValidateRejectsEditedValues) {
  RobotModel robot = dextar();
  robot.links[2].mass = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(robot.validate(), ModelError);
  robot = dextar();
  robot.working_modes.clear();
  EXPECT_THROW(robot.validate(), ModelError);
  robot = dextar();
  robot.rotor_inertia = -1.0;
  EXPECT_THROW(robot.validate(), ModelError);
}

}  // namespace
}  // namespace fivebar::model
