#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "fivebar/kinematics/five_bar.hpp"
#include "random_robot.hpp"

namespace fivebar::kinematics {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Joints degrees(double q1, double q3) {
  return {q1 * kDeg, q3 * kDeg};
}

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

TEST(FiveBar, KnownSolutionsOfDesignDocument) {
  const FiveBar five_bar(model::dextar());
  const Vec2 c(0.0, 0.330);
  struct Expected {
    WorkingMode mode;
    double q1, q3;
    bool valid;
  };
  for (const auto& e : {Expected{WorkingMode::MinusPlus, 106.378, 73.622, true},
                        Expected{WorkingMode::PlusPlus, 28.383, 73.622, true},
                        Expected{WorkingMode::MinusMinus, 106.378, 151.617, true},
                        Expected{WorkingMode::PlusMinus, 28.383, 151.617, false}}) {
    const auto q = five_bar.inverse(c, e.mode);
    ASSERT_TRUE(q) << model::to_string(e.mode);
    EXPECT_NEAR((*q)[0] / kDeg, e.q1, 5e-4) << model::to_string(e.mode);
    EXPECT_NEAR((*q)[1] / kDeg, e.q3, 5e-4) << model::to_string(e.mode);
  }
  const auto solutions = five_bar.inverse_all(c);
  ASSERT_EQ(solutions.size(), 4u);
  for (const auto& solution : solutions) {
    EXPECT_EQ(solution.valid, solution.mode != WorkingMode::PlusMinus)
        << model::to_string(solution.mode);
  }
  // With the "+-" angles the positive assembly mode puts C at (0, -0.1113).
  const auto wrong = five_bar.direct(degrees(28.383, 151.617));
  ASSERT_TRUE(wrong);
  EXPECT_NEAR(wrong->x(), 0.0, 1e-4);
  EXPECT_NEAR(wrong->y(), -0.1113, 1e-4);

  EXPECT_NEAR(*five_bar.distal_angle(degrees(106.378, 73.622)) / kDeg, 123.23, 0.01);
  EXPECT_NEAR(*five_bar.distal_angle(degrees(28.383, 73.622)) / kDeg, 45.24, 0.01);
  EXPECT_NEAR(*five_bar.distal_angle(degrees(106.378, 151.617)) / kDeg, 45.24, 0.01);
  EXPECT_EQ(*five_bar.working_mode(degrees(106.378, 73.622)), WorkingMode::MinusPlus);
  EXPECT_EQ(*five_bar.working_mode(degrees(28.383, 73.622)), WorkingMode::PlusPlus);
}

/// DK(IK(C, mode)) = C (within `tolerance` [m]) for every mode that is valid at C, over `wanted`
/// seeded random reachable points.
void check_round_trip(const model::RobotModel& robot, std::uint64_t seed, int wanted = 10000,
                      double tolerance = 1e-9) {
  const FiveBar five_bar(robot);
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  int points = 0;
  int solutions_checked = 0;
  int attempts = 0;
  while (points < wanted && ++attempts < 1000000) {
    const Joints q(angle(random), angle(random));
    const auto c = five_bar.direct(q);
    if (!c) continue;
    // The working mode is ill-defined on a type-1 singularity, and DK amplifies any rounding
    // without bound at a type-2 one: stay a hair away from both.
    if (std::abs(*five_bar.type1_measure(q, 0)) < 1e-6 ||
        std::abs(*five_bar.type1_measure(q, 1)) < 1e-6 ||
        std::abs(*five_bar.type2_measure(q)) < 1e-3) {
      continue;
    }
    ++points;
    const WorkingMode own_mode = *five_bar.working_mode(q);
    bool own_mode_found = false;
    for (const auto& solution : five_bar.inverse_all(*c)) {
      if (!solution.valid) continue;
      ++solutions_checked;
      const auto back = five_bar.direct(solution.q);
      ASSERT_TRUE(back);
      ASSERT_LT((*back - *c).norm(), tolerance) << "mode " << model::to_string(solution.mode);
      ASSERT_EQ(*five_bar.working_mode(solution.q), solution.mode);
      if (solution.mode == own_mode) {
        own_mode_found = true;
        EXPECT_NEAR(wrap_angle(solution.q[0] - q[0]), 0.0, 1e-6);
        EXPECT_NEAR(wrap_angle(solution.q[1] - q[1]), 0.0, 1e-6);
      }
    }
    ASSERT_TRUE(own_mode_found) << "IK lost the configuration's own mode";
  }
  EXPECT_EQ(points, wanted);
  EXPECT_GT(solutions_checked, points);
}

TEST(FiveBar, DirectOfInverseIsIdentityDexTar) {
  check_round_trip(model::dextar(), 1);
}
TEST(FiveBar, DirectOfInverseIsIdentityRp5ah) {
  check_round_trip(model::rp5ah(), 2);
}

TEST(FiveBar, DirectOfInverseIsIdentityForRandomRobotsWithinTheBounds) {
  std::mt19937_64 random(18);
  for (int i = 0; i < 20; ++i) {
    const model::RobotModel robot = test::random_robot(random);
    SCOPED_TRACE("robot " + std::to_string(i) + ":\n" + model::robot_to_yaml(robot));
    const double scale = robot.arm_reach(0) + robot.arm_reach(1) + robot.geometry.base_distance;
    check_round_trip(robot, 100 + static_cast<std::uint64_t>(i), 500, 1e-9 * scale);
  }
}

// Issue 18: joints that are not numbers assembled into a NaN pose whose verdict was "free".
TEST(FiveBar, JointsThatAreNotNumbersAreNeverFree) {
  const FiveBar five_bar(model::dextar());
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const Joints& q :
       {Joints(kNan, 1.0), Joints(1.0, kNan), Joints(kInf, 1.0), Joints(kNan, kNan)}) {
    EXPECT_FALSE(five_bar.direct(q)) << q.transpose();
    EXPECT_NE(five_bar.interference(q).state, CellState::Free) << q.transpose();
  }
  Pose nan_pose = *five_bar.pose(degrees(106.378, 73.622));
  nan_pose.tool.x() = kNan;
  EXPECT_NE(five_bar.interference(nan_pose).state, CellState::Free);
}

