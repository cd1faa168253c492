#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "fivebar/trajectory/cartesian_path.hpp"

namespace fivebar::trajectory {
namespace {

using model::WorkingMode;

const kinematics::FiveBar& dextar() {
  static const kinematics::FiveBar five_bar(model::dextar());
  return five_bar;
}

const JointLimits kLimits = kinematic_limits(model::dextar().planning);

TEST(CartesianPath, CirclePointsAreEquallySpacedAndClosed) {
  const Vec2 centre(0.1, 0.2);
  const auto points = circle_points(centre, 0.05, 8, 0.3);
  ASSERT_EQ(points.size(), 9u);
  EXPECT_EQ(points.front(), points.back());
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    EXPECT_NEAR((points[i] - centre).norm(), 0.05, 1e-15);
    EXPECT_NEAR((points[i + 1] - points[i]).norm(), 2 * 0.05 * std::sin(M_PI / 8), 1e-12);
  }
  EXPECT_THROW(circle_points(centre, 0.0, 8), std::invalid_argument);
  EXPECT_THROW(circle_points(centre, 0.05, 2), std::invalid_argument);
  EXPECT_THROW(circle_points(Vec2(NAN, 0), 0.05, 8), std::invalid_argument);
}

TEST(CartesianPath, PolylinePointsAreEquallySpacedAlongTheLength) {
  const std::vector<Vec2> vertices{Vec2(0, 0), Vec2(0.3, 0), Vec2(0.3, 0.1)};
  const auto points = polyline_points(vertices, 9);
  ASSERT_EQ(points.size(), 9u);
  EXPECT_EQ(points.front(), vertices.front());
  EXPECT_LT((points.back() - vertices.back()).norm(), 1e-15);
  EXPECT_LT((points[6] - Vec2(0.3, 0)).norm(), 1e-15);  // 0.3 of 0.4 m
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    // Chords are 0.05 m, except the one that cuts the corner.
    if (i != 5) {
      EXPECT_NEAR((points[i + 1] - points[i]).norm(), 0.05, 1e-12);
    }
  }
  EXPECT_THROW(polyline_points({Vec2(0, 0)}, 5), std::invalid_argument);
  EXPECT_THROW(polyline_points({Vec2(0, 0), Vec2(0, 0)}, 5), std::invalid_argument);
  EXPECT_THROW(polyline_points(vertices, 1), std::invalid_argument);
}

/// Checks a followed path: IK at every point, no mode change along the timed motions, limits,
/// NLP not slower than equal steps.
void check_followed(const CartesianPathResult& result, const std::vector<Vec2>& points,
                    WorkingMode mode) {
  ASSERT_EQ(result.status, TimingStatus::Ok) << result.message;
  ASSERT_EQ(result.waypoints.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LT((*dextar().direct(result.waypoints[i]) - points[i]).norm(), 1e-9);
    if (i > 0) {  // unwrapped: no jump of a turn between neighbours
      EXPECT_LT((result.waypoints[i] - result.waypoints[i - 1]).cwiseAbs().maxCoeff(), 1.0);
    }
  }
  for (const Motion* motion : {static_cast<const Motion*>(&*result.equal_steps.motion),
                               static_cast<const Motion*>(&*result.nlp.motion)}) {
    for (int i = 0; i <= 2000; ++i) {
      const JointState s = motion->at(motion->duration() * i / 2000);
      ASSERT_EQ(dextar().working_mode(s.position), mode) << "sample " << i;
      EXPECT_LE(s.velocity.cwiseAbs().cwiseQuotient(kLimits.velocity).maxCoeff(), 1 + 1e-6);
      EXPECT_LE(s.acceleration.cwiseAbs().cwiseQuotient(kLimits.acceleration).maxCoeff(), 1 + 1e-6);
      EXPECT_LE(s.jerk.cwiseAbs().cwiseQuotient(kLimits.jerk).maxCoeff(), 1 + 1e-6);
    }
  }
  const auto& steps = result.equal_steps.motion->durations();
  for (const double h : steps) EXPECT_NEAR(h, steps.front(), 1e-15);
  EXPECT_LE(result.nlp.motion->duration(), result.equal_steps.motion->duration() * (1 + 1e-12));
}

