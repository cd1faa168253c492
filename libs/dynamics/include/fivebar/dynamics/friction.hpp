#pragma once

#include <Eigen/Core>
#include <cmath>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::dynamics {

/// Joint friction of both motors: viscous plus Coulomb, the Coulomb step smoothed by a tanh so
/// that an integrator and a compensator see a continuous function of the rate.
struct Friction {
  Eigen::Vector2d viscous = Eigen::Vector2d::Zero();  ///< [N m s/rad]
  Eigen::Vector2d coulomb = Eigen::Vector2d::Zero();  ///< [N m]
  double coulomb_velocity = 0.01;  ///< the Coulomb torque is Fc tanh(qd / this) [rad/s]

  /// The friction a robot description gives its motors.
  static Friction of(const model::MotorFriction& motors) {
    return {Eigen::Vector2d(motors.viscous[0], motors.viscous[1]),
            Eigen::Vector2d(motors.coulomb[0], motors.coulomb[1]), motors.coulomb_velocity};
  }

  /// True when every coefficient is finite and >= 0 and coulomb_velocity > 0.
  bool valid() const {
    return viscous.allFinite() && coulomb.allFinite() && (viscous.array() >= 0.0).all() &&
           (coulomb.array() >= 0.0).all() && std::isfinite(coulomb_velocity) &&
           coulomb_velocity > 0.0;
  }

  /// True when some coefficient is not zero.
  bool any() const { return (viscous.array() != 0.0).any() || (coulomb.array() != 0.0).any(); }

  /// Friction torque at joint rates qd, opposing the motion [N m].
  Eigen::Vector2d torque(const Eigen::Vector2d& qd) const {
    Eigen::Vector2d tau;
    for (int j = 0; j < 2; ++j) {
      tau[j] = viscous[j] * qd[j] + coulomb[j] * std::tanh(qd[j] / coulomb_velocity);
    }
    return tau;
  }
};

}  // namespace fivebar::dynamics
