#include "fivebar/trajectory/ramped_timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

/// A change at one instant: the jerk changes by `jerk`, the acceleration jumps by `jump`.
struct Event {
  double time;
  double jerk;
  double jump;
};

/// The state h seconds after `from` under constant jerk.
PathState advance(const PathState& from, double h) {
  const double j = from.sddd;
  return {from.s + h * (from.sd + h * (from.sdd / 2.0 + h * j / 6.0)),
          from.sd + h * (from.sdd + h * j / 2.0), from.sdd + h * j, j};
}

}  // namespace

RampedTiming::RampedTiming(const std::vector<AccelerationStep>& steps, double length) {
  std::vector<Event> events;
  events.reserve(2 * steps.size());
  double sum = 0.0, scale = 0.0;
  for (const AccelerationStep& step : steps) {
    if (!(step.width >= 0.0) || !std::isfinite(step.width) || !std::isfinite(step.step) ||
        !std::isfinite(step.time)) {
      throw std::invalid_argument("ramped timing: steps and widths must be finite, widths >= 0");
    }
    sum += step.step;
    scale += std::abs(step.step);
    if (step.width == 0.0) {
      events.push_back({step.time, 0.0, step.step});
    } else {
      const double jerk = step.step / step.width;
      events.push_back({step.time - step.width / 2.0, jerk, 0.0});
      events.push_back({step.time + step.width / 2.0, -jerk, 0.0});
    }
  }
  if (events.empty() || std::abs(sum) > 1e-9 * (1.0 + scale)) {
    throw std::invalid_argument("ramped timing: the steps must sum to zero (rest to rest)");
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });
  const double begin = events.front().time;
  pieces_.reserve(events.size());
  pieces_.push_back({0.0, PathState{}});
  for (const Event& event : events) {
    const double time = event.time - begin;
    Piece& last = pieces_.back();
    if (time > last.time) pieces_.push_back({time, advance(last.state, time - last.time)});
    PathState& state = pieces_.back().state;
    state.sddd += event.jerk;
    state.sdd += event.jump;
  }
  // At rest at the end: the rounding of the sums goes, and s is scaled onto the length.
  PathState& end = pieces_.back().state;
  if (!(end.s > 0.0) || !(length > 0.0)) {
    throw std::invalid_argument("ramped timing: the motion must move forward");
  }
  double fastest = 0.0;
  for (const Piece& piece : pieces_) fastest = std::max(fastest, std::abs(piece.state.sd));
  if (std::abs(end.sd) > 1e-9 * fastest) {
    throw std::invalid_argument("ramped timing: the steps do not bring the motion to rest");
  }
  const double stretch = length / end.s;
  end = {end.s, 0.0, 0.0, 0.0};
  for (Piece& piece : pieces_) {
    piece.state = {piece.state.s * stretch, piece.state.sd * stretch, piece.state.sdd * stretch,
                   piece.state.sddd * stretch};
  }
}

PathState RampedTiming::at(double t) const {
  if (t <= 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (t >= duration()) return {pieces_.back().state.s, 0.0, 0.0, 0.0};
  const auto after = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                                      [](double time, const Piece& p) { return time < p.time; });
  const Piece& piece = *std::prev(after);
  return advance(piece.state, t - piece.time);
}

std::vector<AccelerationStep> ramped_steps(const std::vector<double>& times,
                                           const std::vector<double>& accelerations,
                                           double start_width, double width, double end_width) {
  const std::size_t n = accelerations.size();
  if (times.size() != n + 1 || n == 0) {
    throw std::invalid_argument("ramped steps: one acceleration per interval between the times");
  }
  const double first = -start_width / 2.0, last = times.back() + end_width / 2.0;
  std::vector<AccelerationStep> steps;
  steps.reserve(n + 1);
  steps.push_back({times.front(), accelerations.front(), start_width});
  for (std::size_t i = 1; i < n; ++i) {
    const double t = times[i];
    const double room = 2.0 * std::min(t - first, last - t);
    steps.push_back({t, accelerations[i] - accelerations[i - 1], std::clamp(width, 0.0, room)});
  }
  steps.push_back({times.back(), -accelerations.back(), end_width});
  return steps;
}

}  // namespace fivebar::trajectory