// "Un cercle de 150 mm" (thesis 7.2.6) read as the diameter: radius 75 mm. With the full
// interference limits the "-+" mode of DexTAR holds such a circle only beside the motors, near
// (+-0.23, -0.07) m; a 150 mm radius fits only in "++" or "--" (see the next test).
TEST(CartesianPath, FollowsA150MillimetreDiameterCircleInMinusPlus) {
  const auto points = circle_points(Vec2(-0.23, -0.07), 0.075, 24);
  const CartesianPathResult result =
      follow_cartesian_path(dextar(), points, WorkingMode::MinusPlus, kLimits);
  check_followed(result, points, WorkingMode::MinusPlus);
  // The spline between the 24 points stays within a couple of millimetres of the polygon.
  EXPECT_LT(result.nlp_deviation, 3e-3);
  EXPECT_LT(result.equal_steps_deviation, 3e-3);
  RecordProperty("equal_steps_s", std::to_string(result.equal_steps.motion->duration()));
  RecordProperty("nlp_s", std::to_string(result.nlp.motion->duration()));
}

TEST(CartesianPath, A150MillimetreRadiusCircleNeedsAnotherMode) {
  const auto points = circle_points(Vec2(0.0, 0.25), 0.15, 24);
  const CartesianPathResult minus_plus =
      follow_cartesian_path(dextar(), points, WorkingMode::MinusPlus, kLimits);
  EXPECT_EQ(minus_plus.status, TimingStatus::Unreachable);
  EXPECT_NE(minus_plus.message.find("is not free in mode -+"), std::string::npos)
      << minus_plus.message;
  const auto shifted = circle_points(Vec2(0.07, 0.22), 0.15, 24);
  check_followed(follow_cartesian_path(dextar(), shifted, WorkingMode::PlusPlus, kLimits), shifted,
                 WorkingMode::PlusPlus);
}

TEST(CartesianPath, RejectsBadRequests) {
  const std::vector<Vec2> path{Vec2(0, 0.33), Vec2(0.01, 0.33)};
  EXPECT_EQ(
      follow_cartesian_path(dextar(), {Vec2(0, 0.33)}, WorkingMode::MinusPlus, kLimits).status,
      TimingStatus::InvalidRequest);
  const auto nan = follow_cartesian_path(dextar(), {Vec2(0, 0.33), Vec2(NAN, 0.3)},
                                         WorkingMode::MinusPlus, kLimits);
  EXPECT_EQ(nan.status, TimingStatus::InvalidRequest);
  EXPECT_NE(nan.message.find("point 1 is not finite"), std::string::npos) << nan.message;
  const kinematics::FiveBar rp5ah(model::rp5ah());
  const auto mode = follow_cartesian_path(rp5ah, path, WorkingMode::PlusPlus, kLimits);
  EXPECT_EQ(mode.status, TimingStatus::InvalidRequest);
  EXPECT_NE(mode.message.find("does not work in mode ++"), std::string::npos) << mode.message;
  const auto far = follow_cartesian_path(dextar(), {Vec2(0, 0.33), Vec2(0, 0.9)},
                                         WorkingMode::MinusPlus, kLimits);
  EXPECT_EQ(far.status, TimingStatus::Unreachable);
  EXPECT_NE(far.message.find("point 1 (0.0, 900.0) mm is out of reach"), std::string::npos)
      << far.message;
  const auto bad_limits =
      follow_cartesian_path(dextar(), path, WorkingMode::MinusPlus, JointLimits{});
  EXPECT_EQ(bad_limits.status, TimingStatus::InvalidRequest);
}

}  // namespace
}  // namespace fivebar::trajectory
