#include "fivebar/trajectory/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "fivebar/trajectory/limits.hpp"

namespace fivebar::trajectory {
namespace {

constexpr std::array<std::pair<Method, std::string_view>, 7> kNames{{
    {Method::TimeOptimal, "time-optimal"},
    {Method::RandomSplines, "splines"},
    {Method::RandomSplinesFixed, "splines-fixed"},
    {Method::NlpFixed, "nlp"},
    {Method::StraightLine, "straight"},
    {Method::StraightLineSmooth, "straight-smooth"},
    {Method::CartesianPath, "cartesian"},
}};

/// Cubic Hermite basis at u in [0, 1]: weights of p0, dt v0, p1, dt v1.
std::array<double, 4> hermite_basis(double u) {
  const double u2 = u * u, u3 = u2 * u;
  return {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
}

/// Derivative of hermite_basis with respect to u.
std::array<double, 4> hermite_basis_derivative(double u) {
  const double u2 = u * u;
  return {6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u};
}

/// The Hermite curve of segment a-b with the weights `h` of hermite_basis or its derivative.
Joints hermite_combination(const TrajectoryPoint& a, const TrajectoryPoint& b,
                           const std::array<double, 4>& h) {
  const double dt = b.time - a.time;
  return h[0] * a.position + h[1] * (a.velocity * dt) + h[2] * b.position +
         h[3] * (b.velocity * dt);
}

/// The state of a point, where the trajectory is clamped.
JointState state_of(const TrajectoryPoint& p) {
  return {p.position, p.velocity, p.acceleration, Joints::Zero()};
}

}  // namespace

Joints hermite_position(const TrajectoryPoint& a, const TrajectoryPoint& b, double u) {
  return hermite_combination(a, b, hermite_basis(u));
}

JointState interpolate(const Trajectory& trajectory, double t, std::size_t& hint) {
  const auto& points = trajectory.points;
  if (points.empty()) return {};
  if (points.size() == 1 || t <= points.front().time) {
    hint = 0;
    return state_of(points.front());
  }
  if (t >= points.back().time) {
    hint = points.size() - 2;
    return state_of(points.back());
  }
  std::size_t i = std::min(hint, points.size() - 2);
  if (points[i].time > t) i = 0;
  while (points[i + 1].time < t) ++i;
  hint = i;
  const TrajectoryPoint& a = points[i];
  const TrajectoryPoint& b = points[i + 1];
  const double dt = b.time - a.time;
  const double u = (t - a.time) / dt;
  return {hermite_combination(a, b, hermite_basis(u)),
          hermite_combination(a, b, hermite_basis_derivative(u)) / dt,
          (1.0 - u) * a.acceleration + u * b.acceleration, (b.acceleration - a.acceleration) / dt};
}

std::string_view to_string(Method method) {
  for (const auto& [value, name] : kNames) {
    if (value == method) return name;
  }
  return "unknown";
}

std::optional<Method> parse_method(std::string_view name) {
  for (const auto& [value, text] : kNames) {
    if (text == name) return value;
  }
  return std::nullopt;
}

SampleResult sample(const Motion& motion, Method method, double period,
                    const dynamics::DynamicModel& dynamics) {
  SampleResult result;
  const double duration = motion.duration();
  if (!(period > 0.0) || !std::isfinite(period) || !std::isfinite(duration) || duration < 0.0) {
    result.message = "sampling needs a positive period and a finite duration";
    return result;
  }
  if (std::string problem = size_problem(duration, period, "the motion lasts"); !problem.empty()) {
    result.over_cap = true;
    result.message = std::move(problem);
    return result;
  }
  const auto steps = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  result.trajectory.method = method;
  result.trajectory.points.reserve(steps + 1);
  for (std::size_t i = 0; i <= steps; ++i) {
    const double t = i == steps ? duration : static_cast<double>(i) * period;
    const JointState state = motion.at(t);
    const auto torque = dynamics.inverse(state.position, state.velocity, state.acceleration);
    if (!torque.ok()) {
      result.message =
          "dynamics undefined at t = " + std::to_string(t) + " s: " + std::string(torque.message());
      result.trajectory.points.clear();
      return result;
    }
    result.trajectory.points.push_back(
        {t, state.position, state.velocity, state.acceleration, torque.value});
  }
  result.ok = true;
  return result;
}

Joints drive_torque(const Joints& tau, const Joints& velocity, const dynamics::Friction& friction) {
  return tau.cwiseAbs().cwiseMax((tau + friction.torque(velocity)).cwiseAbs());
}

}  // namespace fivebar::trajectory
