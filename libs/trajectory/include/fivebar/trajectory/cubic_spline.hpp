#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "fivebar/trajectory/motion.hpp"

namespace fivebar::trajectory {

/// Largest |velocity|, |acceleration| and |jerk| of each joint over some time span.
struct JointPeaks {
  Joints velocity = Joints::Zero();      ///< [rad/s]
  Joints acceleration = Joints::Zero();  ///< [rad/s^2]
  Joints jerk = Joints::Zero();          ///< [rad/s^3]

  /// Element-wise maximum with another span's peaks.
  void include(const JointPeaks& other);
};

/// One cubic of a spline: q(start + tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3, tau in [0, length].
struct CubicPiece {
  double start = 0.0;          ///< [s]
  double length = 0.0;         ///< [s]
  Joints c0 = Joints::Zero();  ///< [rad]
  Joints c1 = Joints::Zero();  ///< [rad/s]
  Joints c2 = Joints::Zero();  ///< [rad/s^2]
  Joints c3 = Joints::Zero();  ///< [rad/s^3]

  /// State at tau [s] from the start of the piece.
  JointState at(double tau) const;
  /// Time from the start [s] where the acceleration of `joint` vanishes (the interior velocity
  /// extremum), clamped to [0, length]; 0 when the acceleration is constant.
  double velocity_extremum_time(int joint) const;
  /// Exact peaks over the piece: velocity at the ends or where the (linear) acceleration
  /// vanishes, acceleration at the ends, the constant jerk.
  JointPeaks peaks() const;
};

/// C2 cubic spline in joint space through waypoints q_0..q_n, at rest at both ends: zero velocity
/// and zero acceleration (Lin, Chang and Luh, 1983; thesis 6.6.4). Those four end conditions are
/// met by two extra knots of free position: one at the middle of the first waypoint interval and
/// one at the middle of the last (for a single interval, at its thirds). The knot accelerations
/// follow from the C2 conditions as a tridiagonal system, solved in O(n).
class CubicSplineMotion : public Motion {
 public:
  /// `durations[i]` [s] is the time from waypoint i to waypoint i+1 (n = waypoints.size() - 1 of
  /// them). Throws std::invalid_argument for fewer than 2 waypoints, non-finite positions, a count
  /// mismatch or a duration that is not positive and finite.
  CubicSplineMotion(std::vector<Joints> waypoints, std::span<const double> durations);

  /// Re-times the same waypoints; allocates nothing. Same checks as the constructor; on a bad
  /// duration it throws and leaves the spline unchanged.
  void set_durations(std::span<const double> durations);

  double duration() const override { return knot_times_.back(); }
  JointState at(double t) const override;

  const std::vector<Joints>& waypoints() const { return waypoints_; }
  /// Time between consecutive waypoints [s].
  const std::vector<double>& durations() const { return durations_; }
  /// Time at which the spline passes through waypoint i [s].
  double waypoint_time(std::size_t i) const;
  /// Knot times, the two extra knots included (n + 3 of them) [s].
  const std::vector<double>& knot_times() const { return knot_times_; }
  /// The n + 2 cubics between consecutive knots.
  const std::vector<CubicPiece>& pieces() const { return pieces_; }
  /// Exact peaks over the whole motion.
  JointPeaks peaks() const;

 private:
  /// Knot times and lengths from durations_, then knot accelerations, then the pieces.
  void fit();
  /// Knot index of waypoint i.
  std::size_t knot_of_waypoint(std::size_t i) const;

  std::vector<Joints> waypoints_;
  std::vector<double> durations_;
  std::vector<double> knot_times_;
  std::vector<double> lengths_;  ///< knot interval lengths [s]
  std::vector<CubicPiece> pieces_;
  // Tridiagonal system of the interior knot accelerations (one column per joint).
  Eigen::VectorXd lower_, diagonal_, upper_;
  Eigen::MatrixX2d rhs_;
  Eigen::MatrixX2d knot_positions_, knot_accelerations_;
};

}  // namespace fivebar::trajectory
