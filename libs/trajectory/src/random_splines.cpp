#include "fivebar/trajectory/random_splines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void require(bool condition, const char* message) {
  if (!condition) throw std::invalid_argument(std::string("random splines: ") + message);
}

/// Uniform knots of the normalized time: every interval lasts 1 / (number of intervals). A level's
/// points then keep their times when points are inserted halfway between them.
std::vector<double> uniform_durations(const std::vector<Joints>& waypoints) {
  return std::vector<double>(waypoints.size() - 1, 1.0 / static_cast<double>(waypoints.size() - 1));
}

/// The duration T and the objective of one candidate spline.
struct Timing {
  double duration = kInfinity;
  double objective = kInfinity;
};

/// T = max(T_opt, T*, T_L) within [T_L, T_R]; nothing when no T fits or the dynamics fail. The
/// model's friction takes its share of the torque limit: at most Fv |qd| + Fc on each joint, with
/// the rates at that T (a longer T has lower rates), so T is then held to the T_L of the limit
/// less that share, and the objective stays the rigid bodies' one at the T chosen.
std::optional<Timing> time_spline(const CubicSplineMotion& normalized,
                                  const dynamics::DynamicModel& model,
                                  const JointConstraints& limits, double mu, int samples) {
  const NormalizedDynamics dyn =
      normalized_dynamics(normalized, model, limits.max_torque, mu, samples);
  if (dyn.status != dynamics::Status::Ok || !dyn.torque_interval.feasible) return std::nullopt;
  const double bound =
      velocity_acceleration_bound(normalized, limits.max_velocity, limits.max_acceleration_dynamic);
  double duration =
      std::max({dyn.coefficients.optimal_duration(), bound, dyn.torque_interval.lower});
  if (!std::isfinite(duration) || duration <= 0.0 || duration > dyn.torque_interval.upper) {
    return std::nullopt;
  }
  const dynamics::Friction& friction = model.friction();
  if (friction.any()) {
    const Joints peak_rate = normalized.peaks().velocity / duration;
    const Eigen::Vector2d reserve = friction.viscous.cwiseProduct(peak_rate) + friction.coulomb;
    if (!(limits.max_torque.array() > reserve.array()).all()) return std::nullopt;
    const NormalizedDynamics within =
        normalized_dynamics(normalized, model, limits.max_torque - reserve, mu, samples);
    if (within.status != dynamics::Status::Ok || !within.torque_interval.feasible) {
      return std::nullopt;
    }
    duration = std::max(duration, within.torque_interval.lower);
    if (duration > within.torque_interval.upper) return std::nullopt;
  }
  return Timing{duration, dyn.coefficients.objective(duration)};
}

/// The normalized spline sampled at most the checker's step apart, every sample free (not
/// restricted) by the checker.
bool spline_is_free(const CubicSplineMotion& normalized, const MotionChecker& checker) {
  const int samples = std::max(2, checker.intervals(normalized.peaks().velocity.maxCoeff()));
  for (int i = 0; i <= samples; ++i) {
    const Joints q = normalized.at(static_cast<double>(i) / samples).position;
    if (!checker.free(q, false, Lookup::Map)) return false;
  }
  return true;
}

