#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>

#include "fivebar/model/robot_model.hpp"
#include "random_robot.hpp"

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
  EXPECT_EQ(a.friction.viscous, b.friction.viscous);
  EXPECT_EQ(a.friction.coulomb, b.friction.coulomb);
  EXPECT_DOUBLE_EQ(a.friction.coulomb_velocity, b.friction.coulomb_velocity);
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

/// The shipped DexTAR file with a friction block appended.
std::string dextar_with_friction(const std::string& block) {
  std::ifstream in(kRobots / "dextar.yaml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()) +
         "friction:\n" + block;
}

TEST(RobotYaml, FrictionIsReadPerMotorOrForBoth) {
  const RobotModel robot = robot_from_yaml(
      dextar_with_friction("  viscous: [0.05, 0.04]\n  coulomb: 0.3\n  coulomb_velocity: 0.02\n"),
      "friction.yaml");
  EXPECT_EQ(robot.friction.viscous, (std::array<double, 2>{0.05, 0.04}));
  EXPECT_EQ(robot.friction.coulomb, (std::array<double, 2>{0.3, 0.3}));
  EXPECT_DOUBLE_EQ(robot.friction.coulomb_velocity, 0.02);
  // Without coulomb_velocity: the default smoothing.
  EXPECT_DOUBLE_EQ(
      robot_from_yaml(dextar_with_friction("  viscous: 0.0\n  coulomb: 0.1\n"), "friction.yaml")
          .friction.coulomb_velocity,
      MotorFriction{}.coulomb_velocity);
  // The fuzz seed with the block loads too.
  EXPECT_TRUE(load_robot(std::filesystem::path(FIVEBAR_SOURCE_DIR) /
                         "tests/fuzz/corpus/robot_yaml/dextar_friction.yaml")
                  .friction.any());
}

TEST(RobotYaml, WithoutAFrictionBlockTheRobotHasNone) {
  EXPECT_FALSE(load_robot(kRobots / "dextar.yaml").friction.any());
  EXPECT_FALSE(dextar().friction.any());
  EXPECT_FALSE(rp5ah().friction.any());
  // Nor does its YAML form gain one.
  EXPECT_EQ(robot_to_yaml(dextar()).find("friction"), std::string::npos);
}

TEST(RobotYaml, FrictionRoundTrips) {
  RobotModel robot = dextar();
  robot.friction.viscous = {0.05, 0.07};
  robot.friction.coulomb = {0.3, 0.2};
  robot.friction.coulomb_velocity = 0.005;
  expect_same(robot_from_yaml(robot_to_yaml(robot), "round.yaml"), robot);
}

TEST(RobotYaml, BadFrictionIsRefusedNamingTheField) {
  const auto refused = [](const std::string& block) {
    try {
      robot_from_yaml(dextar_with_friction(block), "bad.yaml");
    } catch (const ModelError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused("  viscous: -0.1\n  coulomb: 0.3\n"),
            "bad.yaml:37: friction.viscous: must not be negative");
  EXPECT_EQ(refused("  viscous: [0.1, 500]\n  coulomb: 0.3\n"),
            "bad.yaml:37: friction.viscous: must not exceed 100 N m s/rad (motor 2), not 500");
  EXPECT_EQ(refused("  viscous: 0.1\n  coulomb: [0.3, 22]\n"),
            "bad.yaml:38: friction.coulomb: must be below constraints.robot.max_torque = 22 N m "
            "(the drives could not move the motor), not 22 (motor 2)");
  EXPECT_EQ(refused("  viscous: 0.1\n  coulomb: .nan\n"),
            "bad.yaml:38: friction.coulomb: must be a finite number, not .nan");
  EXPECT_EQ(refused("  viscous: [0.1, 0.2, 0.3]\n  coulomb: 0.3\n"),
            "bad.yaml:37: friction.viscous: must be a number or a list of two numbers [motor 1, "
            "motor 2]");
  EXPECT_EQ(refused("  viscous: 0.1\n  coulomb: 0.3\n  coulomb_velocity: 0\n"),
            "bad.yaml:39: friction.coulomb_velocity: must be positive");
  EXPECT_EQ(refused("  viscous: 0.1\n  coulomb: 0.3\n  coulomb_velocity: 5\n"),
            "bad.yaml:39: friction.coulomb_velocity: must not exceed 1 rad/s, not 5");
  EXPECT_EQ(refused("  viscous: 0.1\n  coulomb: 0.3\n  stiction: 0.5\n"),
            "bad.yaml:39: friction.stiction: unknown key");
  EXPECT_EQ(refused("  coulomb: 0.3\n"), "bad.yaml:36: friction.viscous: missing field");
  EXPECT_EQ(refused("  viscous: slippery\n  coulomb: 0.3\n"),
            "bad.yaml:37: friction.viscous: 'slippery' is not a number");
}

TEST(RobotModel, BuiltInsWithBadFrictionAreRefused) {
  RobotModel robot = dextar();
  robot.friction.coulomb[0] = -1.0;
  EXPECT_THROW(robot.validate(), ModelError);
  robot = dextar();
  robot.friction.viscous[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(robot.validate(), ModelError);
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

void PrintTo(const BadFile& bad, std::ostream* out) {
  *out << bad.name;
}

class RobotYamlRejects : public ::testing::TestWithParam<BadFile> {};

/// The shipped DexTAR file with every `find` replaced by `replace`.
std::string edited_dextar(const std::string& find, const std::string& replace) {
  std::ifstream in(kRobots / "dextar.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t replaced = 0;
  for (auto at = text.find(find); at != std::string::npos;
       at = text.find(find, at + replace.size())) {
    text.replace(at, find.size(), replace);
    ++replaced;
  }
  EXPECT_GT(replaced, 0u) << "not in dextar.yaml: " << find;
  return text;
}

/// The message robot_from_yaml refuses `text` with ("" when it accepts it).
std::string refusal(const std::string& text) {
  try {
    robot_from_yaml(text, "bad.yaml");
  } catch (const ModelError& error) {
    return error.what();
  }
  return "";
}

TEST_P(RobotYamlRejects, NamesFileLineAndField) {
  const std::string message = refusal(edited_dextar(GetParam().find, GetParam().replace));
  ASSERT_FALSE(message.empty()) << "accepted a bad file: " << GetParam().name;
  EXPECT_TRUE(std::regex_search(message, std::regex(GetParam().expected)))
      << "message: " << message;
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
        BadFile{"unknown_nested_key", "min_proximal_gap: 0.040",
                "min_proximal_gap: 0.040\n  colour: red",
                R"(^bad\.yaml:20: interference\.colour: unknown key)"},
        BadFile{"limits_inverted", "distal_angle_min_deg: 35", "distal_angle_min_deg: 150",
                R"(^bad\.yaml:\d+: interference\.\w+: limits inverted)"},
        BadFile{"cannot_close", "base_distance: 0.275", "base_distance: 2.0",
                R"(^bad\.yaml:3: geometry: the links cannot close the chain)"},
        BadFile{"bad_mode", R"(["--", "-+", "+-", "++"])", R"(["-+", "x"])",
                R"(^bad\.yaml:16: working_modes: each entry must be one of)"},
        BadFile{"negative_torque", "max_torque: 22}", "max_torque: -1}",
                R"(^bad\.yaml:\d+: constraints\.robot\.max_torque: must be positive)"},
        BadFile{"not_yaml", "geometry:", "geometry: [", R"(^bad\.yaml:\d+: )"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// Issue 18: absurd values passed as long as they were finite.
TEST(RobotYaml, ARobotFileWithLengthsOf1e308IsRefused) {
  std::string text = edited_dextar(": 0.230 ", ": 1e308 ");
  text = text.replace(text.find("base_distance: 0.275"), 20, "base_distance: 1e308");
  EXPECT_EQ(refusal(text), "bad.yaml:4: geometry.proximal_1: must lie in [0.001, 5] m, not 1e+308");
}

TEST(RobotYaml, ALinkWidthOf1e300IsRefused) {
  EXPECT_EQ(refusal(edited_dextar("link_width: 0.040", "link_width: 1e300")),
            "bad.yaml:18: interference.link_width: must not exceed 0.23 m (the shortest link), "
            "not 1e+300");
}

TEST(RobotYaml, ADuplicateKeyInARobotFileIsRefused) {
  // yaml-cpp keeps both entries and answers the first: the second value was silently ignored.
  EXPECT_EQ(refusal(edited_dextar("  distal_2: 0.230       # l2, A1 to C [m]\n",
                                  "  distal_2: 0.230\n  distal_2: 0.5\n")),
            "bad.yaml:6: key 'distal_2' given twice (first at line 5)");
  EXPECT_EQ(refusal(edited_dextar("peak_torque: 60.6", "peak_torque: 60.6\npeak_torque: 600")),
            "bad.yaml:16: key 'peak_torque' given twice (first at line 15)");
  // Inside a flow mapping too.
  EXPECT_EQ(refusal(edited_dextar("{mass: 0.43309048,", "{mass: 0.43309048, mass: 4,")),
            "bad.yaml:11: key 'mass' given twice (first at line 11)");
}

/// Each value outside the bound documented in robot_model.hpp, and the message that names it.
INSTANTIATE_TEST_SUITE_P(
    AbsurdValues, RobotYamlRejects,
    ::testing::Values(
        BadFile{"length_below_a_millimetre", "distal_2: 0.230", "distal_2: 0.0002",
                R"(^bad\.yaml:5: geometry\.distal_2: must lie in \[0\.001, 5\] m, not 2e-04$)"},
        BadFile{"mass_of_a_tonne", "mass: 0.838,", "mass: 1000,",
                R"(^bad\.yaml:10: links\.proximal_1\.mass: must not exceed 100 kg, not 1000$)"},
        BadFile{
            "centre_of_mass_beyond_the_link", "com_x: 0.12294", "com_x: 0.5",
            R"(^bad\.yaml:13: links\.distal_4\.com_x: must lie within the link's length 0\.23 m)"},
        BadFile{"centre_of_mass_across_the_link", "com_y: 0.00011", "com_y: -3",
                R"(^bad\.yaml:13: links\.distal_4\.com_y: must lie within)"},
        BadFile{
            "inertia_larger_than_the_link_allows", "inertia_zz: 0.00423", "inertia_zz: 1e9",
            R"(^bad\.yaml:13: links\.distal_4\.inertia_zz: must not exceed mass \* length\^2 = )"},
        BadFile{"negative_inertia", "inertia_zz: 0.00423", "inertia_zz: -1",
                R"(^bad\.yaml:13: links\.distal_4\.inertia_zz: must not be negative$)"},
        BadFile{"rotor_inertia_of_a_flywheel", "rotor_inertia: 0.0", "rotor_inertia: 50",
                R"(^bad\.yaml:14: rotor_inertia: must not exceed 1 kg m\^2, not 50$)"},
        BadFile{"peak_torque_of_a_ship", "peak_torque: 60.6", "peak_torque: 1e7",
                R"(^bad\.yaml:15: peak_torque: must not exceed 1000 N m, not 1e\+07$)"},
        BadFile{"proximal_gap_longer_than_a_link", "min_proximal_gap: 0.040", "min_proximal_gap: 3",
                R"(^bad\.yaml:19: interference\.min_proximal_gap: must not exceed)"},
        BadFile{"zero_link_width", "link_width: 0.040", "link_width: 0",
                R"(^bad\.yaml:18: interference\.link_width: must be positive$)"},
        BadFile{"angle_beyond_pi", "restricted_angle_max_deg: 162",
                "restricted_angle_max_deg: 1e300",
                R"(^bad\.yaml:23: interference\.restricted_angle_max_deg: must lie in \[0, 180\])"},
        BadFile{"velocity_beyond_bound", "robot: {max_velocity: 52,",
                "robot: {max_velocity: 1e300,",
                R"(^bad\.yaml:26: constraints\.robot\.max_velocity: must not exceed 1000 rad/s)"},
        BadFile{"jerk_beyond_bound", "max_jerk: 60000", "max_jerk: 1e12",
                R"(^bad\.yaml:26: constraints\.robot\.max_jerk: must not exceed 1e\+09 rad/s\^3)"},
        BadFile{"torque_beyond_the_drive", "max_torque: 22}", "max_torque: 100}",
                R"(^bad\.yaml:26: constraints\.robot\.max_torque: must not exceed 60\.6 N m)"},
        BadFile{
            "planning_beyond_the_hard_limits", "max_acceleration_dynamic: 500,",
            "max_acceleration_dynamic: 5000,",
            R"(^bad\.yaml:25: constraints\.planning\.max_acceleration_dynamic: must not exceed the hard limit constraints\.robot\.max_acceleration_dynamic = 1000, not 5000$)"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(RobotModel, RandomRobotsWithinTheBoundsValidate) {
  std::mt19937_64 random(18);
  for (int i = 0; i < 10000; ++i) {
    const RobotModel robot = test::random_robot(random);
    ASSERT_NO_THROW(robot.validate()) << "robot " << i << ":\n" << robot_to_yaml(robot);
  }
}

TEST(RobotModel, BuiltInsBreakingABoundAreRefusedToo) {
  // The bounds live in validate(): a robot built in code meets them as a file does.
  RobotModel robot = dextar();
  robot.geometry.base_distance = 1e308;
  EXPECT_THROW(robot.validate(), ModelError);
  robot = dextar();
  robot.interference.link_width = 1e300;
  EXPECT_THROW(robot.validate(), ModelError);
  robot = rp5ah();
  robot.restricted.max_torque = 30.0;
  EXPECT_THROW(robot.validate(), ModelError);
}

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
