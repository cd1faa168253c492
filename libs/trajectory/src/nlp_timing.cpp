#include "fivebar/trajectory/nlp_timing.hpp"

#include "fivebar/trajectory/profile.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace fivebar::trajectory {

std::string_view to_string(TimingStatus status) {
  switch (status) {
    case TimingStatus::Ok:
      return "ok";
    case TimingStatus::InvalidRequest:
      return "invalid_request";
    case TimingStatus::Unreachable:
      return "unreachable";
  }
  return "internal_error";
}

JointLimits kinematic_limits(const JointConstraints& constraints) {
  return {constraints.max_velocity, constraints.max_acceleration_kinematic, constraints.max_jerk};
}

void NlpOptions::validate() const {
  if (max_evaluations <= 0) {
    throw std::invalid_argument("nlp timing: max_evaluations must be positive");
  }
  if (!std::isfinite(relative_tolerance) || relative_tolerance <= 0.0) {
    throw std::invalid_argument("nlp timing: relative_tolerance must be positive");
  }
}

double feasible_time_scale(const JointPeaks& peaks, const JointLimits& limits) {
  double scale = 0.0;
  for (int joint = 0; joint < 2; ++joint) {
    scale = std::max({scale, peaks.velocity[joint] / limits.velocity[joint],
                      std::sqrt(peaks.acceleration[joint] / limits.acceleration[joint]),
                      std::cbrt(peaks.jerk[joint] / limits.jerk[joint])});
  }
  return scale;
}

namespace {

/// Relative margin kept below the limits so that rounding never puts a peak above them.
constexpr double kScaleMargin = 1e-12;

/// Empty when the request is sound, else what is wrong with it.
std::string check_request(const std::vector<Joints>& waypoints, const JointLimits& limits) {
  if (waypoints.size() < 2) {
    return "at least 2 waypoints are needed, got " + std::to_string(waypoints.size());
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!waypoints[i].allFinite()) return "waypoint " + std::to_string(i) + " is not finite";
  }
  for (const Joints& limit : {limits.velocity, limits.acceleration, limits.jerk}) {
    if (!limit.allFinite() || (limit.array() <= 0.0).any()) {
      return "velocity, acceleration and jerk limits must be positive and finite";
    }
  }
  const bool moves = std::any_of(waypoints.begin(), waypoints.end(),
                                 [&](const Joints& q) { return q != waypoints.front(); });
  if (!moves) return "all waypoints are the same configuration: there is no motion to time";
  return {};
}

/// Re-times the spline with the durations scaled so that the binding limit is just reached.
void scale_to_limits(CubicSplineMotion& spline, std::vector<double>& durations,
                     const JointLimits& limits) {
  const double scale = feasible_time_scale(spline.peaks(), limits) * (1.0 + kScaleMargin);
  for (double& h : durations) h *= scale;
  spline.set_durations(durations);
}

/// Number of normalized constraints of a spline with `pieces` pieces (see constraint_values).
std::size_t constraint_count(std::size_t pieces) {
  return 8 * pieces - 4;
}

/// Constraints g <= 0 of both joints, normalized by the limits: |v| at each interior knot and
/// where the acceleration of each piece vanishes, |a| at each interior knot, |jerk| per piece.
void constraint_values(const CubicSplineMotion& spline, const JointLimits& limits, double* out) {
  const auto& pieces = spline.pieces();
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const CubicPiece& piece = pieces[k];
    const JointState start = piece.at(0.0);
    for (int joint = 0; joint < 2; ++joint) {
      const double extremum = piece.at(piece.velocity_extremum_time(joint)).velocity[joint];
      *out++ = std::abs(extremum) / limits.velocity[joint] - 1.0;
      *out++ = std::abs(start.jerk[joint]) / limits.jerk[joint] - 1.0;
      if (k == 0) continue;  // the start knot is at rest
      *out++ = std::abs(start.velocity[joint]) / limits.velocity[joint] - 1.0;
      *out++ = std::abs(start.acceleration[joint]) / limits.acceleration[joint] - 1.0;
    }
  }
}

/// The optimizer's view: variables x_i = h_i / start_i (about 1), a spline re-timed in place.
struct Problem {
  CubicSplineMotion spline;
  JointLimits limits;
  std::vector<double> start;  ///< feasible starting durations [s]
  double lower = 1e-3;        ///< bound on x
  std::vector<double> upper;  ///< bound on x: no interval longer than the whole start
  std::vector<double> durations;
  std::vector<double> plus, minus;  ///< constraint values at x +- a step

