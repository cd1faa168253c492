#pragma once

#include <Eigen/Core>
#include <string_view>

#include "fivebar/dynamics/arm_model.hpp"
#include "fivebar/dynamics/friction.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::dynamics {

using kinematics::Joints;
using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// Why a dynamic quantity could not be computed.
enum class Status {
  Ok,
  InvalidInput,   ///< an input is NaN or infinite
  Disassembled,   ///< the distal links cannot meet: no positive assembly configuration
  Type2Singular,  ///< |sin(distal angle)| <= tolerance: passive rates and M are not defined
  SingularMass,   ///< the mass matrix is not invertible (forward dynamics only)
};

/// A short sentence for a status ("ok" for Status::Ok).
std::string_view to_string(Status status);

/// A value with the status it was computed with; `value` is meaningful only when ok().
template <class T>
struct Result {
  Status status = Status::Ok;
  T value{};

  bool ok() const { return status == Status::Ok; }
  std::string_view message() const { return to_string(status); }
};

/// Motion of the passive joints q2, q4 (relative to their proximal links) closing the chain at C.
struct PassiveMotion {
  Mat2 jacobian = Mat2::Zero();  ///< d(q2, q4)/d(q1, q3) [-]
  Vec2 velocity = Vec2::Zero();  ///< (q2_dot, q4_dot) [rad/s]
  /// (q2_ddot, q4_ddot) when the actuated accelerations are zero [rad/s^2]; in general
  /// passive acceleration = jacobian * q_ddot + acceleration_bias.
  Vec2 acceleration_bias = Vec2::Zero();
};

/// Reduced dynamics at one state: tau = mass * q_ddot + coriolis.
struct DynamicTerms {
  Mat2 mass = Mat2::Zero();      ///< M(q) [kg m^2]
  Vec2 coriolis = Vec2::Zero();  ///< c(q, q_dot), centrifugal and Coriolis [N m]
};

/// The torque along a path q(s) as a function of the path rate sd and acceleration sdd:
/// q_dot = q' sd and q_ddot = q' sdd + q'' sd^2 give tau = a sdd + b sd^2 (c is quadratic in
/// q_dot).
struct PathTorques {
  Vec2 a = Vec2::Zero();  ///< M(q) q' [N m s^2 / rad]
  Vec2 b = Vec2::Zero();  ///< M(q) q'' + c(q, q') [N m s^2 / rad^2]
};

/// Normalized model along a time-scaled path q(s), s in [0, 1], t = T s (thesis eq. 6.6-6.11).
/// Eq. 6.6: tau_j = sum_i M_ji q_ddot_i + Q_j(q, q_dot) + G_j(q).
/// Eq. 6.7: psi_j = tau_j / tau_max_j, Mbar_ji = M_ji / tau_max_j, Qbar_j = Q_j / tau_max_j,
///          Gbar_j = G_j / tau_max_j.
/// Eq. 6.8: psi_j = sum_i Mbar_ji q_ddot_i + Qbar_j + Gbar_j.
/// With q_dot = q'/T and q_ddot = q''/T^2 (Q is quadratic in q_dot):
///          psi_j = H_j / T^2 + Gbar_j,  H_j = sum_i Mbar_ji q''_i + Qbar_j(q, q')   (eq. 6.11),
/// i.e. tau = (M(q) q'' + c(q, q')) / T^2 + G. Gravity is along z here, so G = Gbar = 0.
struct NormalizedTerms {
  Mat2 mass = Mat2::Zero();         ///< Mbar: row j of M divided by tau_max_j [s^2/rad]
  Vec2 coriolis = Vec2::Zero();     ///< Qbar(q, q') = c(q, q') / tau_max, q' per unit s [s^2]
  Vec2 gravity = Vec2::Zero();      ///< Gbar = G / tau_max [-], zero for a horizontal five-bar
  Vec2 path_torque = Vec2::Zero();  ///< H = Mbar q'' + Qbar(q, q') [s^2]: psi = H / T^2 + Gbar
};

/// Reduced closed-chain dynamic model of a five-bar in the positive assembly mode
/// (thesis 2.5.7-2.5.9): the Lagrangian models of the two arms as free serial chains, reduced onto
/// the actuated joints (q1, q3) through the passive rates that keep the chain closed at C. Every
/// evaluation is const, thread-safe, returns a status and does not allocate.
class DynamicModel {
 public:
  /// Throws model::ModelError when the robot does not validate or the tolerance is not in [0, 1).
  explicit DynamicModel(model::RobotModel robot, double type2_tolerance = 1e-6);

  const kinematics::FiveBar& kinematics() const { return five_bar_; }
  const model::RobotModel& robot() const { return five_bar_.robot(); }
  /// The motors' friction of the robot description; not in inverse() or forward(), which are the
  /// rigid bodies' (the planners add it to the torque limits, the plant to its motion).
  const Friction& friction() const { return friction_; }
  /// Configurations with |sin(distal angle)| <= this are treated as type-2 singular [-].
  double type2_tolerance() const { return type2_tolerance_; }

  /// Passive joint rates and the acceleration bias at (q, q_dot).
  Result<PassiveMotion> passive_motion(const Joints& q, const Vec2& qd) const;

  /// M(q) [kg m^2], symmetric positive definite wherever it is defined.
  Result<Mat2> mass_matrix(const Joints& q) const;
  /// c(q, q_dot) [N m]: zero at rest, quadratic in q_dot.
  Result<Vec2> coriolis(const Joints& q, const Vec2& qd) const;
  /// M and c together, for a controller: tau = M u + c.
  Result<DynamicTerms> terms(const Joints& q, const Vec2& qd) const;

  /// Inverse dynamics tau = M(q) q_ddot + c(q, q_dot) [N m].
  Result<Vec2> inverse(const Joints& q, const Vec2& qd, const Vec2& qdd) const;
  /// Forward dynamics q_ddot = M(q)^-1 (tau - c(q, q_dot)) [rad/s^2].
  Result<Vec2> forward(const Joints& q, const Vec2& qd, const Vec2& tau) const;
  /// Kinetic energy of the four links and the two rotors, 0.5 q_dot^T M q_dot [J].
  Result<double> kinetic_energy(const Joints& q, const Vec2& qd) const;

  /// a(s) and b(s) at q with path derivatives dq_ds = q', d2q_ds2 = q'', without forming M: the
  /// arms' own matrices act on their rates (what a time-optimal parameterization asks at every
  /// grid point).
  Result<PathTorques> path_torques(const Joints& q, const Vec2& dq_ds, const Vec2& d2q_ds2) const;

  /// Normalized terms along a path at q with path derivatives dq_ds = q', d2q_ds2 = q'' and the
  /// torque limits tau_max (> 0) of the two motors [N m].
  Result<NormalizedTerms> normalized(const Joints& q, const Vec2& dq_ds, const Vec2& d2q_ds2,
                                     const Vec2& tau_max) const;

 private:
  /// Passive motion and the two arm states; status only when the configuration is usable.
  struct ChainState;
  Status chain_state(const Joints& q, const Vec2& qd, ChainState& state) const;
  Status dynamic_terms(const Joints& q, const Vec2& qd, DynamicTerms& terms) const;

  kinematics::FiveBar five_bar_;
  ArmModel arm_1_;
  ArmModel arm_2_;
  Friction friction_;
  double type2_tolerance_;
};

}  // namespace fivebar::dynamics