/// A joint-space polyline parameterised by arc length.
class Polyline {
 public:
  explicit Polyline(const std::vector<Joints>& points) : points_(points), arc_(points.size(), 0.0) {
    for (std::size_t i = 1; i < points_.size(); ++i) {
      arc_[i] = arc_[i - 1] + (points_[i] - points_[i - 1]).norm();
    }
  }
  double length() const { return arc_.back(); }
  Joints at(double s) const {
    const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
    const std::size_t i = std::clamp<std::size_t>(it - arc_.begin(), 1, arc_.size() - 1);
    const double span = arc_[i] - arc_[i - 1];
    const double u = span > 0.0 ? std::clamp((s - arc_[i - 1]) / span, 0.0, 1.0) : 0.0;
    return points_[i - 1] + u * (points_[i] - points_[i - 1]);
  }
  /// Arc length of the point of the polyline closest to q.
  double project(const Joints& q) const {
    double best_s = 0.0, best_distance = kInfinity;
    for (std::size_t i = 1; i < points_.size(); ++i) {
      const Joints d = points_[i] - points_[i - 1];
      const double n2 = d.squaredNorm();
      const double u = n2 > 0.0 ? std::clamp((q - points_[i - 1]).dot(d) / n2, 0.0, 1.0) : 0.0;
      const double distance = (points_[i - 1] + u * d - q).norm();
      if (distance < best_distance) {
        best_distance = distance;
        best_s = arc_[i - 1] + u * (arc_[i] - arc_[i - 1]);
      }
    }
    return best_s;
  }

 private:
  std::vector<Joints> points_;
  std::vector<double> arc_;
};

/// One via point of the search: its coordinates (joints, or (s, 0) on a fixed path) and whether
/// it has been optimized already (its region is contracted).
struct ViaPoint {
  Joints centre;
  bool optimized = false;
};

/// The stochastic search (ASRT, thesis 6.7) with the two nested loops of figure 47.
class Search {
 public:
  Search(const dynamics::DynamicModel& model, const MotionChecker& checker, const Joints& start,
         const Joints& goal, const JointConstraints& limits, const std::vector<Joints>* fixed_path,
         const Termination& termination, const RandomSplineOptions& options)
      : model_(model),
        checker_(checker),
        start_(start),
        goal_(goal),
        limits_(limits),
        options_(options),
        random_(options.seed),
        termination_(termination) {
    if (fixed_path != nullptr) path_.emplace(*fixed_path);
  }