  /// Re-times the spline at x (clamped into the bounds, so it always is a valid spline).
  void retime(const double* x) {
    for (std::size_t i = 0; i < start.size(); ++i) {
      const double xi = std::isfinite(x[i]) ? std::clamp(x[i], lower, upper[i]) : 1.0;
      durations[i] = start[i] * xi;
    }
    spline.set_durations(durations);
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto& problem = *static_cast<const Problem*>(data);
  double sum = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    sum += problem.start[i] * x[i];
    if (grad != nullptr) grad[i] = problem.start[i];
  }
  return sum;
}

/// Constraint values and, for SLSQP, their central-difference gradient (row-major, m x n).
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) {
  auto& problem = *static_cast<Problem*>(data);
  problem.retime(x);
  constraint_values(problem.spline, problem.limits, result);
  if (grad == nullptr) return;
  std::vector<double> shifted(x, x + n);
  for (unsigned i = 0; i < n; ++i) {
    const double step = 1e-6 * std::max(x[i], problem.lower);
    shifted[i] = x[i] + step;
    problem.retime(shifted.data());
    constraint_values(problem.spline, problem.limits, problem.plus.data());
    shifted[i] = x[i] - step;
    problem.retime(shifted.data());
    constraint_values(problem.spline, problem.limits, problem.minus.data());
    shifted[i] = x[i];
    for (unsigned r = 0; r < m; ++r) {
      grad[r * n + i] = (problem.plus[r] - problem.minus[r]) / (2.0 * step);
    }
  }
  problem.retime(x);
}

std::string seconds(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f s", value);
  return text;
}

TimingResult invalid(std::string message) {
  TimingResult result;
  result.message = std::move(message);
  return result;
}

/// Durations proportional to the largest joint step of each interval (a floor keeps them positive).
std::vector<double> chord_durations(const std::vector<Joints>& waypoints) {
  std::vector<double> durations;
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    durations.push_back((waypoints[i] - waypoints[i - 1]).cwiseAbs().maxCoeff());
  }
  const double floor = 1e-3 * *std::max_element(durations.begin(), durations.end());
  for (double& h : durations) h = std::max(h, floor);
  return durations;
}

/// Durations that run along the path length (the sum of the largest joint steps) with the
/// rest-to-rest jerk-limited profile of the straight line at the smaller joint's limits: short
/// steps cruising, long ones where the motion starts and stops. Often close to the optimum (a
/// start of the optimizer, which scales its result onto each joint's limits).
std::vector<double> profile_durations(const std::vector<Joints>& waypoints,
                                      const JointLimits& limits) {
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    arc.push_back(arc.back() + (waypoints[i] - waypoints[i - 1]).cwiseAbs().maxCoeff());
  }
  const double length = arc.back();
  const DoubleSProfile profile({limits.velocity.minCoeff() / length,
                                limits.acceleration.minCoeff() / length,
                                limits.jerk.minCoeff() / length});
  // Time at which the profile reaches each waypoint's share of the length (s is monotonic).
  std::vector<double> times;
  for (const double s : arc) {
    double low = 0.0;
    double high = profile.duration();
    for (int i = 0; i < 60; ++i) {
      const double middle = 0.5 * (low + high);
      (profile.at(middle).s < s / length ? low : high) = middle;
    }
    times.push_back(0.5 * (low + high));
  }
  std::vector<double> durations;
  for (std::size_t i = 1; i < times.size(); ++i) {
    durations.push_back(std::max(times[i] - times[i - 1], 1e-6 * profile.duration()));
  }
  return durations;
}

/// Spline through the waypoints with equal steps, scaled to the limits (request checked).
CubicSplineMotion equal_steps(const std::vector<Joints>& waypoints, const JointLimits& limits) {
  std::vector<double> durations(waypoints.size() - 1, 1.0);
  CubicSplineMotion spline(waypoints, durations);
  scale_to_limits(spline, durations, limits);
  return spline;
}

/// Rounds stop when one gains less than this fraction of the duration.
constexpr double kRoundGain = 1e-9;

/// One run of the optimizer from a feasible spline.
struct Round {
  CubicSplineMotion spline;  ///< the optimizer's point, scaled onto the limits
  int evaluations = 0;
  std::string outcome;  ///< NLopt's verdict
  double excess = 0.0;  ///< how far the raw point was beyond the limits, as a time scale - 1
};

