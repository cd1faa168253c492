#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/dynamics/friction.hpp"
#include "fivebar/trajectory/joint_constraints.hpp"
#include "fivebar/trajectory/joint_path.hpp"
#include "fivebar/trajectory/profile.hpp"
#include "fivebar/trajectory/ramped_timing.hpp"

namespace fivebar::trajectory {

/// The dynamics projected on a path: tau = a(s) sdd + b(s) sd^2 + v(s) sd + c(s). With
/// s_dot = sd, q_dot = q' sd and q_ddot = q' sdd + q'' sd^2, so a = M(q) q' and
/// b = M(q) q'' + c(q, q') (the Coriolis term is quadratic in the rate); the friction of the
/// motors adds v = Fv q' (viscous, linear in the rate) and c = Fc sign(q') (Coulomb, constant
/// while a joint keeps its direction; the path moves forward, sd >= 0). No gravity: the five-bar
/// is horizontal.
struct PathDynamics {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();        ///< [N m s^2 / rad]
  Eigen::Vector2d b = Eigen::Vector2d::Zero();        ///< [N m s^2 / rad^2]
  Eigen::Vector2d viscous = Eigen::Vector2d::Zero();  ///< v [N m s / rad]
  Eigen::Vector2d c = Eigen::Vector2d::Zero();        ///< [N m]
};

/// a(s), b(s), v(s), c(s) at one path point with the motors' friction (tanh smoothing of the
/// Coulomb step aside); the status says when the dynamics are undefined there.
dynamics::Result<PathDynamics> path_dynamics(const dynamics::DynamicModel& model,
                                             const PathPoint& point,
                                             const dynamics::Friction& friction = {});

/// Limits of a time-optimal parameterization, per joint (index 0: q1, 1: q3).
struct ToppLimits {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();         ///< [rad/s]
  Eigen::Vector2d acceleration = Eigen::Vector2d::Zero();     ///< [rad/s^2]
  Eigen::Vector2d torque = Eigen::Vector2d::Constant(kNone);  ///< [N m]; kNone: not constrained
  /// [rad/s^3]; kNone: not bounded (no post-smoothing)
  Eigen::Vector2d jerk = Eigen::Vector2d::Constant(kNone);

  /// Throws std::invalid_argument unless velocity and acceleration are positive and finite and
  /// torque and jerk positive (infinity allowed).
  void validate() const;
  /// True when some joint's jerk is bounded.
  bool jerk_bounded() const { return std::isfinite(jerk.minCoeff()); }
};

/// Velocity, "with dynamics" acceleration and torque of a constraint set; no jerk bound.
ToppLimits topp_limits(const JointConstraints& constraints);

/// Settings of parameterize().
struct ToppOptions {
  int intervals = 1000;         ///< grid intervals N along the path
  double sample_period = 1e-3;  ///< the result is checked at these samples [s]; 0: not checked
  bool build_motion = true;     ///< false: the profile and duration only (search loops)
  /// With a jerk bound, the jerk of the path's own bending at constant speed bounds the speed:
  /// |q'''_j| s_dot^3 <= jerk_j. A search comparing paths needs it (without it a path that bends
  /// fast at speed looks as fast as one that does not); a motion is better slowed only where its
  /// samples exceed, as it always is (the other terms of the jerk can cancel the bending's).
  bool bending_bound = false;
  /// Friction of the motors (TrajectoryPlanner gives the robot's, DynamicModel::friction): the
  /// torque limits hold for the model's torque plus this, as the drives see it (fivebar::sim's
  /// plant), and without it (friction never brakes for the plan): drive_torque, as the validator
  /// and execd's supervisor check them.
  dynamics::Friction friction;

