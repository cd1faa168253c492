#include "fivebar/trajectory/topp.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "fivebar/trajectory/topp_elimination.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// The terms of the pair of an upper row p and a lower row l: u >= (gamma_l - beta_l x) / alpha_l
/// and u <= (gamma_p - beta_p x) / alpha_p leave u room where c x <= d.
struct PairTerms {
  double c;
  double d;
  double scale;  ///< of c, its rounding
};

PairTerms pair_terms(const ToppRow& p, const ToppRow& l) {
  return {l.beta * p.alpha - p.beta * l.alpha, l.gamma * p.alpha - p.gamma * l.alpha,
          std::abs(l.beta * p.alpha) + std::abs(p.beta * l.alpha)};
}

/// The rows of an interval bounding u on one side: start's, end's, then the one of the next set.
struct SideRows {
  const std::array<ToppRow, 8>& start;
  std::size_t starts;
  const std::array<ToppRow, 8>& end;
  std::size_t ends;
  const ToppRow& next;

  std::size_t size() const { return starts + ends + 1; }
  const ToppRow& operator[](std::size_t k) const {
    return k < starts ? start[k] : k < starts + ends ? end[k - starts] : next;
  }
};

/// The bound of row r on u at x, (gamma - beta x) / alpha, moved inwards by 1e-12 of its terms:
/// a margin far above the rounding of eliminate()'s pair terms and its 1e-13 test of c.
double cleared_bound(const ToppRow& r, double x) {
  const double beta_x = r.beta * x;
  return (r.gamma - beta_x - 1e-12 * (std::abs(r.gamma) + std::abs(beta_x))) / r.alpha;
}

/// Whether two rows are the same bit for bit: their pairs with any row have the same terms.
bool same_row(const ToppRow& a, const ToppRow& b) {
  return std::bit_cast<std::uint64_t>(a.alpha) == std::bit_cast<std::uint64_t>(b.alpha) &&
         std::bit_cast<std::uint64_t>(a.beta) == std::bit_cast<std::uint64_t>(b.beta) &&
         std::bit_cast<std::uint64_t>(a.gamma) == std::bit_cast<std::uint64_t>(b.gamma);
}

/// The least (largest) cleared_bound() on u of `rows` at x, kept apart for the row `skip` and
/// the rows the same as it; false when a bound is NaN.
template <class Better>
bool side_bounds(const SideRows& rows, double x, std::size_t skip, Better better, double& others,
                 double& skipped) {
  const ToppRow* skipped_row = skip < rows.size() ? &rows[skip] : nullptr;
  bool ok = true;
  const auto bound_of = [&](const ToppRow& r) {
    const double bound = cleared_bound(r, x);
    ok &= !std::isnan(bound);
    if (skipped_row != nullptr && same_row(r, *skipped_row)) {
      skipped = bound;
    } else if (better(bound, others)) {
      others = bound;
    }
  };
  for (std::size_t k = 0; k < rows.starts; ++k) bound_of(rows.start[k]);
  for (std::size_t k = 0; k < rows.ends; ++k) bound_of(rows.end[k]);
  bound_of(rows.next);
  return ok;
}

/// Whether at x every pair of an upper and a lower row but the pair (skip_upper, skip_lower) and
/// its copies leaves u room by cleared_bound()'s margin: then, with all gammas >= 0, no such pair
/// of eliminate() moves hi across x nor sets it to -infinity.
bool clears(const SideRows& uppers, const SideRows& lowers, double x, std::size_t skip_upper,
            std::size_t skip_lower) {
  double least_upper = kInfinity, skipped_upper = kInfinity;
  double largest_lower = -kInfinity, skipped_lower = -kInfinity;
  const bool ok =
      side_bounds(uppers, x, skip_upper, std::less<>(), least_upper, skipped_upper) &&
      side_bounds(lowers, x, skip_lower, std::greater<>(), largest_lower, skipped_lower);
  return ok && least_upper > largest_lower && least_upper > skipped_lower &&
         skipped_upper > largest_lower;
}

/// Whether x is of a magnitude whose products keep their relative rounding.
bool normal_range(double x) {
  return x == 0.0 || (std::abs(x) >= 1e-200 && std::abs(x) <= 1e200);
}