Round optimize_once(const CubicSplineMotion& start, const JointLimits& limits,
                    const NlpOptions& options, int budget) {
  const std::size_t n = start.durations().size();
  Problem problem{start, limits, start.durations(), 1e-3, {}, start.durations(), {}, {}};
  for (const double h : problem.start) problem.upper.push_back(start.duration() / h);
  const std::size_t m = constraint_count(start.pieces().size());
  problem.plus.resize(m);
  problem.minus.resize(m);

  nlopt::opt optimizer(
      options.algorithm == NlpAlgorithm::Slsqp ? nlopt::LD_SLSQP : nlopt::LN_COBYLA,
      static_cast<unsigned>(n));
  optimizer.set_lower_bounds(problem.lower);
  optimizer.set_upper_bounds(problem.upper);
  optimizer.set_min_objective(objective, &problem);
  optimizer.add_inequality_mconstraint(constraints, &problem, std::vector<double>(m, 1e-10));
  optimizer.set_xtol_rel(options.relative_tolerance);
  optimizer.set_ftol_rel(0.1 * options.relative_tolerance);
  optimizer.set_maxeval(budget);
  std::vector<double> x(n, 1.0);
  double value = start.duration();
  Round round{start, 0, {}, 0.0};
  try {
    round.outcome = nlopt_result_to_string(static_cast<nlopt_result>(optimizer.optimize(x, value)));
  } catch (const std::exception& error) {
    // x still holds the last point NLopt reported; it is scaled onto the limits below.
    round.outcome = std::string("stopped: ") + error.what();
  }
  round.evaluations = optimizer.get_numevals();
  // Scaling onto the limits makes a slightly infeasible point feasible, a slack one faster.
  problem.retime(x.data());
  round.excess = feasible_time_scale(problem.spline.peaks(), limits) - 1.0;
  scale_to_limits(problem.spline, problem.durations, limits);
  round.spline = problem.spline;
  return round;
}

}  // namespace

TimingResult time_equal_steps(const std::vector<Joints>& waypoints, const JointLimits& limits) {
  if (std::string problem = check_request(waypoints, limits); !problem.empty()) {
    return invalid("equal steps: " + problem);
  }
  TimingResult result;
  result.motion = equal_steps(waypoints, limits);
  result.status = TimingStatus::Ok;
  result.equal_steps_duration = result.motion->duration();
  result.message = "equal steps of " + seconds(result.motion->durations().front()) + ", " +
                   seconds(result.equal_steps_duration) + " in all";
  return result;
}

TimingResult time_fixed_path(const std::vector<Joints>& waypoints, const JointLimits& limits,
                             const NlpOptions& options) {
  if (std::string problem = check_request(waypoints, limits); !problem.empty()) {
    return invalid("nlp timing: " + problem);
  }
  try {
    options.validate();
  } catch (const std::invalid_argument& error) {
    return invalid(error.what());
  }

  // Three feasible starts, each scaled onto the limits: equal steps, steps proportional to the
  // largest joint step, the straight line's profile along the path. SLSQP's quasi-Newton model
  // can stall far from the optimum, so each start gets rounds (a new round starts afresh from
  // the point reached, scaled onto the limits) while they gain time; the fastest result is kept.
  const CubicSplineMotion equal = equal_steps(waypoints, limits);
  const double equal_duration = equal.duration();
  CubicSplineMotion best = equal;
  double start_duration = equal_duration;
  int evaluations = 0;
  int rounds = 0;
  const int slsqp_round = 100 + 5 * static_cast<int>(waypoints.size());
  std::string outcome;
  double excess = 0.0;
  const std::vector<double> starts[] = {equal.durations(), chord_durations(waypoints),
                                        profile_durations(waypoints, limits)};
  for (std::size_t s = 0; s < std::size(starts); ++s) {
    CubicSplineMotion current = equal;
    std::vector<double> durations = starts[s];
    current.set_durations(durations);
    scale_to_limits(current, durations, limits);
    start_duration = std::min(start_duration, current.duration());
    const int share = static_cast<int>((options.max_evaluations - evaluations) /
                                       static_cast<int>(std::size(starts) - s));
    int spent = 0;
    while (spent < share) {
      const int budget =
          std::min(share - spent, options.algorithm == NlpAlgorithm::Slsqp ? slsqp_round : 1 << 30);
      Round round = optimize_once(current, limits, options, budget);
      spent += round.evaluations;
      ++rounds;
      excess = std::max(excess, round.excess);
      const double previous = current.duration();
      if (round.spline.duration() < previous) current = std::move(round.spline);
      if (current.duration() < best.duration()) outcome = round.outcome;
      if (current.duration() > previous * (1.0 - kRoundGain)) break;
    }
    evaluations += spent;
    if (current.duration() < best.duration()) best = std::move(current);
  }

  TimingResult result;
  result.status = TimingStatus::Ok;
  result.iterations = evaluations;
  result.equal_steps_duration = equal_duration;
  result.motion = best;
  const std::string name = options.algorithm == NlpAlgorithm::Slsqp ? "slsqp" : "cobyla";
  result.message = "nlp (" + name + ", " + std::to_string(rounds) + " rounds, " + outcome + ", " +
                   std::to_string(evaluations) + " evaluations): " + seconds(best.duration()) +
                   " from " + seconds(start_duration);
  if (excess > 1e-6) {
    result.message += "; an optimum exceeded the limits (scale " + std::to_string(1 + excess) +
                      ") and was scaled back onto them";
  }
  return result;
}

}  // namespace fivebar::trajectory