  /// Throws std::invalid_argument for fewer than 2 intervals or a negative period.
  void validate() const;
};

/// Outcome of parameterize().
enum class ToppStatus {
  Ok,
  Infeasible,    ///< some grid point has an empty controllable set: the path cannot be followed
  Singular,      ///< the dynamics are undefined at a grid point (type-2 singular, disassembled)
  InvalidInput,  ///< bad limits or options
};

/// "ok", "infeasible", "singular", "invalid_input".
std::string_view to_string(ToppStatus status);

/// The discretized problem and its solution: grid s_i, x_i = sd^2 at s_i, u_i = sdd constant on
/// [s_i, s_{i+1}] (so x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i), constraints imposed at both ends of
/// every interval (TOPP-RA's first-order interpolation scheme).
struct ToppProfile {
  std::vector<double> s;      ///< grid, N + 1 values [rad]
  std::vector<double> x;      ///< sd^2 at the grid [rad^2/s^2]
  std::vector<double> u;      ///< sdd on each interval, N values [rad/s^2]
  std::vector<double> lower;  ///< controllable set K_i = [lower_i, upper_i] of x [rad^2/s^2]
  std::vector<double> upper;
  std::vector<double> max_x;  ///< what the velocity limits alone allow at s_i [rad^2/s^2]
  std::vector<double> time;   ///< t at s_i before any time scale [s]
};

/// How the steps of a profile's path acceleration are spread to bound the jerk: over
/// start_width and end_width at the ends (from and to rest) and over `width` elsewhere, where
/// a ramp costs no time (it is centred on its step); all 0 without a jerk bound.
struct JerkRamps {
  double start_width = 0.0;  ///< [s]
  double width = 0.0;        ///< [s]
  double end_width = 0.0;    ///< [s]

  /// What the ramps add to the profile's duration [s].
  double added_time() const { return (start_width + end_width) / 2.0; }
};

/// s(t) of a profile applied to its path: q(s(t)) from rest to rest. With a jerk bound, each
/// step of the profile's piecewise-constant s_dd is spread over a ramp centred on it (see
/// RampedTiming and jerk_ramps()); then the whole motion is slowed uniformly by time_scale (>= 1):
/// velocities scale by 1/k, accelerations and torques (no gravity) by 1/k^2, jerks by 1/k^3.
class ToppMotion : public Motion {
 public:
  /// Throws std::invalid_argument when the profile does not match the path, a ramp width is
  /// negative or the scale is below 1.
  ToppMotion(JointPath path, const ToppProfile& profile, const JerkRamps& ramps, double time_scale);

  double duration() const override;
  JointState at(double t) const override;
  /// s and its time derivatives at t.
  PathState path_state(double t) const;
  const JointPath& path() const { return path_; }
  const JerkRamps& ramps() const { return ramps_; }
  double time_scale() const { return scale_; }  ///< [-]
  /// Slows the motion uniformly by time_scale (>= 1, else std::invalid_argument), the ramped
  /// timing kept.
  void set_time_scale(double time_scale);

 private:
  JointPath path_;
  JerkRamps ramps_;
  RampedTiming timing_;
  double scale_ = 1.0;
};

/// The answer of parameterize().
struct ToppResult {
  ToppStatus status = ToppStatus::InvalidInput;
  std::string message;
  ToppProfile profile;
  double duration = 0.0;    ///< of the motion (ramps and time scale included) [s]
  double time_scale = 1.0;  ///< the uniform slow-down that removed what excess remained [-]
  std::optional<ToppMotion> motion;  ///< when ok and options.build_motion

  bool ok() const { return status == ToppStatus::Ok; }
};

/// Time-optimal parameterization of a joint path from rest to rest under joint velocity,
/// acceleration and motor torque limits, by reachability analysis (Pham and Pham 2018, TOPP-RA):
/// backward pass of the controllable sets K_N = {0}, K_i = {x : some u meets the constraints at
/// s_i and s_{i+1} and x + 2 delta u lies in K_{i+1}} (each a two-variable linear programme,
/// solved exactly by eliminating u), then the greedy forward pass from x_0 = 0 taking the largest
/// admissible u. Zero-inertia points (a_j(s) = 0) need no special case. With a jerk bound the
/// profile's acceleration steps are ramped (see ToppMotion). When sample_period > 0 the motion is
/// evaluated at those samples, as the validator will: without a jerk bound it is slowed
/// uniformly by the smallest factor that removes any excess of the discretization; with one,
/// the limits of the grid points near a sample in excess are lowered as much as a local time
/// scale would and the profile computed again (a few rounds), a uniform slow-down removing what
/// remains. Never throws.
ToppResult parameterize(const JointPath& path, const dynamics::DynamicModel& model,
                        const ToppLimits& limits, const ToppOptions& options = {});

}  // namespace fivebar::trajectory
