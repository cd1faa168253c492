// Closed-form planar distances to the obstacle shapes, independent of FCL, for the tests.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::test {

using workspace::Vec2;

inline double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

inline double point_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

/// Distance from a point to a convex polygon, 0 inside.
inline double point_polygon(const Vec2& p, const std::vector<Vec2>& v) {
  bool inside_left = true;
  bool inside_right = true;
  double distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    const double side = cross2(b - a, p - a);
    inside_left = inside_left && side >= 0.0;
    inside_right = inside_right && side <= 0.0;
    distance = std::min(distance, point_segment(p, a, b));
  }
  return inside_left || inside_right ? 0.0 : distance;
}

/// Distance from a point to an obstacle's shape, 0 inside [m].
inline double point_obstacle(const Vec2& p, const workspace::Obstacle& obstacle) {
  if (const auto* c = std::get_if<workspace::Circle>(&obstacle.shape)) {
    return std::max((p - c->centre).norm() - c->radius, 0.0);
  }
  if (const auto* b = std::get_if<workspace::Box>(&obstacle.shape)) {
    const Vec2 local = Eigen::Rotation2Dd(-b->angle) * (p - b->centre);
    const Vec2 outside = (local.cwiseAbs() - b->size / 2.0).cwiseMax(0.0);
    return outside.norm();
  }
  return point_polygon(p, std::get<workspace::ConvexPolygon>(obstacle.shape).vertices);
}

}  // namespace fivebar::test
