#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "fivebar/dynamics/dynamic_model.hpp"
#include "fivebar/trajectory/motion.hpp"

namespace fivebar::control {

using kinematics::Joints;
using Vec2 = Eigen::Vector2d;

/// One sample of a joint trajectory, as a planner sends it.
struct TrajectorySample {
  double t = 0.0;              ///< time from the start of the trajectory [s]
  Joints q = Joints::Zero();   ///< positions (q1, q3) [rad], unwrapped
  Vec2 qd = Vec2::Zero();      ///< velocities [rad/s]
  Vec2 qdd = Vec2::Zero();     ///< accelerations [rad/s^2]
  Vec2 effort = Vec2::Zero();  ///< feed-forward torques of the planner's model [N m]
};

/// Desired state of the joints at one instant.
struct Setpoint {
  Joints q = Joints::Zero();  ///< [rad]
  Vec2 qd = Vec2::Zero();     ///< [rad/s]
  Vec2 qdd = Vec2::Zero();    ///< [rad/s^2]
};

/// Samples in time order. Between samples, positions follow the cubic Hermite curve of the two
/// end positions and velocities, accelerations are interpolated linearly.
struct Trajectory {
  std::vector<TrajectorySample> samples;

  /// Time of the last sample minus the first [s]; 0 when empty.
  double duration() const;
  /// Setpoint at time t from the first sample (clamped to the ends). `hint` is the index of the
  /// segment used last (updated), so that a forward sweep costs O(1) per call.
  Setpoint at(double t, std::size_t& hint) const;
  /// Position on the Hermite curve of segment i (samples i, i+1) at fraction u in [0, 1].
  Joints position_in_segment(std::size_t i, double u) const;
};

/// `motion` sampled every `period` [s] and at its end, the effort from `model`'s inverse
/// dynamics (zero where the model is undefined). Throws std::invalid_argument unless period > 0.
Trajectory sample_motion(const trajectory::Motion& motion, double period,
                         const dynamics::DynamicModel& model);

}  // namespace fivebar::control
