#pragma once

#include <vector>

#include "fivebar/trajectory/profile.hpp"

namespace fivebar::trajectory {

/// One step of a piecewise-constant path acceleration and the ramp that replaces it: the
/// acceleration changes by `step` linearly over [time - width / 2, time + width / 2] (width 0:
/// at once).
struct AccelerationStep {
  double time = 0.0;   ///< [s]
  double step = 0.0;   ///< [rad/s^2]
  double width = 0.0;  ///< [s], >= 0
};

/// s(t) from rest to rest whose acceleration is a sum of ramped steps: piecewise linear
/// acceleration, piecewise constant jerk, s a piecewise cubic. A ramp centred on its step keeps
/// the velocity after it unchanged and moves s by step * width^2 / 24, so a profile whose steps
/// have different widths ends short of (or past) its length: s is scaled to end exactly there.
/// Time starts when the first ramp does.
class RampedTiming {
 public:
  /// Throws std::invalid_argument for a negative or non-finite width, steps that do not bring
  /// the motion to rest (acceleration and velocity back to zero) or do not move it forward.
  RampedTiming(const std::vector<AccelerationStep>& steps, double length);

  double duration() const { return pieces_.back().time; }  ///< [s]
  /// s and its derivatives at t, at rest outside [0, duration].
  PathState at(double t) const;

 private:
  /// The state where a piece of constant jerk begins.
  struct Piece {
    double time;
    PathState state;  ///< sddd is the jerk on the piece
  };
  std::vector<Piece> pieces_;
};

/// The steps of a path acceleration u_i constant on [t_i, t_{i+1}] (t_0 = 0, from rest to
/// rest), with the first and last step ramped over start_width and end_width and every other
/// over `width`, narrowed near the ends so that no ramp begins before the first or ends after
/// the last.
std::vector<AccelerationStep> ramped_steps(const std::vector<double>& times,
                                           const std::vector<double>& accelerations,
                                           double start_width, double width, double end_width);

}  // namespace fivebar::trajectory
