#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "fivebar/kinematics/link_geometry.hpp"

namespace fivebar::kinematics {
namespace {

TEST(LinkGeometry, ClosedFormProximalGapAgreesWithFcl) {
  const FiveBar five_bar(model::dextar());
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  constexpr double radius = 1e-4;  // thin capsules: FCL distance + 2 r is the axis distance
  int compared = 0;
  for (int i = 0; i < 5000; ++i) {
    const Joints q(angle(random), angle(random));
    const double gap = five_bar.proximal_gap(q);
    const Capsule proximal_1{five_bar.base(0), five_bar.elbow(0, q[0]), radius};
    const Capsule proximal_3{five_bar.base(1), five_bar.elbow(1, q[1]), radius};
    const double fcl_gap = fcl_distance(proximal_1, proximal_3);
    if (gap > 3.0 * radius) {
      EXPECT_NEAR(fcl_gap + 2.0 * radius, gap, 1e-6) << q.transpose();
      ++compared;
    } else if (gap == 0.0) {
      EXPECT_EQ(fcl_gap, 0.0) << q.transpose();
    }
  }
  EXPECT_GT(compared, 4000);
}

TEST(LinkGeometry, LinkCapsulesFollowThePose) {
  const FiveBar five_bar(model::dextar());
  const auto pose = five_bar.pose(Joints(1.8566, 1.2850));
  ASSERT_TRUE(pose);
  const auto capsules = link_capsules(*pose, five_bar.robot().interference.link_width);
  EXPECT_EQ(capsules[1].end, pose->tool);
  EXPECT_EQ(capsules[3].end, pose->tool);
  EXPECT_DOUBLE_EQ(capsules[0].radius, 0.020);
  // The distal links meet at C: their capsules touch.
  EXPECT_EQ(fcl_distance(capsules[1], capsules[3]), 0.0);
  // Far-apart proximal links: FCL's surface distance is the axis gap minus one link width.
  const double gap = five_bar.proximal_gap(Joints(1.8566, 1.2850));
  EXPECT_NEAR(fcl_distance(capsules[0], capsules[2]), gap - 0.040, 1e-6);
}

TEST(LinkGeometry, SegmentDistanceCases) {
  EXPECT_DOUBLE_EQ(segment_distance({0, 0}, {1, 0}, {0, 1}, {1, 1}), 1.0);          // parallel
  EXPECT_DOUBLE_EQ(segment_distance({0, 0}, {1, 1}, {0, 1}, {1, 0}), 0.0);          // crossing
  EXPECT_DOUBLE_EQ(segment_distance({0, 0}, {1, 0}, {2, 0}, {3, 0}), 1.0);          // collinear
  EXPECT_NEAR(segment_distance({0, 0}, {1, 0}, {0.5, 0.5}, {0.5, 2}), 0.5, 1e-15);  // T
}

}  // namespace
}  // namespace fivebar::kinematics
