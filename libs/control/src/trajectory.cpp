#include "fivebar/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fivebar::control {
namespace {

/// Hermite basis: value and derivative (per unit u) of the curve with end values p0, p1 and end
/// derivatives m0, m1 (already multiplied by the segment length in time).
struct Hermite {
  Vec2 value, derivative;
};

Hermite hermite(const Vec2& p0, const Vec2& m0, const Vec2& p1, const Vec2& m1, double u) {
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2,
               h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u,
               d11 = 3 * u2 - 2 * u;
  return {h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1, d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1};
}

}  // namespace

double Trajectory::duration() const {
  return samples.empty() ? 0.0 : samples.back().t - samples.front().t;
}

Joints Trajectory::position_in_segment(std::size_t i, double u) const {
  const TrajectorySample& a = samples[i];
  const TrajectorySample& b = samples[i + 1];
  const double dt = b.t - a.t;
  return hermite(a.q, a.qd * dt, b.q, b.qd * dt, u).value;
}

Setpoint Trajectory::at(double t, std::size_t& hint) const {
  if (samples.empty()) return {};
  const double time = samples.front().t + t;
  if (samples.size() == 1 || time <= samples.front().t) {
    hint = 0;
    return {samples.front().q, samples.front().qd, samples.front().qdd};
  }
  if (time >= samples.back().t) {
    hint = samples.size() - 2;
    return {samples.back().q, samples.back().qd, samples.back().qdd};
  }
  std::size_t i = std::min(hint, samples.size() - 2);
  if (samples[i].t > time) i = 0;
  while (samples[i + 1].t < time) ++i;
  hint = i;
  const TrajectorySample& a = samples[i];
  const TrajectorySample& b = samples[i + 1];
  const double dt = b.t - a.t;
  const double u = (time - a.t) / dt;
  const Hermite h = hermite(a.q, a.qd * dt, b.q, b.qd * dt, u);
  return {h.value, h.derivative / dt, (1.0 - u) * a.qdd + u * b.qdd};
}

Trajectory sample_motion(const trajectory::Motion& motion, double period,
                         const dynamics::DynamicModel& model) {
  if (!(std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("sample_motion: period must be positive");
  }
  Trajectory out;
  const double duration = motion.duration();
  const auto steps = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  out.samples.reserve(steps + 1);
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = std::min(duration, static_cast<double>(k) * period);
    const trajectory::JointState state = motion.at(t);
    TrajectorySample s{t, state.position, state.velocity, state.acceleration, Vec2::Zero()};
    const auto effort = model.inverse(s.q, s.qd, s.qdd);
    if (effort.ok()) s.effort = effort.value;
    out.samples.push_back(s);
  }
  return out;
}

}  // namespace fivebar::control
