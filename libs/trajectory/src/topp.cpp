#include "fivebar/trajectory/topp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// One linear constraint alpha u + beta x <= gamma on (u, x) = (sdd, sd^2).
struct Row {
  double alpha;
  double beta;
  double gamma;
};

/// The constraints of one grid point on an interval's unknowns, sorted by what they do to u:
/// bound it above (alpha > 0), below (alpha < 0), or bound x alone (alpha = 0).
struct StationRows {
  std::array<Row, 8> upper;  ///< the first `uppers` are set
  std::array<Row, 8> lower;  ///< the first `lowers` are set
  std::size_t uppers = 0;
  std::size_t lowers = 0;
  double x_min = 0.0;  ///< from the rows free of u
  double x_max = kInfinity;

  void add(double alpha, double beta, double gamma) {
    if (!std::isfinite(gamma)) return;
    if (alpha > 0.0) {
      upper[uppers++] = {alpha, beta, gamma};
    } else if (alpha < 0.0) {
      lower[lowers++] = {alpha, beta, gamma};
    } else if (beta > 0.0) {
      x_max = std::min(x_max, gamma / beta);
    } else if (beta < 0.0) {
      x_min = std::max(x_min, gamma / beta);
    } else if (gamma < 0.0) {
      x_max = -kInfinity;
    }
  }
};

/// [lo, hi] of the x for which some u meets the rows of both grid points of an interval and puts
/// x + 2 delta u in [next_lo, next_hi]: Fourier-Motzkin elimination of u, every pair of a row
/// bounding u above and one bounding it below, exact for two variables and free of any division
/// by a small alpha (a zero-inertia point is no special case).
void eliminate(const StationRows& start, const StationRows& end, double two_delta, double next_lo,
               double next_hi, double& lo, double& hi) {
  const auto pair = [&](const Row& p, const Row& l) {
    // u >= (gamma_l - beta_l x) / alpha_l and u <= (gamma_p - beta_p x) / alpha_p: c x <= d.
    const double c = l.beta * p.alpha - p.beta * l.alpha;
    const double d = l.gamma * p.alpha - p.gamma * l.alpha;
    const double scale = std::abs(l.beta * p.alpha) + std::abs(p.beta * l.alpha);
    if (c > 1e-13 * scale) {
      if (d < hi * c) hi = d / c;
    } else if (c < -1e-13 * scale) {
      if (d < lo * c) lo = d / c;
    } else if (d < -1e-12 * (std::abs(l.gamma * p.alpha) + std::abs(p.gamma * l.alpha))) {
      hi = -kInfinity;
    }
  };
  const Row next_upper{two_delta, 1.0, next_hi};
  const Row next_lower{-two_delta, -1.0, -next_lo};
  const std::array<const StationRows*, 2> both{&start, &end};
  for (const StationRows* rows : both) {
    lo = std::max(lo, rows->x_min);
    hi = std::min(hi, rows->x_max);
    for (std::size_t i = 0; i < rows->uppers; ++i) {
      for (const StationRows* other : both) {
        for (std::size_t k = 0; k < other->lowers; ++k) pair(rows->upper[i], other->lower[k]);
      }
      pair(rows->upper[i], next_lower);
    }
    for (std::size_t k = 0; k < rows->lowers; ++k) pair(next_upper, rows->lower[k]);
  }
  pair(next_upper, next_lower);
}

/// Largest u the rows of an interval allow at x, with x + 2 delta u <= next_hi (rows nearly free
/// of u are left to the range of x).
double largest_u(const StationRows& start, const StationRows& end, double two_delta, double next_hi,
                 double x) {
  double u = (next_hi - x) / two_delta;
  for (const StationRows* rows : {&start, &end}) {
    for (std::size_t k = 0; k < rows->uppers; ++k) {
      const Row& r = rows->upper[k];
      if (r.alpha > 1e-9 * std::abs(r.beta)) u = std::min(u, (r.gamma - r.beta * x) / r.alpha);
    }
  }
  return u;
}