  RandomSplineResult run(const std::vector<Joints>& stall_points) {
    RandomSplineResult result;
    std::vector<ViaPoint> level{ViaPoint{end_coordinate(false) * 0.5 + end_coordinate(true) * 0.5}};
    bool stalls_used = stall_points.empty();
    double previous = kInfinity;
    while (true) {
      inner_loop(level);
      if (!best_ && !stalls_used) {
        stalls_used = true;
        level.clear();
        for (const Joints& q : stall_points) {
          level.push_back({path_ ? Joints(path_->project(q), 0.0) : q, true});
        }
        if (path_) {
          std::sort(level.begin(), level.end(),
                    [](const ViaPoint& a, const ViaPoint& b) { return a.centre[0] < b.centre[0]; });
        }
        try_points(level);
        inner_loop(level);
      }
      if (timed_out_ || trials_ >= options_.max_trials) break;
      const double current = best_ ? best_->objective : kInfinity;
      if (std::isfinite(previous) && previous - current < options_.relative_gain * previous) break;
      previous = current;
      const std::size_t next = 2 * level.size() + 1;
      if (next > static_cast<std::size_t>(options_.max_free_points)) break;
      if (!best_) break;
      level = refine();
      try_points(level);
    }
    result.trials = trials_;
    if (!best_) {
      result.status = timed_out_ ? RandomSplineStatus::Timeout : RandomSplineStatus::NoPath;
      result.message = timed_out_ ? "time budget ran out before any spline met the constraints"
                                  : "no random spline met the constraints";
      return result;
    }
    // The best spline first; when the sampled validation rejects it (a grazed cell between the
    // search's samples), the previous best, and so on.
    for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
      if (finish(*it, result)) break;
    }
    return result;
  }

 private:
  struct Best {
    std::vector<ViaPoint> points;
    std::vector<Joints> waypoints;
    double objective = kInfinity;
  };

  Joints end_coordinate(bool at_goal) const {
    if (path_) return Joints(at_goal ? path_->length() : 0.0, 0.0);
    return at_goal ? goal_ : start_;
  }

  Joints to_joints(const Joints& coordinate) const {
    return path_ ? path_->at(coordinate[0]) : coordinate;
  }

  /// The base points of the next level: a new point between each pair of the best ones, on the
  /// best spline halfway in time between them (on a fixed path, halfway in arc length).
  std::vector<ViaPoint> refine() const {
    const CubicSplineMotion spline(best_->waypoints, uniform_durations(best_->waypoints));
    std::vector<ViaPoint> next;
    Joints previous = end_coordinate(false);
    for (std::size_t i = 0; i <= best_->points.size(); ++i) {
      const Joints following =
          i < best_->points.size() ? best_->points[i].centre : end_coordinate(true);
      const double t = 0.5 * (spline.waypoint_time(i) + spline.waypoint_time(i + 1));
      next.push_back({path_ ? Joints(0.5 * (previous + following)) : spline.at(t).position, false});
      if (i < best_->points.size()) next.push_back({following, true});
      previous = following;
    }
    return next;
  }

  /// One random trial around the centres: a square (an interval on a fixed path) of half-side
  /// expansion * half the gap between the neighbours, times contraction when optimized.
  std::vector<ViaPoint> draw(const std::vector<ViaPoint>& centres, double scale) {
    std::vector<ViaPoint> points = centres;
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const Joints before = i == 0 ? end_coordinate(false) : centres[i - 1].centre;
      const Joints after = i + 1 == centres.size() ? end_coordinate(true) : centres[i + 1].centre;
      const double half = scale * options_.expansion * 0.5 * (after - before).norm() *
                          (centres[i].optimized ? options_.contraction : 1.0);
      points[i].centre[0] += half * unit(random_);
      if (path_) {
        points[i].centre[0] = std::clamp(points[i].centre[0], 0.0, path_->length());
      } else {
        points[i].centre[1] += half * unit(random_);
      }
      points[i].optimized = true;
    }
    if (path_) {
      std::sort(points.begin(), points.end(),
                [](const ViaPoint& a, const ViaPoint& b) { return a.centre[0] < b.centre[0]; });
    }
    return points;
  }

  /// Evaluates one set of via points; true when it improves the best.
  bool try_points(const std::vector<ViaPoint>& points) {
    ++trials_;
    std::vector<Joints> waypoints{start_};
    for (const ViaPoint& p : points) waypoints.push_back(to_joints(p.centre));
    waypoints.push_back(goal_);
    if (!std::all_of(waypoints.begin(), waypoints.end(),
                     [](const Joints& q) { return q.allFinite(); })) {
      return false;
    }
    const CubicSplineMotion spline(waypoints, uniform_durations(waypoints));
    const auto timing = time_spline(spline, model_, limits_, options_.mu, options_.torque_samples);
    if (!timing || (best_ && timing->objective >= best_->objective)) return false;
    if (!spline_is_free(spline, checker_)) return false;
    best_ = Best{points, waypoints, timing->objective};
    history_.push_back(*best_);
    return true;
  }

  /// Random trials around the level's points (then around the level's best) until max_failures
  /// in a row do not improve.
  void inner_loop(std::vector<ViaPoint>& level) {
    int failures = 0;
    double scale = 1.0;
    const std::size_t size = level.size();
    while (failures < options_.max_failures && trials_ < options_.max_trials) {
      if (termination_.reached()) {
        timed_out_ = true;
        return;
      }
      const bool improved = try_points(draw(level, scale));
      if (improved && best_->points.size() == size) {
        level = best_->points;
        failures = 0;
        scale = 1.0;
      } else {
        ++failures;
        scale *= options_.failure_shrink;
      }
    }
  }

  /// Times the best spline on the final samples and checks it by sampling and validation.
  bool finish(const Best& best, RandomSplineResult& result) const {
    const std::vector<double> normalized = uniform_durations(best.waypoints);
    CubicSplineMotion spline(best.waypoints, normalized);
    const auto timing =
        time_spline(spline, model_, limits_, options_.mu, options_.final_torque_samples);
    result.free_points = static_cast<int>(best.points.size());
    if (!timing) {
      result.status = RandomSplineStatus::NoPath;
      result.message = "the best spline has no feasible duration on the final samples";
      return false;
    }
    ValidationOptions validation;
    validation.limits = limits_;
    validation.restricted = model_.robot().restricted;
    validation.dynamic_acceleration = true;
    validation.start = start_;
    validation.goal_joints = goal_;
    double duration = timing->duration * (1.0 + options_.safety_factor);
    std::vector<double> durations(normalized.size());
    ValidationReport report;
    for (int attempt = 0; attempt < 5; ++attempt, duration *= 1.001) {
      for (std::size_t i = 0; i < normalized.size(); ++i) durations[i] = normalized[i] * duration;
      spline.set_durations(durations);
      const SampleResult sampled =
          sample(spline, Method::RandomSplines, options_.sample_period, model_);
      if (!sampled.ok) {
        result.status = RandomSplineStatus::NoPath;
        result.message = "the best spline cannot be sampled: " + sampled.message;
        return false;
      }
      report = validate_trajectory(sampled.trajectory, model_, checker_, validation);
      if (report.ok() || report.where.reason != Violation::Torque) break;
    }
    if (!report.ok()) {
      result.status = RandomSplineStatus::NoPath;
      result.message = "the best spline fails validation: " + report.message;
      return false;
    }
    result.status = RandomSplineStatus::Ok;
    result.message = timed_out_ ? "time budget reached; best spline kept" : "ok";
    result.duration = duration;
    result.objective = timing->objective;
    result.motion = std::move(spline);
    return true;
  }

  const dynamics::DynamicModel& model_;
  const MotionChecker& checker_;
  Joints start_, goal_;
  JointConstraints limits_;
  RandomSplineOptions options_;
  std::optional<Polyline> path_;
  std::mt19937_64 random_;
  const Termination& termination_;
  std::optional<Best> best_;
  std::vector<Best> history_;  ///< every improvement, the best last
  int trials_ = 0;
  bool timed_out_ = false;
};

}  // namespace

