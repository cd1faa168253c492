// Dense, independent checks of joint-space paths against a map, for the planning tests.
#pragma once

#include <cmath>

#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::test {

/// True when samples every resolution / 20 along a-b all lie in passable cells of the search range.
inline bool densely_passable(const workspace::JointMap& map, const kinematics::Joints& a,
                             const kinematics::Joints& b, bool allow_restricted) {
  const double step = map.grid().resolution() / 20.0;
  const int samples = static_cast<int>(std::ceil((b - a).norm() / step)) + 1;
  for (int s = 0; s <= samples; ++s) {
    const kinematics::Joints q = a + (b - a) * (static_cast<double>(s) / samples);
    if (!map.grid().in_search_range(q)) return false;
    const auto j1 = map.grid().unwrapped_index(q[0]);
    const auto j3 = map.grid().unwrapped_index(q[1]);
    if (!map.passable_unwrapped(j1, j3, allow_restricted)) return false;
  }
  return true;
}

}  // namespace fivebar::test
