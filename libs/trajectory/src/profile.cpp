#include "fivebar/trajectory/profile.hpp"

#include <algorithm>
#include <cmath>

namespace fivebar::trajectory {

TrapezoidProfile::TrapezoidProfile(const PathLimits& limits) : acceleration_(limits.acceleration) {
  // Distance 1: the velocity limit is reached when v^2 / a <= 1.
  const double v = limits.velocity;
  const double a = limits.acceleration;
  if (v * v / a <= 1.0) {
    accel_time_ = v / a;
    cruise_time_ = 1.0 / v - accel_time_;
    peak_velocity_ = v;
  } else {
    accel_time_ = std::sqrt(1.0 / a);
    cruise_time_ = 0.0;
    peak_velocity_ = a * accel_time_;
  }
}

PathState TrapezoidProfile::at(double t) const {
  const double total = duration();
  t = std::clamp(t, 0.0, total);
  const double a = acceleration_;
  if (t < accel_time_) return {0.5 * a * t * t, a * t, a, 0.0};
  if (t <= accel_time_ + cruise_time_) {
    return {0.5 * peak_velocity_ * accel_time_ + peak_velocity_ * (t - accel_time_), peak_velocity_,
            0.0, 0.0};
  }
  const double remaining = total - t;
  return {1.0 - 0.5 * a * remaining * remaining, a * remaining, remaining > 0.0 ? -a : 0.0, 0.0};
}

DoubleSProfile::DoubleSProfile(const PathLimits& limits) : jerk_(limits.jerk) {
  const double v = limits.velocity;
  const double a = limits.acceleration;
  const double j = limits.jerk;
  // Acceleration phase that reaches v (Biagiotti and Melchiorri, 3.4, zero end velocities).
  if (v * j >= a * a) {
    jerk_time_ = a / j;
    accel_time_ = jerk_time_ + v / a;
  } else {
    jerk_time_ = std::sqrt(v / j);
    accel_time_ = 2.0 * jerk_time_;
  }
  cruise_time_ = 1.0 / v - accel_time_;
  if (cruise_time_ < 0.0) {
    // v is not reached over a unit distance.
    cruise_time_ = 0.0;
    if (1.0 >= 2.0 * a * a * a / (j * j)) {
      jerk_time_ = a / j;
      accel_time_ = 0.5 * jerk_time_ + std::sqrt(0.25 * jerk_time_ * jerk_time_ + 1.0 / a);
    } else {
      jerk_time_ = std::cbrt(1.0 / (2.0 * j));
      accel_time_ = 2.0 * jerk_time_;
    }
  }
  peak_velocity_ = j * jerk_time_ * (accel_time_ - jerk_time_);
}

PathState DoubleSProfile::accelerating(double t) const {
  const double j = jerk_;
  const double tj = jerk_time_;
  const double ta = accel_time_;
  const double peak_a = j * tj;
  if (t < tj) return {j * t * t * t / 6.0, 0.5 * j * t * t, j * t, j};
  if (t < ta - tj) {
    return {peak_a / 6.0 * (3.0 * t * t - 3.0 * tj * t + tj * tj), peak_a * (t - 0.5 * tj), peak_a,
            0.0};
  }
  const double left = ta - t;
  return {peak_velocity_ * (t - 0.5 * ta) + j * left * left * left / 6.0,
          peak_velocity_ - 0.5 * j * left * left, j * left, -j};
}

PathState DoubleSProfile::at(double t) const {
  const double total = duration();
  t = std::clamp(t, 0.0, total);
  if (t <= accel_time_) return accelerating(t);
  if (t <= accel_time_ + cruise_time_) {
    return {peak_velocity_ * (t - 0.5 * accel_time_), peak_velocity_, 0.0, 0.0};
  }
  // Deceleration mirrors acceleration: s(t) = 1 - s_acc(T - t).
  const PathState mirror = accelerating(total - t);
  return {1.0 - mirror.s, mirror.sd, -mirror.sdd, mirror.sddd};
}

}  // namespace fivebar::trajectory
