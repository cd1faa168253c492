#include "fivebar/trajectory/joint_path.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fivebar::trajectory {

JointPath::JointPath(std::vector<Joints> points) : points_(std::move(points)) {
  const std::size_t n = points_.size();
  if (n < 2) throw std::invalid_argument("joint path: at least 2 points are needed");
  knots_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!points_[i].allFinite()) {
      throw std::invalid_argument("joint path: point " + std::to_string(i) + " is not finite");
    }
    if (i == 0) continue;
    const double chord = (points_[i] - points_[i - 1]).norm();
    if (!(chord > 1e-12)) {
      throw std::invalid_argument("joint path: points " + std::to_string(i - 1) + " and " +
                                  std::to_string(i) + " coincide");
    }
    knots_[i] = knots_[i - 1] + chord;
  }
  // Natural spline: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (slope_i -
  // slope_{i-1}), M_0 = M_n = 0, solved by the Thomas algorithm (diagonally dominant).
  second_.assign(n, Joints::Zero());
  if (n > 2) {
    std::vector<double> diagonal(n, 0.0), upper(n, 0.0);
    std::vector<Joints> rhs(n, Joints::Zero());
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double left = knots_[i] - knots_[i - 1];
      const double right = knots_[i + 1] - knots_[i];
      diagonal[i] = 2.0 * (left + right);
      upper[i] = right;
      rhs[i] = 6.0 * ((points_[i + 1] - points_[i]) / right - (points_[i] - points_[i - 1]) / left);
      if (i > 1) {
        const double factor = left / diagonal[i - 1];
        diagonal[i] -= factor * upper[i - 1];
        rhs[i] -= factor * rhs[i - 1];
      }
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      second_[i] = (rhs[i] - upper[i] * second_[i + 1]) / diagonal[i];
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = knots_[i + 1] - knots_[i];
    for (int j = 0; j < 2; ++j) {
      // q'' is linear on the piece: |q'| peaks at an end or where q'' vanishes.
      std::array<double, 3> where{knots_[i], knots_[i + 1], knots_[i]};
      const double m0 = second_[i][j], m1 = second_[i + 1][j];
      if ((m0 > 0.0) != (m1 > 0.0) && m0 != m1) where[2] = knots_[i] + h * m0 / (m0 - m1);
      for (const double s : where) max_slope_ = std::max(max_slope_, std::abs(at(s).dq[j]));
    }
  }
  for (const Joints& m : second_) max_curvature_ = std::max(max_curvature_, m.norm());
}

JointPath::Piece JointPath::piece(double s) const {
  s = std::clamp(s, 0.0, length());
  const auto upper = std::upper_bound(knots_.begin() + 1, knots_.end() - 1, s);
  return piece_of(static_cast<std::size_t>(upper - knots_.begin()) - 1, s);
}

JointPath::Piece JointPath::piece(double s, std::size_t from) const {
  const double clamped = std::clamp(s, 0.0, length());
  const std::size_t last = knots_.size() - 2;
  if (!(from <= last && knots_[from] <= clamped)) return piece(s);
  std::size_t i = from;
  while (i < last && knots_[i + 1] <= clamped) ++i;
  return piece_of(i, clamped);
}

JointPath::Piece JointPath::piece_of(std::size_t i, double s) const {
  const double h = knots_[i + 1] - knots_[i];
  return {i, h, (knots_[i + 1] - s) / h};
}

Joints JointPath::position(const Piece& piece) const {
  const auto [i, h, a] = piece;
  const double b = 1.0 - a;
  return a * points_[i] + b * points_[i + 1] +
         (h * h / 6.0) * ((a * a * a - a) * second_[i] + (b * b * b - b) * second_[i + 1]);
}

PathPoint JointPath::at(double s) const {
  return at(piece(s));
}

PathPoint JointPath::at(const Piece& where) const {
  const auto [i, h, a] = where;
  const double b = 1.0 - a;
  const Joints& m0 = second_[i];
  const Joints& m1 = second_[i + 1];
  PathPoint p;
  p.q = position(where);
  p.dq = (points_[i + 1] - points_[i]) / h +
         (h / 6.0) * ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1);
  p.ddq = a * m0 + b * m1;
  p.dddq = (m1 - m0) / h;
  return p;
}

}  // namespace fivebar::trajectory
