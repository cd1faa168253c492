#include "fivebar/dynamics/arm_model.hpp"

namespace fivebar::dynamics {

ArmModel::ArmModel(const model::RobotModel& robot, int arm) {
  const model::LinkDynamics& proximal = robot.links[arm == 0 ? 0 : 2];
  const model::LinkDynamics& distal = robot.links[arm == 0 ? 1 : 3];
  const double lp = robot.proximal(arm);
  proximal_term_ =
      proximal.mass * (proximal.com_x * proximal.com_x + proximal.com_y * proximal.com_y) +
      proximal.inertia_zz + distal.mass * lp * lp + robot.rotor_inertia;
  distal_term_ =
      distal.mass * (distal.com_x * distal.com_x + distal.com_y * distal.com_y) + distal.inertia_zz;
  coupling_x_ = lp * distal.mass * distal.com_x;
  coupling_y_ = lp * distal.mass * distal.com_y;
}

Eigen::Matrix2d ArmModel::mass_matrix(double cos_qd, double sin_qd) const {
  const double coupling = coupling_x_ * cos_qd - coupling_y_ * sin_qd;
  Eigen::Matrix2d m;
  m << proximal_term_ + distal_term_ + 2.0 * coupling, distal_term_ + coupling,
      distal_term_ + coupling, distal_term_;
  return m;
}

Eigen::Vector2d ArmModel::coriolis(double cos_qd, double sin_qd,
                                   const Eigen::Vector2d& rates) const {
  // h = -dM12/dq_d = -(1/2) dM11/dq_d.
  const double h = coupling_x_ * sin_qd + coupling_y_ * cos_qd;
  return {-h * rates[1] * (2.0 * rates[0] + rates[1]), h * rates[0] * rates[0]};
}

}  // namespace fivebar::dynamics