/// Constraint data at one grid point.
struct Station {
  PathPoint point;
  PathDynamics dynamics;
  double max_x = kInfinity;  ///< velocity limit curve
  StationRows start_rows;    ///< as the start of an interval, on (u, x_i)
  StationRows end_rows;  ///< as the end of an interval, on (u, x_{i-1}), x_i = x_{i-1} + 2 delta u
};

/// `rows` become those of grid point `at` on an interval's unknowns (u, x): at the start of the
/// interval (offset 0) x_i = x; at its end (offset 2 delta) x_{i+1} = x + 2 delta u.
void station_rows(const Station& at, double offset, const ToppLimits& limits, StationRows& rows) {
  rows.uppers = rows.lowers = 0;
  rows.x_min = 0.0;
  rows.x_max = kInfinity;
  for (int j = 0; j < 2; ++j) {
    const double qa = at.point.dq[j], qb = at.point.ddq[j];  // q_ddot_j = qa u + qb x
    const double ta = at.dynamics.a[j], tb = at.dynamics.b[j], tc = at.dynamics.c[j];
    for (const double sign : {1.0, -1.0}) {
      rows.add(sign * (qa + offset * qb), sign * qb, limits.acceleration);
      rows.add(sign * (ta + offset * tb), sign * tb, limits.torque - sign * tc);
    }
  }
}

std::string at_s(const char* what, double s) {
  std::ostringstream text;
  text << what << " at s = " << s << " rad";
  return text.str();
}

ToppResult failure(ToppStatus status, std::string message) {
  ToppResult result;
  result.status = status;
  result.message = std::move(message);
  return result;
}

/// Peak ratios of the samples the validator will take to the limits, as one uniform slow-down
/// factor (velocity 1/k, acceleration and torque 1/k^2, jerk 1/k^3); 0 when the dynamics fail.
double excess_factor(const ToppMotion& motion, const dynamics::DynamicModel& model,
                     const ToppLimits& limits, double period) {
  const double duration = motion.duration();
  const auto steps = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  double velocity = 0.0, acceleration = 0.0, torque = 0.0, jerk = 0.0;
  Joints previous = Joints::Zero();
  double previous_time = 0.0;
  for (std::size_t i = 0; i <= steps; ++i) {
    const double t = i == steps ? duration : static_cast<double>(i) * period;
    const JointState state = motion.at(t);
    const auto tau = model.inverse(state.position, state.velocity, state.acceleration);
    if (!tau.ok()) return 0.0;
    velocity = std::max(velocity, state.velocity.cwiseAbs().maxCoeff());
    acceleration = std::max(acceleration, state.acceleration.cwiseAbs().maxCoeff());
    torque = std::max(torque, tau.value.cwiseAbs().maxCoeff());
    if (i > 0 && t > previous_time) {
      jerk = std::max(jerk,
                      (state.acceleration - previous).cwiseAbs().maxCoeff() / (t - previous_time));
    }
    previous = state.acceleration;
    previous_time = t;
  }
  return std::max({1.0, velocity / limits.velocity, std::sqrt(acceleration / limits.acceleration),
                   std::sqrt(torque / limits.torque), std::cbrt(jerk / limits.jerk)});
}

}  // namespace

dynamics::Result<PathDynamics> path_dynamics(const dynamics::DynamicModel& model,
                                             const PathPoint& point) {
  const auto terms = model.terms(point.q, point.dq);
  if (!terms.ok()) return {terms.status, {}};
  PathDynamics d;
  d.a = terms.value.mass * point.dq;
  d.b = terms.value.mass * point.ddq + terms.value.coriolis;
  return {dynamics::Status::Ok, d};
}

void ToppLimits::validate() const {
  const auto positive = [](double value, bool infinite_ok) {
    return value > 0.0 && (infinite_ok || std::isfinite(value));
  };
  if (!positive(velocity, false) || !positive(acceleration, false) || !positive(torque, true) ||
      !positive(jerk, true)) {
    throw std::invalid_argument(
        "TOPP limits: velocity and acceleration must be positive and finite, torque and jerk "
        "positive (infinity: none)");
  }
}

ToppLimits topp_limits(const model::ConstraintSet& constraints) {
  return {constraints.max_velocity, constraints.max_acceleration_dynamic, constraints.max_torque,
          ToppLimits::kNone};
}

