#include "fivebar/trajectory/cartesian_path.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "fivebar/kinematics/link_geometry.hpp"

namespace fivebar::trajectory {

std::vector<Vec2> circle_points(const Vec2& centre, double radius, int segments,
                                double start_angle) {
  if (!centre.allFinite() || !std::isfinite(radius) || !std::isfinite(start_angle)) {
    throw std::invalid_argument("circle: centre, radius and start angle must be finite");
  }
  if (radius <= 0.0) throw std::invalid_argument("circle: the radius must be positive");
  if (segments < 3) throw std::invalid_argument("circle: at least 3 segments are needed");
  std::vector<Vec2> points;
  points.reserve(static_cast<std::size_t>(segments) + 1);
  for (int i = 0; i < segments; ++i) {
    const double angle = start_angle + 2.0 * std::numbers::pi * i / segments;
    points.push_back(centre + radius * Vec2(std::cos(angle), std::sin(angle)));
  }
  points.push_back(points.front());
  return points;
}

std::vector<Vec2> polyline_points(const std::vector<Vec2>& vertices, int count) {
  if (vertices.size() < 2 || count < 2) {
    throw std::invalid_argument("polyline: at least 2 vertices and 2 points are needed");
  }
  std::vector<double> arc{0.0};  // arc length at each vertex
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      throw std::invalid_argument("polyline: vertex " + std::to_string(i) + " is not finite");
    }
    if (i > 0) arc.push_back(arc.back() + (vertices[i] - vertices[i - 1]).norm());
  }
  if (arc.back() <= 0.0) throw std::invalid_argument("polyline: its length is zero");
  std::vector<Vec2> points;
  std::size_t segment = 0;
  for (int i = 0; i < count; ++i) {
    const double s = arc.back() * i / (count - 1);
    while (segment + 2 < arc.size() && arc[segment + 1] < s) ++segment;
    const double length = arc[segment + 1] - arc[segment];
    const double u = length > 0.0 ? std::min((s - arc[segment]) / length, 1.0) : 0.0;
    points.push_back(vertices[segment] + u * (vertices[segment + 1] - vertices[segment]));
  }
  return points;
}

double path_deviation(const kinematics::FiveBar& five_bar, const Motion& motion,
                      const std::vector<Vec2>& points) {
  double worst = 0.0;
  const int samples = 50 * static_cast<int>(points.size());
  for (int i = 0; i <= samples; ++i) {
    const auto tool = five_bar.direct(motion.at(motion.duration() * i / samples).position);
    if (!tool) return std::numeric_limits<double>::infinity();
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < points.size(); ++k) {
      nearest =
          std::min(nearest, kinematics::segment_distance(*tool, *tool, points[k], points[k + 1]));
    }
    worst = std::max(worst, nearest);
  }
  return worst;
}

namespace {

std::string describe(std::size_t index, const Vec2& point) {
  char text[80];
  std::snprintf(text, sizeof text, "point %zu (%.1f, %.1f) mm", index, 1e3 * point.x(),
                1e3 * point.y());
  return text;
}

}  // namespace

CartesianWaypoints cartesian_waypoints(const kinematics::FiveBar& five_bar,
                                       const std::vector<Vec2>& points, model::WorkingMode mode) {
  CartesianWaypoints result;
  const std::string mode_name(model::to_string(mode));
  if (points.size() < 2) {
    result.message =
        "cartesian path: at least 2 points are needed, got " + std::to_string(points.size());
    return result;
  }
  if (!five_bar.robot().allows(mode)) {
    result.message =
        "cartesian path: " + five_bar.robot().name + " does not work in mode " + mode_name;
    return result;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      result.message = "cartesian path: point " + std::to_string(i) + " is not finite";
      return result;
    }
    const auto q = five_bar.inverse(points[i], mode);
    const auto reached = q ? five_bar.direct(*q) : std::nullopt;
    if (!reached || (*reached - points[i]).norm() > 1e-9) {
      result.status = TimingStatus::Unreachable;
      result.message =
          "cartesian path: " + describe(i, points[i]) + " is out of reach of mode " + mode_name;
      return result;
    }
    const kinematics::Interference verdict = five_bar.interference(*q);
    if (verdict.state != kinematics::CellState::Free) {
      result.status = TimingStatus::Unreachable;
      result.message = "cartesian path: " + describe(i, points[i]) + " is not free in mode " +
                       mode_name + " (" + std::string(kinematics::to_string(verdict.reason)) +
                       ", distal angle " +
                       std::to_string(verdict.distal_angle * 180.0 / std::numbers::pi) + " deg)";
      return result;
    }
    // Unwrap: the turn of each point closest to the previous one.
    Joints unwrapped = *q;
    if (!result.waypoints.empty()) {
      const Joints turns = ((result.waypoints.back() - unwrapped) / (2.0 * std::numbers::pi))
                               .array()
                               .round()
                               .matrix();
      unwrapped += 2.0 * std::numbers::pi * turns;
    }
    result.waypoints.push_back(unwrapped);
  }
  result.status = TimingStatus::Ok;
  return result;
}

CartesianPathResult follow_cartesian_path(const kinematics::FiveBar& five_bar,
                                          const std::vector<Vec2>& points, model::WorkingMode mode,
                                          const JointLimits& limits, const NlpOptions& options) {
  CartesianPathResult result;
  CartesianWaypoints joints = cartesian_waypoints(five_bar, points, mode);
  if (!joints.ok()) {
    result.status = joints.status;
    result.message = std::move(joints.message);
    return result;
  }
  result.waypoints = std::move(joints.waypoints);
  result.equal_steps = time_equal_steps(result.waypoints, limits);
  result.nlp = time_fixed_path(result.waypoints, limits, options);
  result.status = result.nlp.status;
  result.message = result.nlp.message;
  if (result.status != TimingStatus::Ok) return result;
  result.equal_steps_deviation = path_deviation(five_bar, *result.equal_steps.motion, points);
  result.nlp_deviation = path_deviation(five_bar, *result.nlp.motion, points);
  result.message = result.equal_steps.message + "; " + result.nlp.message;
  return result;
}

}  // namespace fivebar::trajectory