TEST(FiveBar, AssemblyModesAreOnTheirSides) {
  const FiveBar five_bar(model::dextar());
  const Joints q = degrees(100.0, 60.0);
  const auto positive = five_bar.pose(q, Assembly::Positive);
  const auto negative = five_bar.pose(q, Assembly::Negative);
  ASSERT_TRUE(positive && negative);
  EXPECT_GT(cross(positive->tool - positive->elbow_1, positive->tool - positive->elbow_2), 0.0);
  EXPECT_LT(cross(negative->tool - negative->elbow_1, negative->tool - negative->elbow_2), 0.0);
  for (const auto* p : {&*positive, &*negative}) {
    EXPECT_NEAR((p->tool - p->elbow_1).norm(), 0.230, 1e-12);
    EXPECT_NEAR((p->tool - p->elbow_2).norm(), 0.230, 1e-12);
  }
}

TEST(FiveBar, DisassembledWhenElbowsTooFarApart) {
  const FiveBar five_bar(model::dextar());
  // A1 far left, A2 far right: |A1 A2| = 0.275 + 0.46 > 0.46.
  const Joints q(std::numbers::pi, 0.0);
  EXPECT_FALSE(five_bar.direct(q));
  EXPECT_FALSE(five_bar.working_mode(q));
  const Interference verdict = five_bar.interference(q);
  EXPECT_EQ(verdict.state, CellState::Blocked);
  EXPECT_EQ(verdict.reason, Reason::Disassembled);
  EXPECT_TRUE(five_bar.inverse_all(Vec2(0.0, 0.5)).empty());
}

TEST(FiveBar, PassiveJointsRebuildTheTool) {
  const FiveBar five_bar(model::dextar());
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (int i = 0; i < 1000; ++i) {
    const Joints q(angle(random), angle(random));
    const auto c = five_bar.direct(q);
    if (!c) continue;
    const auto passive = five_bar.passive(q);
    ASSERT_TRUE(passive);
    const Vec2 from_1 = five_bar.elbow(0, q[0]) +
                        0.230 * Vec2(std::cos(q[0] + passive->q2), std::sin(q[0] + passive->q2));
    const Vec2 from_2 = five_bar.elbow(1, q[1]) +
                        0.230 * Vec2(std::cos(q[1] + passive->q4), std::sin(q[1] + passive->q4));
    EXPECT_LT((from_1 - *c).norm(), 1e-12);
    EXPECT_LT((from_2 - *c).norm(), 1e-12);
  }
}

TEST(FiveBar, ToolJacobianMatchesFiniteDifferences) {
  const FiveBar five_bar(model::dextar());
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  int checked = 0;
  while (checked < 2000) {
    const Joints q(angle(random), angle(random));
    const auto type2 = five_bar.type2_measure(q);
    if (!type2 || std::abs(*type2) < 0.05) continue;
    const auto j = five_bar.tool_jacobian(q);
    ASSERT_TRUE(j);
    constexpr double h = 1e-6;
    for (int k = 0; k < 2; ++k) {
      Joints step = Joints::Zero();
      step[k] = h;
      const auto plus = five_bar.direct(q + step);
      const auto minus = five_bar.direct(q - step);
      if (!plus || !minus) continue;
      const Vec2 numeric = (*plus - *minus) / (2.0 * h);
      EXPECT_LT((numeric - j->col(k)).norm(), 1e-5 * (1.0 + j->col(k).norm()));
    }
    ++checked;
  }
}