void RandomSplineOptions::validate() const {
  require(std::isfinite(mu) && mu > 0.0 && mu <= 1.0, "mu must be in (0, 1]");
  require(max_free_points >= 1, "max_free_points must be at least 1");
  require(max_failures >= 1, "max_failures must be at least 1");
  require(max_trials >= 1, "max_trials must be at least 1");
  require(std::isfinite(expansion) && expansion > 0.0, "expansion must be positive");
  require(std::isfinite(contraction) && contraction > 0.0 && contraction <= 1.0,
          "contraction must be in (0, 1]");
  require(std::isfinite(failure_shrink) && failure_shrink > 0.0 && failure_shrink <= 1.0,
          "failure_shrink must be in (0, 1]");
  require(std::isfinite(relative_gain) && relative_gain >= 0.0,
          "relative_gain must not be negative");
  require(torque_samples >= 2 && final_torque_samples >= 2, "torque samples must be at least 2");
  require(std::isfinite(safety_factor) && safety_factor >= 0.0 && safety_factor < 1.0,
          "safety_factor must be in [0, 1)");
  require(std::isfinite(sample_period) && sample_period > 0.0, "sample_period must be positive");
}

std::string_view to_string(RandomSplineStatus status) {
  switch (status) {
    case RandomSplineStatus::Ok:
      return "ok";
    case RandomSplineStatus::NoPath:
      return "no_path";
    case RandomSplineStatus::Timeout:
      return "timeout";
    case RandomSplineStatus::Invalid:
      return "invalid";
  }
  return "invalid";
}

double ObjectiveCoefficients::optimal_duration() const {
  if (s1 <= 0.0 && s2 <= 0.0) return 0.0;
  if (s3 <= 0.0) return kInfinity;
  const double root = std::sqrt(s2 * s2 + 12.0 * s1 * s3);
  // Eq. 6.17: both forms are T^2; each avoids a cancellation for one sign of s2.
  const double squared = s2 >= 0.0 ? (s2 + root) / (2.0 * s3) : 6.0 * s1 / (root - s2);
  return std::sqrt(squared);
}