/// The index in [0, count) whose value is the `better` of all and than `worst`; count when none
/// is (NaN never is).
template <class ValueOf, class Better>
std::size_t best_index(std::size_t count, ValueOf value_of, Better better, double worst) {
  std::size_t found = count;
  for (std::size_t k = 0; k < count; ++k) {
    const double value = value_of(k);
    if (better(value, worst)) {
      worst = value;
      found = k;
    }
  }
  return found;
}

/// The bound of row r on u at x, (gamma - beta x) / alpha.
double bound_at(const ToppRow& r, double x) {
  return (r.gamma - r.beta * x) / r.alpha;
}

/// The binding of hi after eliminate(): the bounds free of u, or the upper row least and the
/// lower row largest on u at hi.
ToppBinding binding_at(const SideRows& uppers, const SideRows& lowers, double hi,
                       double bounds_hi) {
  ToppBinding binding;
  if (hi == bounds_hi) {
    binding.kind = ToppBinding::Kind::Bounds;
    return binding;
  }
  if (!std::isfinite(hi)) return binding;
  binding.kind = ToppBinding::Kind::Pair;
  binding.upper = best_index(
      uppers.size(), [&](std::size_t k) { return bound_at(uppers[k], hi); }, std::less<>(),
      kInfinity);
  binding.lower = best_index(
      lowers.size(), [&](std::size_t k) { return bound_at(lowers[k], hi); }, std::greater<>(),
      -kInfinity);
  return binding;
}

}  // namespace

