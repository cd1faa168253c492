#pragma once

namespace fivebar::trajectory {

/// Path parameter and its derivatives at one instant: s in [0, 1], rates per second.
struct PathState {
  double s = 0.0;
  double sd = 0.0;    ///< [1/s]
  double sdd = 0.0;   ///< [1/s^2]
  double sddd = 0.0;  ///< [1/s^3]
};

/// Limits on the path parameter s (already divided by the longest joint displacement).
struct PathLimits {
  double velocity = 0.0;      ///< [1/s]
  double acceleration = 0.0;  ///< [1/s^2]
  double jerk = 0.0;          ///< [1/s^3], used by the smoothed profile only
};

/// Minimum-time rest-to-rest motion of s from 0 to 1 with bang-bang acceleration (trapezoidal
/// velocity): acceleration, cruise (when the velocity limit is reached) and deceleration phases.
class TrapezoidProfile {
 public:
  /// Limits must be positive and finite (validated by the caller).
  explicit TrapezoidProfile(const PathLimits& limits);
  double duration() const { return 2.0 * accel_time_ + cruise_time_; }
  double accel_time() const { return accel_time_; }
  double cruise_time() const { return cruise_time_; }
  double peak_velocity() const { return peak_velocity_; }
  /// State at t, clamped to [0, duration].
  PathState at(double t) const;

 private:
  double acceleration_;
  double accel_time_;
  double cruise_time_;
  double peak_velocity_;
};

/// Minimum-time rest-to-rest motion of s from 0 to 1 with bounded jerk (smoothed trapezoid,
/// double-S): continuous acceleration, seven phases at most, symmetric.
class DoubleSProfile {
 public:
  explicit DoubleSProfile(const PathLimits& limits);
  double duration() const { return 2.0 * accel_time_ + cruise_time_; }
  double jerk_time() const { return jerk_time_; }
  double accel_time() const { return accel_time_; }
  double cruise_time() const { return cruise_time_; }
  double peak_velocity() const { return peak_velocity_; }
  double peak_acceleration() const { return jerk_ * jerk_time_; }
  PathState at(double t) const;

 private:
  /// The acceleration phase alone, t in [0, accel_time].
  PathState accelerating(double t) const;

  double jerk_;
  double jerk_time_;
  double accel_time_;
  double cruise_time_;
  double peak_velocity_;
};

}  // namespace fivebar::trajectory
