// Singularity loci: every traced point is singular by the kinematics' own measures.
#include <gtest/gtest.h>

#include <numbers>

#include "fivebar/workspace/singularity_loci.hpp"

namespace {

using namespace fivebar::workspace;
using fivebar::kinematics::FiveBar;
using fivebar::kinematics::Joints;

TEST(SingularityLoci, PointsAreSingularInJointAndCartesianSpace) {
  const FiveBar five_bar(fivebar::model::dextar());
  const auto loci = singularity_loci(five_bar, 1.0 * std::numbers::pi / 180.0);
  ASSERT_FALSE(loci.type1.joint.empty());
  ASSERT_FALSE(loci.type2.joint.empty());
  std::size_t points = 0;
  for (const auto& line : loci.type1.joint) {
    for (const Vec2& q : line) {
      const double m0 = std::abs(five_bar.type1_measure(q, 0).value_or(1.0));
      const double m1 = std::abs(five_bar.type1_measure(q, 1).value_or(1.0));
      ASSERT_LT(std::min(m0, m1), 1e-6) << q.transpose();
      ++points;
    }
  }
  EXPECT_GT(points, 500u);
  // Type 1 in the plane: an arm is extended (|C - O_i| = 0.46 m) or folded (C = O_i, DexTAR).
  const double reach = 0.46;
  for (const auto& line : loci.type1.cartesian) {
    for (const Vec2& c : line) {
      double nearest = 1e9;
      for (int arm = 0; arm < 2; ++arm) {
        const double r = (c - five_bar.base(arm)).norm();
        nearest = std::min({nearest, std::abs(r - reach), r});
      }
      ASSERT_LT(nearest, 1e-5) << c.transpose();
    }
  }
  // Type 2: distal links aligned (|A1 A2| = l2 + l4) or elbows together.
  for (const auto& line : loci.type2.joint) {
    for (const Vec2& q : line) {
      const double gap = (five_bar.elbow(1, q[1]) - five_bar.elbow(0, q[0])).norm();
      ASSERT_LT(std::min(std::abs(gap - 0.46), gap), 1e-6) << q.transpose();
    }
  }
  EXPECT_THROW(singularity_loci(five_bar, 0.0), std::invalid_argument);
}

}  // namespace
