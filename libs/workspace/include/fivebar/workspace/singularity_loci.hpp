#pragma once

#include <vector>

#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::workspace {

using kinematics::Vec2;

/// A broken line; a single point stands for an isolated singular configuration.
using Polyline = std::vector<Vec2>;

/// Singularity curves of one type, in joint space (q1, q3) [rad] on [-pi, pi]^2 and in the plane.
struct Loci {
  std::vector<Polyline> joint;      ///< [rad]
  std::vector<Polyline> cartesian;  ///< tool positions [m] (isolated joint points have none)
};

/// Type-1 (an arm extended or folded, working-mode boundaries) and type-2 (distal links aligned or
/// elbows coinciding, assembly-mode boundaries) singularity loci of the positive assembly mode.
struct SingularityLoci {
  Loci type1;
  Loci type2;
};

/// Traces the loci by marching squares at `resolution` [rad] over [-pi, pi]^2, each vertex
/// refined by bisection on the singularity measure. Throws std::invalid_argument on a bad
/// resolution (not in [0.01, 10] deg).
SingularityLoci singularity_loci(const kinematics::FiveBar& five_bar, double resolution);

}  // namespace fivebar::workspace
