#include "fivebar/workspace/obstacles.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace fivebar::workspace {
namespace {

/// Obstacles are prisms of this height about z = 0; every shape lies in z = 0, so 3D distances
/// are the planar ones.
constexpr double kPrismHeight = 1.0;

/// FCL's own GJK, tightened: libccd's default stops about 10 um short on convex prisms.
fcl::DistanceRequestd distance_request() {
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  return request;
}

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool finite(const Vec2& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

void require(bool ok, const std::string& what) {
  if (!ok) throw ObstacleError(what);
}

/// Rotation that turns FCL's local z axis (capsule axis) onto the planar direction `d`.
fcl::Transform3d planar_segment_pose(const Vec2& start, const Vec2& end) {
  const Vec2 middle = (start + end) / 2.0;
  const Vec2 d = end - start;
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = fcl::Vector3d(middle.x(), middle.y(), 0.0);
  if (d.squaredNorm() > 0.0) {
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                       Eigen::Vector3d(d.x(), d.y(), 0.0))
                        .toRotationMatrix();
  }
  return pose;
}

fcl::Transform3d planar_pose(const Vec2& centre, double angle) {
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = fcl::Vector3d(centre.x(), centre.y(), 0.0);
  pose.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

/// Counter-clockwise copy of a convex polygon's vertices.
std::vector<Vec2> counter_clockwise(const std::vector<Vec2>& vertices) {
  double area2 = 0.0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    area2 += cross(vertices[i], vertices[(i + 1) % vertices.size()]);
  }
  std::vector<Vec2> result = vertices;
  if (area2 < 0.0) std::reverse(result.begin(), result.end());
  return result;
}

/// Extrudes a counter-clockwise convex polygon into an FCL convex prism.
std::shared_ptr<fcl::Convexd> convex_prism(const std::vector<Vec2>& polygon) {
  const int k = static_cast<int>(polygon.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const Vec2& v : polygon) vertices->emplace_back(v.x(), v.y(), -kPrismHeight / 2.0);
  for (const Vec2& v : polygon) vertices->emplace_back(v.x(), v.y(), kPrismHeight / 2.0);
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(k);  // bottom, seen from below: clockwise in the plane
  for (int i = k - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(k);  // top
  for (int i = 0; i < k; ++i) faces->push_back(k + i);
  for (int i = 0; i < k; ++i) {  // sides
    const int j = (i + 1) % k;
    faces->insert(faces->end(), {4, i, j, k + j, k + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, k + 2, faces, false);
}

}  // namespace

void Circle::validate() const {
  require(finite(centre), "circle centre must be finite");
  require(std::isfinite(radius), "circle radius must be a finite number");
  require(radius > 0.0, "circle radius must be positive, not " + std::to_string(radius));
}

void Box::validate() const {
  require(finite(centre), "box centre must be finite");
  require(finite(size), "box size must be finite");
  require(size.x() > 0.0 && size.y() > 0.0, "box size must be positive in both directions");
  require(std::isfinite(angle), "box angle must be a finite number");
}

std::vector<Vec2> Box::corners() const {
  const Eigen::Rotation2Dd rotation(angle);
  const Vec2 h = size / 2.0;
  return {centre + rotation * Vec2(-h.x(), -h.y()), centre + rotation * Vec2(h.x(), -h.y()),
          centre + rotation * Vec2(h.x(), h.y()), centre + rotation * Vec2(-h.x(), h.y())};
}

void ConvexPolygon::validate() const {
  require(vertices.size() >= 3,
          "polygon needs at least 3 vertices, has " + std::to_string(vertices.size()));
  for (const Vec2& v : vertices) require(finite(v), "polygon vertices must be finite");
  const std::size_t k = vertices.size();
  double scale = 0.0;
  for (const Vec2& v : vertices) scale = std::max(scale, (v - vertices[0]).norm());
  require(scale > 0.0, "degenerate polygon: all vertices coincide");
  int sign = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const Vec2 a = vertices[(i + 1) % k] - vertices[i];
    const Vec2 b = vertices[(i + 2) % k] - vertices[(i + 1) % k];
    const double turn = cross(a, b);
    require(a.norm() > 1e-9 * scale, "degenerate polygon: vertex " + std::to_string((i + 1) % k) +
                                         " repeats the one before");
    require(std::abs(turn) > 1e-12 * scale * scale, "degenerate polygon: vertices " +
                                                        std::to_string(i) + ".." +
                                                        std::to_string(i + 2) + " are collinear");
    const int s = turn > 0.0 ? 1 : -1;
    require(sign == 0 || s == sign, "polygon is not convex (turns both ways)");
    sign = s;
  }
  double winding = 0.0;  // a star polygon turns one way but winds more than once
  for (std::size_t i = 0; i < k; ++i) {
    const Vec2 a = vertices[(i + 1) % k] - vertices[i];
    const Vec2 b = vertices[(i + 2) % k] - vertices[(i + 1) % k];
    winding += std::atan2(cross(a, b), a.dot(b));
  }
  require(std::abs(std::abs(winding) - 2.0 * std::numbers::pi) < 1e-6,
          "polygon is not convex (self-intersecting)");
}

void Obstacle::validate() const {
  try {
    std::visit([](const auto& s) { s.validate(); }, shape);
  } catch (const ObstacleError& error) {
    throw ObstacleError("obstacle '" + name + "': " + error.what());
  }
}

std::string ObstacleSet::count_problem(std::size_t count) {
  if (count <= kMaxObstacles) return {};
  return std::to_string(count) + " obstacles: above the cap of " + std::to_string(kMaxObstacles) +
         " obstacles (MAX_OBSTACLES)";
}

void ObstacleSet::validate() const {
  if (const std::string problem = count_problem(obstacles.size()); !problem.empty())
    throw ObstacleError(problem);
  require(std::isfinite(tool_radius) && tool_radius >= 0.0,
          "tool_radius must be a finite number >= 0");
  for (const Obstacle& obstacle : obstacles) obstacle.validate();
}

struct ObstacleField::Geometry {
  std::shared_ptr<fcl::CollisionGeometryd> shape;
  fcl::Transform3d pose;
  Vec2 centre;         ///< of the bounding circle [m]
  double bound = 0.0;  ///< bounding circle radius [m]
};

ObstacleField::ObstacleField(ObstacleSet set) : set_(std::move(set)) {
  set_.validate();
  for (const Obstacle& obstacle : set_.obstacles) {
    Geometry g;
    if (const auto* circle = std::get_if<Circle>(&obstacle.shape)) {
      g.shape = std::make_shared<fcl::Cylinderd>(circle->radius, kPrismHeight);
      g.pose = planar_pose(circle->centre, 0.0);
      g.centre = circle->centre;
      g.bound = circle->radius;
    } else if (const auto* box = std::get_if<Box>(&obstacle.shape)) {
      g.shape = std::make_shared<fcl::Boxd>(box->size.x(), box->size.y(), kPrismHeight);
      g.pose = planar_pose(box->centre, box->angle);
      g.centre = box->centre;
      g.bound = box->size.norm() / 2.0;
    } else {
      const auto& polygon = std::get<ConvexPolygon>(obstacle.shape);
      g.shape = convex_prism(counter_clockwise(polygon.vertices));
      g.pose = fcl::Transform3d::Identity();
      g.centre = Vec2::Zero();
      for (const Vec2& v : polygon.vertices) g.centre += v;
      g.centre /= static_cast<double>(polygon.vertices.size());
      for (const Vec2& v : polygon.vertices) g.bound = std::max(g.bound, (v - g.centre).norm());
    }
    geometry_.push_back(std::move(g));
  }
}

ObstacleField::~ObstacleField() = default;
ObstacleField::ObstacleField(ObstacleField&&) noexcept = default;
ObstacleField& ObstacleField::operator=(ObstacleField&&) noexcept = default;

double ObstacleField::tool_distance(const Vec2& tool, std::size_t index) const {
  const Geometry& g = geometry_.at(index);
  // FCL needs a positive sphere radius; a zero-radius tool is a point.
  const double radius = std::max(set_.tool_radius, 1e-9);
  const fcl::Sphered disc(radius);
  const fcl::DistanceRequestd request = distance_request();
  fcl::DistanceResultd result;
  fcl::distance(&disc, planar_pose(tool, 0.0), g.shape.get(), g.pose, request, result);
  return result.min_distance - (radius - set_.tool_radius);
}

std::optional<std::size_t> ObstacleField::tool_hit(const Vec2& tool) const {
  for (std::size_t i = 0; i < geometry_.size(); ++i) {
    const Geometry& g = geometry_[i];
    if ((tool - g.centre).norm() > g.bound + set_.tool_radius) continue;  // cannot touch
    if (tool_distance(tool, i) <= 0.0) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> ObstacleField::capsule_hit(const kinematics::Capsule& capsule) const {
  const double length = (capsule.end - capsule.start).norm();
  const Vec2 middle = (capsule.start + capsule.end) / 2.0;
  const fcl::Capsuled shape(capsule.radius, length);
  const fcl::Transform3d pose = planar_segment_pose(capsule.start, capsule.end);
  for (std::size_t i = 0; i < geometry_.size(); ++i) {
    const Geometry& g = geometry_[i];
    if ((middle - g.centre).norm() > g.bound + length / 2.0 + capsule.radius) continue;
    const fcl::DistanceRequestd request = distance_request();
    fcl::DistanceResultd result;
    fcl::distance(&shape, pose, g.shape.get(), g.pose, request, result);
    if (result.min_distance <= 0.0) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> ObstacleField::pose_hit(const kinematics::Pose& pose,
                                                   double link_width) const {
  if (const auto hit = tool_hit(pose.tool)) return hit;
  if (!set_.links_must_clear) return std::nullopt;
  for (const auto& capsule : kinematics::link_capsules(pose, link_width)) {
    if (const auto hit = capsule_hit(capsule)) return hit;
  }
  return std::nullopt;
}

}  // namespace fivebar::workspace