TEST(FiveBar, SingularitiesAreZeroesOfTheJacobianDeterminants) {
  const FiveBar five_bar(model::dextar());
  // Arm 1 extended: C = O1 + 0.46 (cos 30 deg, sin 30 deg) lies on both the q1 = 30 deg ray and
  // the circle of arm 2; q1 = 30 deg with arm 2's inverse puts the chain there.
  const Vec2 c = five_bar.base(0) + 0.460 * Vec2(std::cos(30 * kDeg), std::sin(30 * kDeg));
  const auto q3 = five_bar.inverse_arm(1, c, ArmSign::Plus);
  ASSERT_TRUE(q3);
  const Joints extended(30 * kDeg, *q3);
  ASSERT_TRUE(five_bar.direct(extended));
  ASSERT_LT((*five_bar.direct(extended) - c).norm(), 1e-9);
  EXPECT_TRUE(five_bar.is_type1_singular(extended, 1e-6));
  EXPECT_NEAR(five_bar.jacobians(extended)->det_b(), 0.0, 1e-8);
  EXPECT_FALSE(five_bar.is_type2_singular(extended, 1e-3));

  // Type 2, distal links aligned: |A1 A2| = l2 + l4, C midway.
  const double q1 = 120 * kDeg;
  const Vec2 a1 = five_bar.elbow(0, q1);
  // Find q3 with |A2 - A1| = 0.46 by bisection on the circle of A2.
  double lo = 0.0;
  double hi = 120 * kDeg;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((five_bar.elbow(1, mid) - a1).norm() > 0.460 ? lo : hi) = mid;
  }
  const Joints aligned(q1, hi);
  ASSERT_TRUE(five_bar.direct(aligned));
  EXPECT_TRUE(five_bar.is_type2_singular(aligned, 1e-6));
  EXPECT_NEAR(five_bar.jacobians(aligned)->det_a(), 0.0, 1e-6);
  EXPECT_NEAR(*five_bar.distal_angle(aligned), std::numbers::pi, 1e-3);
  EXPECT_FALSE(five_bar.tool_jacobian(aligned) &&
               std::abs(five_bar.jacobians(aligned)->det_a()) > 1e-9);

  // A regular configuration has neither.
  const Joints regular = degrees(106.378, 73.622);
  EXPECT_FALSE(five_bar.is_type1_singular(regular, 1e-3));
  EXPECT_FALSE(five_bar.is_type2_singular(regular, 1e-3));
  EXPECT_GT(std::abs(five_bar.jacobians(regular)->det_a()), 1e-3);
}

TEST(FiveBar, InterferenceVerdicts) {
  const FiveBar five_bar(model::dextar());
  // Free: "-+" at (0, 330) mm, distal angle 123 deg, proximal links far apart.
  Interference verdict = five_bar.interference(degrees(106.378, 73.622));
  EXPECT_EQ(verdict.state, CellState::Free);
  EXPECT_EQ(verdict.reason, Reason::None);
  EXPECT_NEAR(verdict.proximal_gap, 0.275, 1e-3);

  // Scan q3 for given q1 to find configurations whose distal angle falls in each band.
  int restricted = 0;
  int blocked_angle = 0;
  for (double q3 = -180.0; q3 < 180.0; q3 += 0.25) {
    const Joints q = degrees(100.0, q3);
    const auto alpha = five_bar.distal_angle(q);
    if (!alpha || five_bar.proximal_gap(q) < 0.04) continue;
    verdict = five_bar.interference(q);
    const double a = *alpha / kDeg;
    if ((a >= 18.0 && a < 35.0) || (a > 145.0 && a <= 162.0)) {
      EXPECT_EQ(verdict.state, CellState::Restricted) << a;
      EXPECT_EQ(verdict.reason, Reason::RestrictedBand);
      ++restricted;
    } else if (a < 18.0 || a > 162.0) {
      EXPECT_EQ(verdict.state, CellState::Blocked) << a;
      EXPECT_EQ(verdict.reason, Reason::DistalAngle);
      ++blocked_angle;
    } else {
      EXPECT_EQ(verdict.state, CellState::Free) << a;
    }
  }
  EXPECT_GT(restricted, 0);
  EXPECT_GT(blocked_angle, 0);

  // Proximal links crossing: q1 = 45 deg, q3 = 135 deg crosses above the base.
  const Joints crossing = degrees(45.0, 135.0);
  EXPECT_EQ(five_bar.proximal_gap(crossing), 0.0);
  verdict = five_bar.interference(crossing);
  EXPECT_EQ(verdict.state, CellState::Blocked);
}

TEST(FiveBar, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2.0 * std::numbers::pi, 1e-12);
}

TEST(FiveBar, RejectsAnInvalidRobot) {
  model::RobotModel robot = model::dextar();
  robot.geometry.distal_2 = -1.0;
  EXPECT_THROW(FiveBar{robot}, model::ModelError);
}

}  // namespace
}  // namespace fivebar::kinematics
