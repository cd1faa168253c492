#pragma once

#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::trajectory {

using kinematics::Joints;

/// Positions, velocities, accelerations and jerks of both actuated joints at one instant.
struct JointState {
  Joints position = Joints::Zero();      ///< [rad]
  Joints velocity = Joints::Zero();      ///< [rad/s]
  Joints acceleration = Joints::Zero();  ///< [rad/s^2]
  Joints jerk = Joints::Zero();          ///< [rad/s^3]
};

/// Per-joint limits of a kinematic timing law (the "without dynamics" set of the thesis).
struct JointLimits {
  double velocity = 0.0;      ///< [rad/s]
  double acceleration = 0.0;  ///< [rad/s^2]
  double jerk = 0.0;          ///< [rad/s^3]
};

/// A motion of both joints as a continuous function of time, from rest to rest: what every
/// planning method produces before it is sampled at the controller period.
class Motion {
 public:
  virtual ~Motion() = default;
  /// [s]
  virtual double duration() const = 0;
  /// State at t in [0, duration()]; times outside are clamped.
  virtual JointState at(double t) const = 0;
};

}  // namespace fivebar::trajectory