void ToppOptions::validate() const {
  if (intervals < 2) throw std::invalid_argument("TOPP options: at least 2 intervals");
  if (!(sample_period >= 0.0) || !std::isfinite(sample_period)) {
    throw std::invalid_argument("TOPP options: the sample period must not be negative");
  }
}

std::string_view to_string(ToppStatus status) {
  switch (status) {
    case ToppStatus::Ok:
      return "ok";
    case ToppStatus::Infeasible:
      return "infeasible";
    case ToppStatus::Singular:
      return "singular";
    case ToppStatus::InvalidInput:
      return "invalid_input";
  }
  return "invalid_input";
}

namespace {

/// The ramped s(t) of a profile on a path of the given length; throws when they do not match.
RampedTiming ramped_timing(const ToppProfile& profile, const JerkRamps& ramps, double length) {
  const std::size_t n = profile.s.size();
  if (n < 2 || profile.x.size() != n || profile.u.size() + 1 != n || profile.time.size() != n ||
      std::abs(profile.s.back() - length) > 1e-9 * (1.0 + length)) {
    throw std::invalid_argument("TOPP motion: the profile does not match the path");
  }
  return RampedTiming(
      ramped_steps(profile.time, profile.u, ramps.start_width, ramps.width, ramps.end_width),
      length);
}

}  // namespace

ToppMotion::ToppMotion(JointPath path, const ToppProfile& profile, const JerkRamps& ramps,
                       double time_scale)
    : path_(std::move(path)),
      ramps_(ramps),
      timing_(ramped_timing(profile, ramps, path_.length())),
      scale_(time_scale) {
  if (!(time_scale >= 1.0) || !std::isfinite(time_scale)) {
    throw std::invalid_argument("TOPP motion: the time scale must be >= 1");
  }
}

double ToppMotion::duration() const {
  return timing_.duration() * scale_;
}

PathState ToppMotion::path_state(double t) const {
  const PathState state = timing_.at(std::clamp(t, 0.0, duration()) / scale_);
  const double k = scale_;
  return {state.s, state.sd / k, state.sdd / (k * k), state.sddd / (k * k * k)};
}

JointState ToppMotion::at(double t) const {
  const PathState p = path_state(t);
  const PathPoint q = path_.at(p.s);
  return {q.q, q.dq * p.sd, q.dq * p.sdd + q.ddq * (p.sd * p.sd),
          q.dq * p.sddd + 3.0 * q.ddq * (p.sd * p.sdd) + q.dddq * (p.sd * p.sd * p.sd)};
}