double velocity_acceleration_bound(const CubicSplineMotion& normalized,
                                   const Eigen::Vector2d& max_velocity,
                                   const Eigen::Vector2d& max_acceleration) {
  const JointPeaks peaks = normalized.peaks();
  const double velocity_bound = peaks.velocity.cwiseQuotient(max_velocity).maxCoeff();  // 6.21
  const double acceleration_bound =
      std::sqrt(peaks.acceleration.cwiseQuotient(max_acceleration).maxCoeff());  // 6.23
  return std::max(velocity_bound, acceleration_bound);
}

NormalizedDynamics normalized_dynamics(const CubicSplineMotion& normalized,
                                       const dynamics::DynamicModel& model,
                                       const Eigen::Vector2d& tau_max, double mu, int samples) {
  NormalizedDynamics out;
  double h2 = 0.0, hg = 0.0, g2 = 0.0;
  const double x_end = normalized.duration();
  for (int i = 0; i <= samples; ++i) {
    const JointState s = normalized.at(x_end * i / samples);
    const auto terms = model.normalized(s.position, s.velocity, s.acceleration, tau_max);
    if (!terms.ok()) {
      out.status = terms.status;
      return out;
    }
    const double weight = (i == 0 || i == samples ? 0.5 : 1.0) * x_end / samples;
    const Eigen::Vector2d& h = terms.value.path_torque;
    const Eigen::Vector2d& g = terms.value.gravity;
    h2 += weight * h.squaredNorm();
    hg += weight * h.dot(g);
    g2 += weight * g.squaredNorm();
    out.torque_interval = out.torque_interval.intersect(dynamics::torque_time_interval(h, g));
  }
  out.coefficients = {(1.0 - mu) * h2, 2.0 * (1.0 - mu) * hg, mu + (1.0 - mu) * g2};
  return out;
}

RandomSplineResult plan_random_splines(const dynamics::DynamicModel& model,
                                       const MotionChecker& checker, const Joints& start,
                                       const Joints& goal, const JointConstraints& limits,
                                       const std::vector<Joints>* fixed_path,
                                       const std::vector<Joints>& stall_points,
                                       const Termination& termination,
                                       const RandomSplineOptions& options) {
  RandomSplineResult invalid;
  try {
    options.validate();
  } catch (const std::invalid_argument& error) {
    invalid.message = error.what();
    return invalid;
  }
  if (!start.allFinite() || !goal.allFinite()) {
    invalid.message = "random splines: start and goal must be finite";
    return invalid;
  }
  if ((goal - start).norm() <= 1e-9) {
    invalid.message = "random splines: start and goal coincide";
    return invalid;
  }
  const auto positive = [](const Eigen::Vector2d& limit) {
    return limit.allFinite() && (limit.array() > 0.0).all();
  };
  if (!positive(limits.max_velocity) || !positive(limits.max_acceleration_dynamic) ||
      !positive(limits.max_torque)) {
    invalid.message = "random splines: velocity, acceleration and torque limits must be positive";
    return invalid;
  }
  if (fixed_path != nullptr &&
      (fixed_path->size() < 2 || (fixed_path->front() - start).norm() > 1e-9 ||
       (fixed_path->back() - goal).norm() > 1e-9 ||
       !std::all_of(fixed_path->begin(), fixed_path->end(),
                    [](const Joints& q) { return q.allFinite(); }))) {
    invalid.message = "random splines: the fixed path must run from the start to the goal";
    return invalid;
  }
  if (!std::all_of(stall_points.begin(), stall_points.end(),
                   [](const Joints& q) { return q.allFinite(); })) {
    invalid.message = "random splines: stall points must be finite";
    return invalid;
  }
  return Search(model, checker, start, goal, limits, fixed_path, termination, options)
      .run(stall_points);
}

}  // namespace fivebar::trajectory
