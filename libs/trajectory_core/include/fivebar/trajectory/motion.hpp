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

/// Limits of a kinematic timing law per joint (index 0: motor 1, q1; 1: motor 2, q3), the
/// "without dynamics" set of the thesis.
struct JointLimits {
  Joints velocity = Joints::Zero();      ///< [rad/s]
  Joints acceleration = Joints::Zero();  ///< [rad/s^2]
  Joints jerk = Joints::Zero();          ///< [rad/s^3]

  JointLimits() = default;
  JointLimits(const Joints& max_velocity, const Joints& max_acceleration, const Joints& max_jerk)
      : velocity(max_velocity), acceleration(max_acceleration), jerk(max_jerk) {}
  /// The same limits on both joints.
  JointLimits(double max_velocity, double max_acceleration, double max_jerk)
      : JointLimits(Joints::Constant(max_velocity), Joints::Constant(max_acceleration),
                    Joints::Constant(max_jerk)) {}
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