void eliminate(const StationRows& start, const StationRows& end, double two_delta, double next_lo,
               double next_hi, double& lo, double& hi) {
  const auto pair = [&](const ToppRow& p, const ToppRow& l) {
    const auto [c, d, scale] = pair_terms(p, l);
    if (c > 1e-13 * scale) {
      if (d < hi * c) hi = d / c;
    } else if (c < -1e-13 * scale) {
      if (d < lo * c) lo = d / c;
    } else if (d < -1e-12 * (std::abs(l.gamma * p.alpha) + std::abs(p.gamma * l.alpha))) {
      hi = -kInfinity;
    }
  };
  const ToppRow next_upper{two_delta, 1.0, next_hi};
  const ToppRow next_lower{-two_delta, -1.0, -next_lo};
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

// Exactness of the warm start (x = the candidate hi, all gammas >= 0, lo >= 0, no underflow):
// - lo: no pair raises it (d >= 0 >= lo c for c < 0), so lo is its bounds free of u;
// - every pair but the binding one and its copies (which set hi = x too) has
//   d - x c = alpha_p |alpha_l| (room for u at x) above 1e-12 (|d| terms + |x| |c| terms),
//   which outweighs the rounding of d, c, x c and of cleared_bound(): it never lowers hi to x
//   or below, leaves hi = x alone and never sets it to -infinity;
// - the binding pair, met with some hi above x (1 + 2e-12), sets hi = d / c = x as eliminate()
//   computes it; the bounds free of u are above x too.
// Which pair gives the candidate does not matter: the interval before's, else (when the bound
// moved on to another row on one side) the pair that keeps one of its rows and is least in x.
bool eliminate_warm(const StationRows& start, const StationRows& end, double two_delta,
                    double next_lo, double next_hi, double& lo, double& hi, ToppBinding& binding) {
  const ToppRow next_upper{two_delta, 1.0, next_hi};
  const ToppRow next_lower{-two_delta, -1.0, -next_lo};
  const SideRows uppers{start.upper, start.uppers, end.upper, end.uppers, next_upper};
  const SideRows lowers{start.lower, start.lowers, end.lower, end.lowers, next_lower};
  const double bounds_hi = std::min(std::min(hi, start.x_max), end.x_max);
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  const auto take = [&](double x) {
    lo = std::max(std::max(lo, start.x_min), end.x_min);
    hi = x;
    return true;
  };
  // The x of a pair that can bind hi as eliminate() computes it (c clear of its rounding, x of a
  // normal magnitude and below the bounds free of u), else NaN.
  const auto pair_x = [&](std::size_t upper, std::size_t lower) {
    const auto [c, d, scale] = pair_terms(uppers[upper], lowers[lower]);
    const double x = d / c;
    const bool binds = c > 1e-13 * scale && x > 0.0 && normal_range(x) && bounds_hi > x + 2e-12 * x;
    return binds ? x : std::numeric_limits<double>::quiet_NaN();
  };
  const auto take_pair = [&](std::size_t upper, std::size_t lower) {
    if (upper >= uppers.size() || lower >= lowers.size()) return false;
    const double x = pair_x(upper, lower);
    if (std::isnan(x) || !clears(uppers, lowers, x, upper, lower)) return false;
    binding = {ToppBinding::Kind::Pair, upper, lower};
    return take(x);
  };
  // With all gammas >= 0 no pair raises a lo >= 0 (its d >= 0 is exact).
  const bool lo_stays = lo >= 0.0 && start.least_gamma >= 0.0 && end.least_gamma >= 0.0 &&
                        next_upper.gamma >= 0.0 && next_lower.gamma >= 0.0;
  if (lo_stays && binding.kind == ToppBinding::Kind::Bounds) {
    if (std::isfinite(bounds_hi) && normal_range(bounds_hi) &&
        clears(uppers, lowers, bounds_hi, kNone, kNone)) {
      return take(bounds_hi);
    }
  } else if (lo_stays && binding.kind == ToppBinding::Kind::Pair && binding.upper < uppers.size() &&
             binding.lower < lowers.size()) {
    const std::size_t upper = binding.upper, lower = binding.lower;
    if (take_pair(upper, lower)) return true;
    const std::size_t other_lower = best_index(
        lowers.size(), [&](std::size_t k) { return pair_x(upper, k); }, std::less<>(), kInfinity);
    if (other_lower != lower && take_pair(upper, other_lower)) return true;
    const std::size_t other_upper = best_index(
        uppers.size(), [&](std::size_t k) { return pair_x(k, lower); }, std::less<>(), kInfinity);
    if (other_upper != upper && take_pair(other_upper, lower)) return true;
  }
  eliminate(start, end, two_delta, next_lo, next_hi, lo, hi);
  binding = binding_at(uppers, lowers, hi, bounds_hi);
  return false;
}

namespace {

/// Largest u the rows of an interval allow at x, with x + 2 delta u <= next_hi (rows nearly free
/// of u are left to the range of x).
double largest_u(const StationRows& start, const StationRows& end, double two_delta, double next_hi,
                 double x) {
  double u = (next_hi - x) / two_delta;
  for (const StationRows* rows : {&start, &end}) {
    for (std::size_t k = 0; k < rows->uppers; ++k) {
      const ToppRow& r = rows->upper[k];
      if (r.alpha > 1e-9 * std::abs(r.beta)) u = std::min(u, bound_at(r, x));
    }
  }
  return u;
}

/// Constraint data at one grid point.
struct Station {
  PathPoint point;
  PathDynamics dynamics;
  double max_x = kInfinity;  ///< velocity limit curve
  /// Where sqrt(x) of the viscous friction is bounded by its tangent [rad^2/s^2], > 0.
  double reference_x = kInfinity;
  StationRows start_rows;  ///< as the start of an interval, on (u, x_i)
  StationRows end_rows;  ///< as the end of an interval, on (u, x_{i-1}), x_i = x_{i-1} + 2 delta u
};

/// `start` and `end` become the rows of grid point `at` on an interval's unknowns (u, x): as the
/// start of an interval x_i = x, as its end x_{i+1} = x + two_delta u. Friction counts only in
/// the rows it loads, so that the torque holds the limits with and without it (execd's supervisor
/// checks both): the viscous torque v sqrt(x) there bounded from above by its tangent at
/// reference_x.
void station_rows(const Station& at, double two_delta, const ToppLimits& limits, StationRows& start,
                  StationRows& end) {
  start.clear();
  end.clear();
  for (int j = 0; j < 2; ++j) {
    const double qa = at.point.dq[j], qb = at.point.ddq[j];  // q_ddot_j = qa u + qb x
    const double ta = at.dynamics.a[j], tb = at.dynamics.b[j], tc = at.dynamics.c[j];
    for (const double sign : {1.0, -1.0}) {
      const double tv = std::max(0.0, sign * at.dynamics.viscous[j]);
      // tv sqrt(x) <= x_slope x + x_shift
      const double x_slope = tv > 0.0 ? tv / (2.0 * std::sqrt(at.reference_x)) : 0.0;
      const double x_shift = tv > 0.0 ? tv * std::sqrt(at.reference_x) / 2.0 : 0.0;
      const double torque = limits.torque[j] - std::max(0.0, sign * tc) - x_shift;
      const auto add = [&](double offset, StationRows& rows) {
        rows.add(sign * (qa + offset * qb), sign * qb, limits.acceleration[j]);
        rows.add(sign * (ta + offset * tb) + offset * x_slope, sign * tb + x_slope, torque);
      };
      add(0.0, start);
      add(two_delta, end);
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

/// The uniform slow-down factors k that bring a sample within the limits (velocity 1/k,
/// acceleration and torque 1/k^2, jerk 1/k^3), at least 1.
struct SampleExcess {
  double time;    ///< [s]
  double factor;  ///< its limits and the jerk of the steps either side [-]
  /// The steps either side: the velocity and position changes that the acceleration limit
  /// bounds, as the validator checks them (an acceleration that peaks between the samples moves
  /// them further than one held at the limit) [-].
  double between;
};

/// SampleExcess::between of the step between two samples dt apart, within the validator's
/// tolerance.
double continuity_excess(const JointState& a, const JointState& b, double dt,
                         const ToppLimits& limits) {
  static const double slack = 1.0 + ValidationOptions{}.relative_tolerance;
  const Joints velocity_jump = (b.velocity - a.velocity).cwiseAbs() / dt;
  const Joints position_error =
      (b.position - a.position - 0.5 * dt * (a.velocity + b.velocity)).cwiseAbs() /
      (0.25 * dt * dt);
  return std::sqrt(
      velocity_jump.cwiseMax(position_error).cwiseQuotient(slack * limits.acceleration).maxCoeff());
}

/// The excess of every sample the validator will take (jerk from the step ending at a sample,
/// given to both of its samples); false when the dynamics fail at one.
bool sample_excess(const ToppMotion& motion, const dynamics::DynamicModel& model,
                   const ToppLimits& limits, const ToppOptions& options,
                   std::vector<SampleExcess>& excess) {
  const double period = options.sample_period;
  const double duration = motion.duration();
  const auto steps = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  excess.clear();
  JointState previous;
  for (std::size_t i = 0; i <= steps; ++i) {
    const double t = i == steps ? duration : static_cast<double>(i) * period;
    const JointState state = motion.at(t);
    const auto tau = model.inverse(state.position, state.velocity, state.acceleration);
    if (!tau.ok()) return false;
    // Each joint against its own limits.
    const double torque_ratio = drive_torque(tau.value, state.velocity, options.friction)
                                    .cwiseQuotient(limits.torque)
                                    .maxCoeff();
    double factor = std::max(
        {1.0, state.velocity.cwiseAbs().cwiseQuotient(limits.velocity).maxCoeff(),
         std::sqrt(state.acceleration.cwiseAbs().cwiseQuotient(limits.acceleration).maxCoeff()),
         std::sqrt(torque_ratio)});
    double between = 1.0;
    if (i > 0 && t > excess.back().time) {
      const double dt = t - excess.back().time;
      const Joints jerk = (state.acceleration - previous.acceleration).cwiseAbs() / dt;
      const double jerk_factor = std::cbrt(jerk.cwiseQuotient(limits.jerk).maxCoeff());
      factor = std::max(factor, jerk_factor);
      excess.back().factor = std::max(excess.back().factor, jerk_factor);
      between = continuity_excess(previous, state, dt, limits);
      excess.back().between = std::max(excess.back().between, between);
    }
    excess.push_back({t, factor, between});
    previous = state;
  }
  return true;
}

/// The largest excess of the samples as one uniform slow-down factor; 0 when the dynamics fail.
double excess_factor(const ToppMotion& motion, const dynamics::DynamicModel& model,
                     const ToppLimits& limits, const ToppOptions& options) {
  thread_local std::vector<SampleExcess> excess;
  if (!sample_excess(motion, model, limits, options, excess)) return 0.0;
  double factor = 1.0;
  for (const SampleExcess& e : excess) factor = std::max({factor, e.factor, e.between});
  return factor;
}

}  // namespace

dynamics::Result<PathDynamics> path_dynamics(const dynamics::DynamicModel& model,
                                             const PathPoint& point,
                                             const dynamics::Friction& friction) {
  const auto torques = model.path_torques(point.q, point.dq, point.ddq);
  if (!torques.ok()) return {torques.status, {}};
  PathDynamics d;
  d.a = torques.value.a;
  d.b = torques.value.b;
  d.viscous = friction.viscous.cwiseProduct(point.dq);
  for (int j = 0; j < 2; ++j) {
    d.c[j] = point.dq[j] > 0.0   ? friction.coulomb[j]
             : point.dq[j] < 0.0 ? -friction.coulomb[j]
                                 : 0.0;
  }
  return {dynamics::Status::Ok, d};
}

void ToppLimits::validate() const {
  const auto positive = [](double value, bool infinite_ok) {
    return value > 0.0 && (infinite_ok || std::isfinite(value));
  };
  bool ok = true;
  for (int j = 0; j < 2; ++j) {
    ok = ok && positive(velocity[j], false) && positive(acceleration[j], false) &&
         positive(torque[j], true) && positive(jerk[j], true);
  }
  if (!ok) {
    throw std::invalid_argument(
        "TOPP limits: velocity and acceleration must be positive and finite, torque and jerk "
        "positive (infinity: none)");
  }
}

ToppLimits topp_limits(const JointConstraints& constraints) {
  return {constraints.max_velocity, constraints.max_acceleration_dynamic, constraints.max_torque,
          Eigen::Vector2d::Constant(ToppLimits::kNone)};
}

void ToppOptions::validate() const {
  if (intervals < 2) throw std::invalid_argument("TOPP options: at least 2 intervals");
  if (!(sample_period >= 0.0) || !std::isfinite(sample_period)) {
    throw std::invalid_argument("TOPP options: the sample period must not be negative");
  }
  if (!friction.valid()) {
    throw std::invalid_argument(
        "TOPP options: friction coefficients must be >= 0, coulomb_velocity > 0");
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
      timing_(ramped_timing(profile, ramps, path_.length())) {
  set_time_scale(time_scale);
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

void ToppMotion::set_time_scale(double time_scale) {
  if (!(time_scale >= 1.0) || !std::isfinite(time_scale)) {
    throw std::invalid_argument("TOPP motion: the time scale must be >= 1");
  }
  scale_ = time_scale;
}

namespace {

/// Most rounds of local slow-down of a jerk-limited motion before a uniform one takes the rest.
constexpr int kLocalRounds = 12;
/// A local slow-down lowers the limits a little more than the excess asks, to converge [-].
constexpr double kLocalMargin = 1.002;

/// The time-optimal profile on options.intervals with the limits of grid point i (velocity limit
/// curve, acceleration and torque) scaled by derate[i] in (0, 1] (empty: none), the viscous
/// friction bounded by its tangent at reference_x[i] (empty: at the velocity limit curve) and,
/// with a jerk bound, the ramps of its steps; duration: the profile's and the ramps'.
ToppResult optimal_profile(const JointPath& path, const dynamics::DynamicModel& model,
                           const ToppLimits& limits, const ToppOptions& options,
                           const std::vector<double>& derate,
                           const std::vector<double>& reference_x, JerkRamps& ramps) {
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
  JointPath::Walk walk(path);
  for (std::size_t i = 0; i <= n; ++i) {
    const double s = i == n ? path.length() : static_cast<double>(i) * delta;
    profile.s[i] = s;
    Station& station = stations[i];
    station.point = walk.at(s);
    const auto d = path_dynamics(model, station.point, options.friction);
    if (!d.ok()) return failure(ToppStatus::Singular, at_s(std::string(d.message()).c_str(), s));
    station.dynamics = d.value;
    ToppLimits local = limits;
    if (!derate.empty()) {
      local.velocity *= std::sqrt(derate[i]);
      local.acceleration *= derate[i];
      local.torque *= derate[i];
    }
    // Each joint's |q'_j| sqrt(x) <= its velocity limit.
    station.max_x = kInfinity;
    for (int j = 0; j < 2; ++j) {
      const double slope = std::abs(station.point.dq[j]);
      if (slope > 0.0)
        station.max_x = std::min(station.max_x, std::pow(local.velocity[j] / slope, 2));
    }
    // Each joint's |q'''_j| sqrt(x)^3 <= its jerk limit, when asked.
    if (options.bending_bound && limits.jerk_bounded()) {
      double x_cubed = kInfinity;
      for (int j = 0; j < 2; ++j) {
        const double bending = std::abs(station.point.dddq[j]);
        if (bending > 0.0) x_cubed = std::min(x_cubed, std::pow(local.jerk[j] / bending, 2));
      }
      const double max_x = station.max_x;
      if (x_cubed < max_x * max_x * max_x) station.max_x = std::cbrt(x_cubed);
    }
    // A tangent at x = 0 is vertical: the reference keeps a thousandth of the curve.
    station.reference_x =
        std::max(reference_x.empty() ? station.max_x : reference_x[i], 1e-3 * station.max_x);
    station_rows(station, 2.0 * delta, local, station.start_rows, station.end_rows);
  }

  // Backward pass: the controllable sets.
  profile.lower.assign(n + 1, 0.0);
  profile.upper.assign(n + 1, 0.0);
  profile.max_x.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) profile.max_x[i] = stations[i].max_x;
  const double two_delta = 2.0 * delta;
  ToppBinding binding;
  for (std::size_t i = n; i-- > 0;) {
    double lo = 0.0, hi = std::min(stations[i].max_x, 1e12);
    eliminate_warm(stations[i].start_rows, stations[i + 1].end_rows, two_delta,
                   profile.lower[i + 1], profile.upper[i + 1], lo, hi, binding);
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
  ramps = {};
  if (limits.jerk_bounded()) {
    Joints peak = Joints::Zero();  // of each joint [rad/s^2]
    for (std::size_t i = 0; i < n; ++i) {
      for (const std::size_t k : {i, i + 1}) {
        const PathPoint& p = stations[k].point;
        peak = peak.cwiseMax((p.dq * profile.u[i] + p.ddq * profile.x[k]).cwiseAbs());
      }
    }
    const auto ramp = [&](const Station& at, double step) {
      return (at.point.dq.cwiseAbs() * std::abs(step)).cwiseQuotient(limits.jerk).maxCoeff();
    };
    ramps = {ramp(stations.front(), profile.u.front()),
             (2.0 * peak).cwiseQuotient(limits.jerk).maxCoeff(),
             ramp(stations[n], profile.u.back())};
  }
  result.status = ToppStatus::Ok;
  result.duration = profile.time.back() + ramps.added_time();
  return result;
}

/// Slows the motion uniformly until every sample is within the limits (at most 8 rounds, the
/// ramped timing kept); false when the dynamics fail at a sample.
bool slow_down_uniformly(ToppMotion& motion, const dynamics::DynamicModel& model,
                         const ToppLimits& limits, const ToppOptions& options) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    const double factor = excess_factor(motion, model, limits, options);
    if (factor == 0.0) return false;
    if (factor <= 1.0) break;
    motion.set_time_scale(motion.time_scale() * factor * (1.0 + 1e-9));
  }
  return true;
}

/// `result` gets the motion, slowed down uniformly when it still exceeds a limit; Singular when
/// the dynamics fail at a sample.
void finish_motion(ToppMotion motion, bool exceeds, const dynamics::DynamicModel& model,
                   const ToppLimits& limits, const ToppOptions& options, ToppResult& result) {
  if (exceeds && !slow_down_uniformly(motion, model, limits, options)) {
    result = failure(ToppStatus::Singular, "the dynamics fail at a sample");
    return;
  }
  result.duration = motion.duration();
  result.time_scale = motion.time_scale();
  result.motion = std::move(motion);
}

/// A jerk-limited motion along `path` with ramps as wide as `ramps` (the first profile's),
/// slowed down where its samples exceed a limit: every grid point within half a ramp width
/// of a sample that needs the slow-down k gets its limits lowered as k would lower them (velocity
/// by 1/k, acceleration and torque by 1/k^2) and the profile is computed again, up to
/// kLocalRounds times; what then remains is removed uniformly. `result` (the first profile) gets
/// the profile, the motion and its duration.
void slow_down_locally(const JointPath& path, const dynamics::DynamicModel& model,
                       const ToppLimits& limits, const ToppOptions& options, const JerkRamps& ramps,
                       ToppResult& result) {
  const double reach = std::max({ramps.start_width, ramps.width, ramps.end_width}) / 2.0;
  const double delta = path.length() / static_cast<double>(options.intervals);
  std::vector<double> derate(result.profile.s.size(), 1.0), need;
  std::vector<SampleExcess> excess;
  for (int round = 0;; ++round) {
    const ToppProfile& profile = result.profile;
    ToppMotion motion(path, profile, ramps, 1.0);
    if (!sample_excess(motion, model, limits, options, excess)) {
      result = failure(ToppStatus::Singular, "the dynamics fail at a sample");
      return;
    }
    need.assign(derate.size(), 1.0);
    // The samples' own excess first; the steps between them once the samples are within.
    const bool samples_exceed = std::any_of(excess.begin(), excess.end(),
                                            [](const SampleExcess& e) { return e.factor > 1.0; });
    bool exceeds = false;
    for (const SampleExcess& e : excess) {
      const double factor = samples_exceed ? e.factor : e.between;
      if (factor <= 1.0) continue;
      exceeds = true;
      const auto at = std::min(derate.size() - 1,
                               static_cast<std::size_t>(motion.path_state(e.time).s / delta));
      const auto first =
          std::lower_bound(profile.time.begin(), profile.time.end(), profile.time[at] - reach);
      const auto last = std::upper_bound(first, profile.time.end(), profile.time[at] + reach);
      for (auto k = first - profile.time.begin(); k < last - profile.time.begin(); ++k) {
        need[k] = std::max(need[k], factor);
      }
    }
    if (!exceeds || round == kLocalRounds) {
      return finish_motion(std::move(motion), exceeds, model, limits, options, result);
    }
    for (std::size_t k = 0; k < derate.size(); ++k) {
      if (need[k] > 1.0) derate[k] /= need[k] * need[k] * kLocalMargin;
    }
    JerkRamps unused;
    ToppResult slower = optimal_profile(path, model, limits, options, derate, profile.x, unused);
    // Lowered limits can leave no controllable set: then the rest is removed uniformly.
    if (!slower.ok()) {
      return finish_motion(std::move(motion), true, model, limits, options, result);
    }
    result.profile = std::move(slower.profile);
  }
}

}  // namespace

ToppResult parameterize(const JointPath& path, const dynamics::DynamicModel& model,
                        const ToppLimits& limits, const ToppOptions& options) {
  try {
    limits.validate();
    options.validate();
  } catch (const std::invalid_argument& error) {
    return failure(ToppStatus::InvalidInput, error.what());
  }
  JerkRamps ramps;
  ToppResult result = optimal_profile(path, model, limits, options, {}, {}, ramps);
  // The first tangents of the viscous friction are at the velocity limit curve; a second pass
  // puts them at the first profile, nearly exact.
  if (result.ok() && (options.friction.viscous.array() > 0.0).any()) {
    const std::vector<double> first = result.profile.x;
    result = optimal_profile(path, model, limits, options, {}, first, ramps);
  }
  if (!result.ok() || !options.build_motion) return result;
  if (!limits.jerk_bounded() || options.sample_period <= 0.0) {
    finish_motion(ToppMotion(path, result.profile, ramps, 1.0), options.sample_period > 0.0, model,
                  limits, options, result);
    return result;
  }
  // Other widths between the ends cost no time: wider ramps leave more of the jerk limit to the
  // path's curvature (3 q'' sd sdd + q''' sd^3), narrower ones stay closer to the profile's
  // torques. The shortest after the slow-down wins (ramps one and a half times as wide are in none
  // of bench jerk's 204 jerk-limited plans since the search bounds the bending's jerk).
  std::optional<ToppResult> best;
  for (const double factor : {1.0, 0.5}) {
    ToppResult candidate = result;
    slow_down_locally(path, model, limits, options,
                      {ramps.start_width, factor * ramps.width, ramps.end_width}, candidate);
    if (!candidate.ok()) return candidate;
    if (!best || candidate.duration < best->duration) best = std::move(candidate);
  }
  return std::move(*best);
}

}  // namespace fivebar::trajectory
