#include "fivebar/dynamics/dynamic_model.hpp"

#include <cmath>

namespace fivebar::dynamics {
namespace {

/// z component of the 2D cross product.
double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Vectors of the closure A1 + d1 = A2 + d2. With phi_i the absolute distal angles, its time
/// derivative perp(d1) phi1_dot - perp(d2) phi2_dot = rhs solves as phi1_dot = rhs.d2 / D,
/// phi2_dot = rhs.d1 / D with D = cross(d1, d2), zero at type-2 singularities.
struct Closure {
  Vec2 r1, r2;       ///< A1 - O1, A2 - O2 [m]
  Vec2 d1, d2;       ///< C - A1, C - A2 [m]
  double det = 0.0;  ///< cross(d1, d2) [m^2]
};

}  // namespace

std::string_view to_string(Status status) {
  switch (status) {
    case Status::Ok:
      return "ok";
    case Status::InvalidInput:
      return "input is not a finite number";
    case Status::Disassembled:
      return "disassembled: the distal links cannot meet";
    case Status::Type2Singular:
      return "type-2 singular: the dynamic model is not defined";
    case Status::SingularMass:
      return "the mass matrix is not invertible";
  }
  return "unknown status";
}

struct DynamicModel::ChainState {
  PassiveMotion passive;
  double cos_q2 = 1.0, sin_q2 = 0.0;  ///< relative distal angle of arm 1
  double cos_q4 = 1.0, sin_q4 = 0.0;  ///< relative distal angle of arm 2
};

DynamicModel::DynamicModel(model::RobotModel robot, double type2_tolerance)
    : five_bar_(std::move(robot)),
      arm_1_(five_bar_.robot(), 0),
      arm_2_(five_bar_.robot(), 1),
      friction_(Friction::of(five_bar_.robot().friction)),
      type2_tolerance_(type2_tolerance) {
  if (!(type2_tolerance >= 0.0 && type2_tolerance < 1.0)) {
    throw model::ModelError("dynamics: type2_tolerance must be in [0, 1)");
  }
}

Status DynamicModel::chain_state(const Joints& q, const Vec2& qd, ChainState& state) const {
  if (!q.allFinite() || !qd.allFinite()) return Status::InvalidInput;
  const auto pose = five_bar_.pose(q);
  if (!pose) return Status::Disassembled;
  const auto& geometry = five_bar_.robot().geometry;
  Closure k{pose->elbow_1 - pose->base_1, pose->elbow_2 - pose->base_2, pose->tool - pose->elbow_1,
            pose->tool - pose->elbow_2, 0.0};
  k.det = cross(k.d1, k.d2);
  if (std::abs(k.det) <= type2_tolerance_ * geometry.distal_2 * geometry.distal_4) {
    return Status::Type2Singular;
  }
  // phi_dot = P q_dot with rhs = perp(r2) q3_dot - perp(r1) q1_dot; perp(r).d = cross(r, d).
  Mat2 phi_rates;
  phi_rates << -cross(k.r1, k.d2), cross(k.r2, k.d2), -cross(k.r1, k.d1), cross(k.r2, k.d1);
  phi_rates /= k.det;
  PassiveMotion& passive = state.passive;
  passive.jacobian = phi_rates - Mat2::Identity();
  const Vec2 phi_dot = phi_rates * qd;
  passive.velocity = phi_dot - qd;
  // Second derivative of the closure at q_ddot = 0: the elbows and distal ends accelerate
  // centripetally only, perp(d1) phi1_ddot - perp(d2) phi2_ddot = rhs2.
  const Vec2 rhs2 = qd[0] * qd[0] * k.r1 - qd[1] * qd[1] * k.r2 + phi_dot[0] * phi_dot[0] * k.d1 -
                    phi_dot[1] * phi_dot[1] * k.d2;
  passive.acceleration_bias = Vec2(rhs2.dot(k.d2), rhs2.dot(k.d1)) / k.det;

  const double scale_1 = geometry.proximal_1 * geometry.distal_2;
  const double scale_2 = geometry.proximal_3 * geometry.distal_4;
  state.cos_q2 = k.r1.dot(k.d1) / scale_1;
  state.sin_q2 = cross(k.r1, k.d1) / scale_1;
  state.cos_q4 = k.r2.dot(k.d2) / scale_2;
  state.sin_q4 = cross(k.r2, k.d2) / scale_2;
  return Status::Ok;
}

Status DynamicModel::dynamic_terms(const Joints& q, const Vec2& qd, DynamicTerms& terms) const {
  ChainState state;
  const Status status = chain_state(q, qd, state);
  if (status != Status::Ok) return status;
  const PassiveMotion& passive = state.passive;
  // W_i maps (q1_dot, q3_dot) to the rates of arm i; tau = sum_i W_i^T (M_i W_i q_ddot + bias_i).
  Mat2 w_1, w_2;
  w_1 << 1.0, 0.0, passive.jacobian.row(0);
  w_2 << 0.0, 1.0, passive.jacobian.row(1);
  const Mat2 m_1 = arm_1_.mass_matrix(state.cos_q2, state.sin_q2);
  const Mat2 m_2 = arm_2_.mass_matrix(state.cos_q4, state.sin_q4);
  const Vec2 rates_1(qd[0], passive.velocity[0]);
  const Vec2 rates_2(qd[1], passive.velocity[1]);
  const Vec2 bias_1 = m_1.col(1) * passive.acceleration_bias[0] +
                      arm_1_.coriolis(state.cos_q2, state.sin_q2, rates_1);
  const Vec2 bias_2 = m_2.col(1) * passive.acceleration_bias[1] +
                      arm_2_.coriolis(state.cos_q4, state.sin_q4, rates_2);
  terms.mass = w_1.transpose() * m_1 * w_1 + w_2.transpose() * m_2 * w_2;
  terms.mass(1, 0) = terms.mass(0, 1);  // exactly symmetric
  terms.coriolis = w_1.transpose() * bias_1 + w_2.transpose() * bias_2;
  return Status::Ok;
}

Result<PathTorques> DynamicModel::path_torques(const Joints& q, const Vec2& dq_ds,
                                               const Vec2& d2q_ds2) const {
  if (!d2q_ds2.allFinite()) return {Status::InvalidInput, {}};
  ChainState state;
  const Status status = chain_state(q, dq_ds, state);
  if (status != Status::Ok) return {status, {}};
  const PassiveMotion& passive = state.passive;
  const Mat2& jacobian = passive.jacobian;
  // Rates and accelerations of arm i, (q1, q2) or (q3, q4), per unit s and s^2.
  const Vec2 rates_1(dq_ds[0], passive.velocity[0]);
  const Vec2 rates_2(dq_ds[1], passive.velocity[1]);
  const Vec2 accelerations_1(d2q_ds2[0],
                             jacobian.row(0).dot(d2q_ds2) + passive.acceleration_bias[0]);
  const Vec2 accelerations_2(d2q_ds2[1],
                             jacobian.row(1).dot(d2q_ds2) + passive.acceleration_bias[1]);
  const Mat2 m_1 = arm_1_.mass_matrix(state.cos_q2, state.sin_q2);
  const Mat2 m_2 = arm_2_.mass_matrix(state.cos_q4, state.sin_q4);
  // W_1^T f_1 + W_2^T f_2 with W_i of dynamic_terms.
  const auto reduced = [&](const Vec2& f_1, const Vec2& f_2) {
    return Vec2(f_1[0] + jacobian(0, 0) * f_1[1] + jacobian(1, 0) * f_2[1],
                f_2[0] + jacobian(0, 1) * f_1[1] + jacobian(1, 1) * f_2[1]);
  };
  PathTorques torques;
  torques.a = reduced(m_1 * rates_1, m_2 * rates_2);
  torques.b = reduced(m_1 * accelerations_1 + arm_1_.coriolis(state.cos_q2, state.sin_q2, rates_1),
                      m_2 * accelerations_2 + arm_2_.coriolis(state.cos_q4, state.sin_q4, rates_2));
  return {Status::Ok, torques};
}

Result<PassiveMotion> DynamicModel::passive_motion(const Joints& q, const Vec2& qd) const {
  ChainState state;
  const Status status = chain_state(q, qd, state);
  return {status, state.passive};
}

Result<DynamicTerms> DynamicModel::terms(const Joints& q, const Vec2& qd) const {
  Result<DynamicTerms> result;
  result.status = dynamic_terms(q, qd, result.value);
  return result;
}

Result<Mat2> DynamicModel::mass_matrix(const Joints& q) const {
  const auto t = terms(q, Vec2::Zero());
  return {t.status, t.value.mass};
}

Result<Vec2> DynamicModel::coriolis(const Joints& q, const Vec2& qd) const {
  const auto t = terms(q, qd);
  return {t.status, t.value.coriolis};
}

Result<Vec2> DynamicModel::inverse(const Joints& q, const Vec2& qd, const Vec2& qdd) const {
  if (!qdd.allFinite()) return {Status::InvalidInput, Vec2::Zero()};
  const auto t = terms(q, qd);
  if (!t.ok()) return {t.status, Vec2::Zero()};
  return {Status::Ok, t.value.mass * qdd + t.value.coriolis};
}

Result<Vec2> DynamicModel::forward(const Joints& q, const Vec2& qd, const Vec2& tau) const {
  if (!tau.allFinite()) return {Status::InvalidInput, Vec2::Zero()};
  const auto t = terms(q, qd);
  if (!t.ok()) return {t.status, Vec2::Zero()};
  const Mat2& m = t.value.mass;
  const double det = m.determinant();
  if (!(det > 1e-14 * m.squaredNorm())) return {Status::SingularMass, Vec2::Zero()};
  const Vec2 rhs = tau - t.value.coriolis;
  return {Status::Ok,
          Vec2(m(1, 1) * rhs[0] - m(0, 1) * rhs[1], m(0, 0) * rhs[1] - m(1, 0) * rhs[0]) / det};
}

Result<double> DynamicModel::kinetic_energy(const Joints& q, const Vec2& qd) const {
  if (!qd.allFinite()) return {Status::InvalidInput, 0.0};
  const auto m = mass_matrix(q);
  if (!m.ok()) return {m.status, 0.0};
  return {Status::Ok, 0.5 * qd.dot(m.value * qd)};
}

Result<NormalizedTerms> DynamicModel::normalized(const Joints& q, const Vec2& dq_ds,
                                                 const Vec2& d2q_ds2, const Vec2& tau_max) const {
  if (!d2q_ds2.allFinite() || !tau_max.allFinite() || !(tau_max.array() > 0.0).all()) {
    return {Status::InvalidInput, {}};
  }
  const auto t = terms(q, dq_ds);
  if (!t.ok()) return {t.status, {}};
  NormalizedTerms n;
  const Vec2 inverse_limit = tau_max.cwiseInverse();
  n.mass = inverse_limit.asDiagonal() * t.value.mass;
  n.coriolis = inverse_limit.cwiseProduct(t.value.coriolis);
  n.path_torque = n.mass * d2q_ds2 + n.coriolis;
  return {Status::Ok, n};
}

}  // namespace fivebar::dynamics
