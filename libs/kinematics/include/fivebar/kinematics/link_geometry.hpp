#pragma once

#include <array>

#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::kinematics {

/// A planar capsule: the segment from `start` to `end` swept by a disc of `radius`.
struct Capsule {
  Vec2 start;
  Vec2 end;
  double radius = 0.0;  ///< [m]
};

/// The four links as capsules of the robot's link width: O1A1, A1C, O2A2, A2C.
std::array<Capsule, 4> link_capsules(const Pose& pose, double link_width);

/// Surface-to-surface distance between two capsules, computed by FCL; negative values are not
/// reported (FCL gives 0 or a penetration estimate when they overlap) [m].
double fcl_distance(const Capsule& a, const Capsule& b);

/// Closed-form distance between two segments in the plane (0 when they cross) [m].
double segment_distance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1);

}  // namespace fivebar::kinematics
