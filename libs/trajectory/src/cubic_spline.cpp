#include "fivebar/trajectory/cubic_spline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fivebar::trajectory {

void JointPeaks::include(const JointPeaks& other) {
  velocity = velocity.cwiseMax(other.velocity);
  acceleration = acceleration.cwiseMax(other.acceleration);
  jerk = jerk.cwiseMax(other.jerk);
}

JointState CubicPiece::at(double tau) const {
  return {c0 + tau * (c1 + tau * (c2 + tau * c3)), c1 + tau * (2.0 * c2 + 3.0 * tau * c3),
          2.0 * c2 + 6.0 * tau * c3, 6.0 * c3};
}

double CubicPiece::velocity_extremum_time(int joint) const {
  if (c3[joint] == 0.0) return 0.0;
  return std::clamp(-c2[joint] / (3.0 * c3[joint]), 0.0, length);
}

JointPeaks CubicPiece::peaks() const {
  JointPeaks peaks;
  const JointState begin = at(0.0);
  const JointState end = at(length);
  for (int joint = 0; joint < 2; ++joint) {
    const double inside = at(velocity_extremum_time(joint)).velocity[joint];
    peaks.velocity[joint] = std::max(
        {std::abs(begin.velocity[joint]), std::abs(end.velocity[joint]), std::abs(inside)});
    peaks.acceleration[joint] =
        std::max(std::abs(begin.acceleration[joint]), std::abs(end.acceleration[joint]));
    peaks.jerk[joint] = std::abs(begin.jerk[joint]);
  }
  return peaks;
}

namespace {

void check_durations(std::span<const double> durations, std::size_t expected) {
  if (durations.size() != expected) {
    throw std::invalid_argument("cubic spline: " + std::to_string(expected + 1) +
                                " waypoints need " + std::to_string(expected) +
                                " interval durations, got " + std::to_string(durations.size()));
  }
  for (std::size_t i = 0; i < durations.size(); ++i) {
    if (!std::isfinite(durations[i]) || durations[i] <= 0.0) {
      throw std::invalid_argument("cubic spline: interval duration " + std::to_string(i) +
                                  " must be positive and finite, got " +
                                  std::to_string(durations[i]));
    }
  }
}

}  // namespace

CubicSplineMotion::CubicSplineMotion(std::vector<Joints> waypoints,
                                     std::span<const double> durations)
    : waypoints_(std::move(waypoints)) {
  if (waypoints_.size() < 2) {
    throw std::invalid_argument("cubic spline: at least 2 waypoints are needed, got " +
                                std::to_string(waypoints_.size()));
  }
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    if (!waypoints_[i].allFinite()) {
      throw std::invalid_argument("cubic spline: waypoint " + std::to_string(i) + " is not finite");
    }
  }
  const std::size_t intervals = waypoints_.size() - 1;
  check_durations(durations, intervals);
  const std::size_t pieces = intervals + 2;
  durations_.assign(durations.begin(), durations.end());
  knot_times_.resize(pieces + 1);
  lengths_.resize(pieces);
  pieces_.resize(pieces);
  lower_.resize(pieces - 1);
  diagonal_.resize(pieces - 1);
  upper_.resize(pieces - 1);
  rhs_.resize(pieces - 1, 2);
  knot_positions_.resize(pieces + 1, 2);
  knot_accelerations_.resize(pieces + 1, 2);
  fit();
}

void CubicSplineMotion::set_durations(std::span<const double> durations) {
  check_durations(durations, durations_.size());
  std::copy(durations.begin(), durations.end(), durations_.begin());
  fit();
}

std::size_t CubicSplineMotion::knot_of_waypoint(std::size_t i) const {
  if (i == 0) return 0;
  return i + 1 == waypoints_.size() ? pieces_.size() : i + 1;
}

double CubicSplineMotion::waypoint_time(std::size_t i) const {
  return knot_times_.at(knot_of_waypoint(i));
}

