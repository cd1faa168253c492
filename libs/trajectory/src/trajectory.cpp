#include "fivebar/trajectory/trajectory.hpp"

#include <array>
#include <cmath>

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

}  // namespace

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
  const auto steps = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  result.trajectory.method = method;
  result.trajectory.points.reserve(steps + 1);
  for (std::size_t i = 0; i <= steps; ++i) {
    const double t = i == steps ? duration : static_cast<double>(i) * period;
    const JointState state = motion.at(t);
    const auto torque = dynamics.inverse(state.position, state.velocity, state.acceleration);
    if (!torque.ok()) {
      result.message = "dynamics undefined at t = " + std::to_string(t) + " s: " +
                       std::string(torque.message());
      result.trajectory.points.clear();
      return result;
    }
    result.trajectory.points.push_back(
        {t, state.position, state.velocity, state.acceleration, torque.value});
  }
  result.ok = true;
  return result;
}

}  // namespace fivebar::trajectory
