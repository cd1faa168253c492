#include "fivebar/kinematics/link_geometry.hpp"

#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/distance.h>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

namespace fivebar::kinematics {
namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double length_sq = ab.squaredNorm();
  const double t = length_sq > 0.0 ? std::clamp((p - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

bool segments_cross(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const double d1 = cross(a1 - a0, b0 - a0);
  const double d2 = cross(a1 - a0, b1 - a0);
  const double d3 = cross(b1 - b0, a0 - b0);
  const double d4 = cross(b1 - b0, a1 - b0);
  return ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
         ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0));
}

/// FCL capsules lie along their local z axis, centred: turn z onto the segment in the xy plane.
fcl::Transform3d capsule_pose(const Capsule& capsule) {
  const Vec2 middle = (capsule.start + capsule.end) / 2.0;
  const Vec2 direction = capsule.end - capsule.start;
  const double heading = std::atan2(direction.y(), direction.x());
  fcl::Transform3d transform = fcl::Transform3d::Identity();
  transform.translation() = fcl::Vector3d(middle.x(), middle.y(), 0.0);
  transform.linear() = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(std::numbers::pi / 2.0, Eigen::Vector3d::UnitY()))
                           .toRotationMatrix();
  return transform;
}

}  // namespace

std::array<Capsule, 4> link_capsules(const Pose& pose, double link_width) {
  const double radius = link_width / 2.0;
  return {Capsule{pose.base_1, pose.elbow_1, radius}, Capsule{pose.elbow_1, pose.tool, radius},
          Capsule{pose.base_2, pose.elbow_2, radius}, Capsule{pose.elbow_2, pose.tool, radius}};
}

double fcl_distance(const Capsule& a, const Capsule& b) {
  const fcl::Capsuled shape_a(a.radius, (a.end - a.start).norm());
  const fcl::Capsuled shape_b(b.radius, (b.end - b.start).norm());
  fcl::DistanceRequestd request;
  request.enable_signed_distance = false;
  fcl::DistanceResultd result;
  fcl::distance(&shape_a, capsule_pose(a), &shape_b, capsule_pose(b), request, result);
  return std::max(result.min_distance, 0.0);
}

double segment_distance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  if (segments_cross(a0, a1, b0, b1)) return 0.0;
  return std::min({point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1),
                   point_segment_distance(b0, a0, a1), point_segment_distance(b1, a0, a1)});
}

}  // namespace fivebar::kinematics
