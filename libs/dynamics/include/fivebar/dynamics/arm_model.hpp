#pragma once

#include <Eigen/Core>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::dynamics {

/// Lagrangian model of one arm taken alone, a free 2-link serial chain (thesis eq. 2.35-2.40):
/// coordinates (q_p, q_d), the proximal angle and the distal angle relative to the proximal link.
/// The motor rotor inertia is part of the proximal joint's diagonal term.
class ArmModel {
 public:
  /// Arm 0: links 1 and 2, coordinates (q1, q2); arm 1: links 3 and 4, coordinates (q3, q4).
  ArmModel(const model::RobotModel& robot, int arm);

  /// M(q_d) of the arm [kg m^2], given cos and sin of the relative distal angle q_d.
  Eigen::Matrix2d mass_matrix(double cos_qd, double sin_qd) const;
  /// Centrifugal and Coriolis terms F(q, q_dot) [N m], given cos and sin of q_d and the two rates.
  Eigen::Vector2d coriolis(double cos_qd, double sin_qd, const Eigen::Vector2d& rates) const;

 private:
  double proximal_term_ = 0.0;  ///< m_p |c_p|^2 + I_p + m_d l_p^2 + rotor inertia [kg m^2]
  double distal_term_ = 0.0;    ///< m_d |c_d|^2 + I_d [kg m^2]
  double coupling_x_ = 0.0;     ///< l_p m_d c_dx [kg m^2]
  double coupling_y_ = 0.0;     ///< l_p m_d c_dy [kg m^2]
};

}  // namespace fivebar::dynamics
