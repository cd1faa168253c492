#pragma once

#include <string>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/trajectory/joint_path.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::collocation {

using kinematics::Joints;

/// A minimum-time problem for the direct method of `fivebar bench limit`, independent of the
/// planners: the same dynamic model (with its robot's motor friction) and limits, the exact
/// interference constraints (distal angle in the full range, proximal link gap, tool disc clear of
/// the obstacles) instead of the joint-space map.
struct Problem {
  const dynamics::DynamicModel* model = nullptr;
  model::ConstraintSet limits;                  ///< velocity, acceleration "with dynamics", torque
  workspace::ObstacleSet obstacles;             ///< tool disc only (links_must_clear is refused)
  Joints start = Joints::Zero();                ///< [rad], unwrapped
  Joints goal = Joints::Zero();                 ///< [rad]
  const trajectory::JointPath* path = nullptr;  ///< set: the motion must follow this path
};

/// The optimum found and how far it is from meeting every constraint.
struct Result {
  bool converged = false;  ///< SLSQP stopped on a tolerance, limits within 1e-6, goal within 1e-4
  std::string message;
  double duration = 0.0;        ///< T [s]
  double violation = 0.0;       ///< largest normalized excess over a limit at the nodes [-]
  double residual = 0.0;        ///< largest miss of the goal: position [rad], velocity / limit [-]
  double torque_between = 0.0;  ///< largest drive torque / limit between the nodes (dense) [-]
  int evaluations = 0;
  std::vector<Eigen::VectorXd> velocities;  ///< q_dot (free) or s_dot (fixed path) at the nodes
};

/// Direct single shooting with N intervals of constant joint acceleration (free path: q_ddot in
/// R^2; fixed path: s_ddot) and duration T: q_{k+1} = q_k + h q_dot_k + h^2 w_k / 2,
/// q_dot_{k+1} = q_dot_k + h w_k, h = T / N. Minimize T subject to rest at both ends, the goal,
/// velocity at the nodes, torque (and with friction the drive torque, as
/// trajectory::drive_torque) and acceleration at both ends of every interval, and on a free
/// path the interference constraints at the nodes; gradients by the chain rule through the
/// integration with local central differences. SLSQP (NLopt) from the initial guess: a duration
/// and the velocities (q_dot on a free path, s_dot on a fixed one) at N + 1 equally spaced
/// times, whose differences give the accelerations.
Result solve(const Problem& problem, int intervals, double guess_duration,
             const std::vector<Eigen::VectorXd>& guess_velocities);

/// The velocities at N + 1 equal times of a sampled trajectory (the initial guess of a free path).
std::vector<Eigen::VectorXd> velocity_guess(const trajectory::Trajectory& trajectory,
                                            int intervals);

}  // namespace fivebar::collocation