ToppResult parameterize(const JointPath& path, const dynamics::DynamicModel& model,
                        const ToppLimits& limits, const ToppOptions& options) {
  try {
    limits.validate();
    options.validate();
  } catch (const std::invalid_argument& error) {
    return failure(ToppStatus::InvalidInput, error.what());
  }
  const auto n = static_cast<std::size_t>(options.intervals);
  const double delta = path.length() / static_cast<double>(n);
  // The stations of the last call on this thread are overwritten, not cleared and reallocated:
  // the search loops call this thousands of times per plan (a thread keeps its largest grid,
  // about 1 KB per grid point).
  thread_local std::vector<Station> stations;
  if (stations.size() < n + 1) stations.resize(n + 1);
  ToppResult result;
  ToppProfile& profile = result.profile;
  profile.s.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    const double s = i == n ? path.length() : static_cast<double>(i) * delta;
    profile.s[i] = s;
    Station& station = stations[i];
    station.point = path.at(s);
    const auto d = path_dynamics(model, station.point);
    if (!d.ok()) return failure(ToppStatus::Singular, at_s(std::string(d.message()).c_str(), s));
    station.dynamics = d.value;
    const double slope = station.point.dq.cwiseAbs().maxCoeff();
    station.max_x = slope > 0.0 ? std::pow(limits.velocity / slope, 2) : kInfinity;
    station_rows(station, 0.0, limits, station.start_rows);
    station_rows(station, 2.0 * delta, limits, station.end_rows);
  }

  // Backward pass: the controllable sets.
  profile.lower.assign(n + 1, 0.0);
  profile.upper.assign(n + 1, 0.0);
  profile.max_x.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) profile.max_x[i] = stations[i].max_x;
  const double two_delta = 2.0 * delta;
  for (std::size_t i = n; i-- > 0;) {
    double lo = 0.0, hi = std::min(stations[i].max_x, 1e12);
    eliminate(stations[i].start_rows, stations[i + 1].end_rows, two_delta, profile.lower[i + 1],
              profile.upper[i + 1], lo, hi);
    if (!(lo <= hi)) {
      return failure(ToppStatus::Infeasible,
                     at_s("no admissible velocity (empty controllable set)", profile.s[i]));
    }
    profile.lower[i] = lo;
    profile.upper[i] = hi;
  }
  if (profile.lower[0] > 1e-9) {
    return failure(ToppStatus::Infeasible, "the path cannot be followed from rest");
  }

  // Forward pass: the largest admissible u at every step, kept in the next controllable set.
  profile.x.assign(n + 1, 0.0);
  profile.u.assign(n, 0.0);
  profile.time.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = profile.x[i];
    double next = i + 1 == n
                      ? 0.0
                      : x + two_delta * largest_u(stations[i].start_rows, stations[i + 1].end_rows,
                                                  two_delta, profile.upper[i + 1], x);
    next = std::clamp(next, profile.lower[i + 1], profile.upper[i + 1]);
    profile.x[i + 1] = next;
    profile.u[i] = (next - x) / (2.0 * delta);
    const double speed = std::sqrt(x) + std::sqrt(next);
    if (!(speed > 0.0))
      return failure(ToppStatus::Infeasible, at_s("the path stalls", profile.s[i]));
    profile.time[i + 1] = profile.time[i] + 2.0 * delta / speed;
  }

  // A step of s_dd costs its joints (dq s_dd) / jerk to ramp: at the ends from and to rest,
  // elsewhere centred on the step, where the widest swing (+peak to -peak) needs twice the peak
  // joint acceleration over the jerk limit.
  JerkRamps ramps;
  if (std::isfinite(limits.jerk)) {
    double peak = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (const std::size_t k : {i, i + 1}) {
        const PathPoint& p = stations[k].point;
        peak = std::max(peak, (p.dq * profile.u[i] + p.ddq * profile.x[k]).cwiseAbs().maxCoeff());
      }
    }
    const auto ramp = [&](const Station& at, double step) {
      return at.point.dq.cwiseAbs().maxCoeff() * std::abs(step) / limits.jerk;
    };
    ramps = {ramp(stations.front(), profile.u.front()), 2.0 * peak / limits.jerk,
             ramp(stations[n], profile.u.back())};
  }
  result.status = ToppStatus::Ok;
  result.duration = profile.time.back() + ramps.added_time();
  if (!options.build_motion) return result;
  // Other widths between the ends cost no time: wider ramps leave more of the jerk limit to the
  // path's curvature (3 q'' sd sdd + q''' sd^3), narrower ones stay closer to the profile's
  // torques. The shortest after the slow-down wins.
  std::vector<JerkRamps> tried{ramps};
  if (ramps.width > 0.0) {
    for (const double factor : {0.5, 1.5}) {
      tried.push_back({ramps.start_width, factor * ramps.width, ramps.end_width});
    }
  }
  std::optional<ToppMotion> best;
  for (const JerkRamps& candidate : tried) {
    ToppMotion motion(path, profile, candidate, 1.0);
    double scale = 1.0;
    if (options.sample_period > 0.0) {
      for (int attempt = 0; attempt < 8; ++attempt) {
        const double factor = excess_factor(motion, model, limits, options.sample_period);
        if (factor == 0.0) return failure(ToppStatus::Singular, "the dynamics fail at a sample");
        if (factor <= 1.0) break;
        scale *= factor * (1.0 + 1e-9);
        motion = ToppMotion(path, profile, candidate, scale);
      }
    }
    if (!best || motion.duration() < best->duration()) best = std::move(motion);
  }
  result.duration = best->duration();
  result.time_scale = best->time_scale();
  result.motion = std::move(best);
  return result;
}

}  // namespace fivebar::trajectory