void CubicSplineMotion::fit() {
  const std::size_t n = durations_.size();
  const std::size_t m = pieces_.size();  // n + 2
  // Knot intervals: the extra knots split the first and the last waypoint intervals.
  if (n == 1) {
    std::fill(lengths_.begin(), lengths_.end(), durations_[0] / 3.0);
  } else {
    lengths_[0] = lengths_[1] = 0.5 * durations_[0];
    for (std::size_t i = 1; i + 1 < n; ++i) lengths_[i + 1] = durations_[i];
    lengths_[m - 2] = lengths_[m - 1] = 0.5 * durations_[n - 1];
  }
  knot_times_[0] = 0.0;
  for (std::size_t k = 0; k < m; ++k) knot_times_[k + 1] = knot_times_[k] + lengths_[k];
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    knot_positions_.row(knot_of_waypoint(i)) = waypoints_[i].transpose();
  }

  // Unknowns: knot accelerations M_1..M_{m-1} (M_0 = M_m = 0). Row k is velocity continuity at
  // knot k: h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} + sum_j w_kj y_j = 0. The free
  // positions follow from zero end velocities: y_1 = y_0 + h_0^2 M_1 / 6 and
  // y_{m-1} = y_m + h_{m-1}^2 M_{m-1} / 6, which keeps the system tridiagonal.
  const auto free_offset = [&](std::size_t j) -> double {
    if (j == 1) return lengths_[0] * lengths_[0] / 6.0;
    if (j == m - 1) return lengths_[m - 1] * lengths_[m - 1] / 6.0;
    return 0.0;
  };
  const auto anchor = [&](std::size_t j) -> Eigen::RowVector2d {
    if (j == 1) return knot_positions_.row(0);
    if (j == m - 1) return knot_positions_.row(m);
    return knot_positions_.row(j);
  };
  for (std::size_t k = 1; k < m; ++k) {
    const double left = lengths_[k - 1];
    const double right = lengths_[k];
    double coefficient[3] = {left, 2.0 * (left + right), right};  // of M_{k-1}, M_k, M_{k+1}
    const double weight[3] = {-6.0 / left, 6.0 / left + 6.0 / right, -6.0 / right};
    Eigen::RowVector2d rhs = Eigen::RowVector2d::Zero();
    for (int offset = 0; offset < 3; ++offset) {
      const std::size_t j = k - 1 + static_cast<std::size_t>(offset);
      coefficient[offset] += weight[offset] * free_offset(j);
      rhs -= weight[offset] * anchor(j);
    }
    const std::size_t row = k - 1;
    lower_[row] = coefficient[0];
    diagonal_[row] = coefficient[1];
    upper_[row] = coefficient[2];
    rhs_.row(row) = rhs;
  }
  // Thomas algorithm: the matrix is diagonally dominant (the split intervals are equal), so no
  // pivoting is needed.
  const Eigen::Index size = diagonal_.size();
  for (Eigen::Index row = 1; row < size; ++row) {
    const double factor = lower_[row] / diagonal_[row - 1];
    diagonal_[row] -= factor * upper_[row - 1];
    rhs_.row(row) -= factor * rhs_.row(row - 1);
  }
  knot_accelerations_.row(0).setZero();
  knot_accelerations_.row(m).setZero();
  knot_accelerations_.row(size) = rhs_.row(size - 1) / diagonal_[size - 1];
  for (Eigen::Index row = size - 2; row >= 0; --row) {
    knot_accelerations_.row(row + 1) =
        (rhs_.row(row) - upper_[row] * knot_accelerations_.row(row + 2)) / diagonal_[row];
  }
  for (const std::size_t j : {std::size_t{1}, m - 1}) {
    knot_positions_.row(j) = anchor(j) + free_offset(j) * knot_accelerations_.row(j);
  }

  for (std::size_t k = 0; k < m; ++k) {
    const double h = lengths_[k];
    const Joints y0 = knot_positions_.row(k).transpose();
    const Joints y1 = knot_positions_.row(k + 1).transpose();
    const Joints m0 = knot_accelerations_.row(k).transpose();
    const Joints m1 = knot_accelerations_.row(k + 1).transpose();
    CubicPiece& piece = pieces_[k];
    piece.start = knot_times_[k];
    piece.length = h;
    piece.c0 = y0;
    piece.c1 = (y1 - y0) / h - h * (2.0 * m0 + m1) / 6.0;
    piece.c2 = 0.5 * m0;
    piece.c3 = (m1 - m0) / (6.0 * h);
  }
}

JointState CubicSplineMotion::at(double t) const {
  t = std::clamp(t, 0.0, duration());
  // Interior knots at or before t give the piece index.
  const auto interior_begin = knot_times_.begin() + 1;
  const auto k = static_cast<std::size_t>(
      std::upper_bound(interior_begin, knot_times_.end() - 1, t) - interior_begin);
  return pieces_[k].at(t - pieces_[k].start);
}

JointPeaks CubicSplineMotion::peaks() const {
  JointPeaks peaks;
  for (const CubicPiece& piece : pieces_) peaks.include(piece.peaks());
  return peaks;
}

}  // namespace fivebar::trajectory
