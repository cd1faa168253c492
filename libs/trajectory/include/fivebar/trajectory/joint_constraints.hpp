#pragma once

#include <Eigen/Core>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::trajectory {

/// A constraint set with a limit per joint (index 0: motor 1, q1; 1: motor 2, q3): the robot's
/// set (the same on both joints) with a request's per-joint limits in it. Every limit positive.
struct JointConstraints {
  Eigen::Vector2d max_velocity = Eigen::Vector2d::Zero();                ///< [rad/s]
  Eigen::Vector2d max_acceleration_kinematic = Eigen::Vector2d::Zero();  ///< [rad/s^2]
  Eigen::Vector2d max_acceleration_dynamic = Eigen::Vector2d::Zero();    ///< [rad/s^2]
  Eigen::Vector2d max_jerk = Eigen::Vector2d::Zero();                    ///< [rad/s^3]
  Eigen::Vector2d max_torque = Eigen::Vector2d::Zero();                  ///< [N m]

  JointConstraints() = default;
  /// Both joints held to `set` (a robot's set converts implicitly).
  JointConstraints(const model::ConstraintSet& set)
      : max_velocity(Eigen::Vector2d::Constant(set.max_velocity)),
        max_acceleration_kinematic(Eigen::Vector2d::Constant(set.max_acceleration_kinematic)),
        max_acceleration_dynamic(Eigen::Vector2d::Constant(set.max_acceleration_dynamic)),
        max_jerk(Eigen::Vector2d::Constant(set.max_jerk)),
        max_torque(Eigen::Vector2d::Constant(set.max_torque)) {}
};

}  // namespace fivebar::trajectory
