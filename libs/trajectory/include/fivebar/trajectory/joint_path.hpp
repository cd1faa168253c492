#pragma once

#include <cstddef>
#include <vector>

#include "fivebar/trajectory/motion.hpp"

namespace fivebar::trajectory {

/// Position and derivatives of a joint-space path at one value of its parameter s.
struct PathPoint {
  Joints q = Joints::Zero();     ///< [rad]
  Joints dq = Joints::Zero();    ///< dq/ds [rad/rad]
  Joints ddq = Joints::Zero();   ///< d2q/ds2 [1/rad]
  Joints dddq = Joints::Zero();  ///< d3q/ds3 [1/rad^2]
};

/// A C2 path in joint space: the natural cubic spline through points q_0..q_n, parameterized by
/// the chord length (s_0 = 0, s_i - s_{i-1} = |q_i - q_{i-1}|), so |dq/ds| stays near 1. Two
/// points give the straight line. Evaluation is const, allocation free and thread-safe.
class JointPath {
 public:
  /// Throws std::invalid_argument for fewer than 2 points, a non-finite point or two consecutive
  /// points closer than 1e-12 rad.
  explicit JointPath(std::vector<Joints> points);

  /// Total chord length S [rad]; s runs over [0, S].
  double length() const { return knots_.back(); }
  /// The points the spline passes through (start first, goal last).
  const std::vector<Joints>& points() const { return points_; }
  /// Parameter of each point [rad].
  const std::vector<double>& knots() const { return knots_; }
  /// Position and derivatives at s, clamped to [0, S].
  PathPoint at(double s) const;
  /// at(s).q without the derivatives [rad].
  Joints position(double s) const { return position(piece(s)); }
  /// Largest |dq/ds| of either joint over the path, a bound used to space checks [-].
  double max_slope() const { return max_slope_; }
  /// Largest |d2q/ds2| (Euclidean, at the knots where it peaks): the curvature of the path, large
  /// where points bunch up or the path nearly turns back on itself [1/rad].
  double max_curvature() const { return max_curvature_; }

 private:
  /// Where s, clamped to [0, S], lies on the spline.
  struct Piece {
    std::size_t i = 0;  ///< from knot i to knot i + 1
    double h = 0.0;     ///< length of the piece [rad]
    double a = 0.0;     ///< weight of knot i, 1 - weight of knot i + 1 [-]
  };
  Piece piece(double s) const;
  /// piece(s), looked for from piece `from` on when s is not before it (the last piece whose first
  /// knot is at or before s).
  Piece piece(double s, std::size_t from) const;
  /// Piece i at s in it [rad].
  Piece piece_of(std::size_t i, double s) const;
  Joints position(const Piece& piece) const;
  PathPoint at(const Piece& piece) const;

  std::vector<Joints> points_;
  std::vector<double> knots_;
  std::vector<Joints> second_;  ///< d2q/ds2 at the knots (natural: zero at both ends)
  double max_slope_ = 0.0;
  double max_curvature_ = 0.0;

 public:
  /// The path evaluated at increasing s: each call looks for the piece of s from the piece of the
  /// call before, not by a search of every knot (at() and position() bit for bit, for any s).
  class Walk {
   public:
    explicit Walk(const JointPath& path) : path_(path) {}
    PathPoint at(double s) { return path_.at(next(s)); }
    Joints position(double s) { return path_.position(next(s)); }

   private:
    Piece next(double s) {
      const Piece found = path_.piece(s, piece_);
      piece_ = found.i;
      return found;
    }
    const JointPath& path_;
    std::size_t piece_ = 0;
  };
};

/// The polyline through `points` with the midpoint of every segment inserted: a spline through
/// more points strays less, a grid of velocities twice as fine.
template <class Point>
std::vector<Point> with_midpoints(const std::vector<Point>& points) {
  std::vector<Point> dense;
  dense.reserve(2 * points.size());
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    dense.push_back(points[i]);
    dense.push_back(0.5 * (points[i] + points[i + 1]));
  }
  if (!points.empty()) dense.push_back(points.back());
  return dense;
}

}  // namespace fivebar::trajectory
