#include "fivebar/trajectory/time_optimal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <stdexcept>

#include "fivebar/planning/search.hpp"
#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::trajectory {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Seeds slower than this times the best are not optimized: no shape search gained that much.
constexpr double kHopeless = 1.3;
/// Clearance of a checked path from the boundary of the free configurations: distal angle [rad]
/// and proximal gap [m].
constexpr double kAngleMargin = 1e-3;
constexpr double kGapMargin = 2e-4;
/// Grid points of the coarse TOPP per piece of the spline at least.
constexpr int kStationsPerPiece = 8;
/// Trial shapes more curved than this are rejected: where points bunch up, the coefficients
/// of the dynamics along the path change too fast for any grid (the best shapes stay below 3).
constexpr double kMaxCurvature = 30.0;  // [1/rad]
/// Each level's result is checked on a grid this many times finer than the search's.
constexpr int kCheckFactor = 4;
/// Over this much of the path [rad] at either end the clearance grows from nothing.
constexpr double kFade = 0.05;
/// Error of the coarse grid's times against the fine grid's: up to ~0.5 % on the thesis moves.
constexpr double kCoarseError = 0.01;
/// path_is_free looks at every this many samples before the others.
constexpr int kFreeStride = 8;

/// What samples_free found.
enum class Samples {
  Blocked,  ///< a sample is not free
  Free,     ///< every sample is free, some by their exact verdicts (near blocked cells)
  Clear,    ///< every sample is in a cell the map cleared (it and its neighbours passable)
};

/// path_is_free's check; of every kFreeStride-th sample only (a screen) when `screen_only`.
Samples samples_free(const JointPath& path, const MotionChecker& checker, bool allow_restricted,
                     bool screen_only) {
  const int samples = checker.intervals(path.length() * path.max_slope());
  // The samples are a quarter of a cell apart: the cell of the last sample the map judged, and
  // whether it cleared it, stand for the next samples in that cell.
  const workspace::JointMap* map = checker.map();
  std::array<std::int64_t, 2> judged{std::numeric_limits<std::int64_t>::min(), 0};
  bool cleared = false;
  Samples found = Samples::Clear;
  JointPath::Walk walk(path);  // each pass is in increasing s
  const auto sample_is_free = [&](int i) {
    const double s = path.length() * i / samples;
    const Joints q = walk.position(s);
    if (map != nullptr) {
      const std::array cell{map->grid().unwrapped_index(q[0]), map->grid().unwrapped_index(q[1])};
      if (cell != judged) {
        judged = cell;
        cleared = checker.clear_of_cells(q, allow_restricted);
      }
      if (cleared) return true;
    }
    found = Samples::Free;
    // Near the boundary, the margins keep the validator's samples (on Hermite curves between
    // samples 1 ms apart, up to ~1e-4 rad off the path) on the same side; they fade out towards
    // the ends, which are given and checked exactly.
    const double fade = std::min({1.0, s / kFade, (path.length() - s) / kFade});
    return checker.free(q, allow_restricted, Lookup::Exact,
                        {fade * kAngleMargin, fade * kGapMargin});
  };
  // Every kFreeStride-th sample first: a trial shape that leaves the free cells is told sooner.
  for (int i = 0; i <= samples; i += kFreeStride) {
    if (!sample_is_free(i)) return Samples::Blocked;
  }
  if (screen_only) return found;
  for (int i = 0; i <= samples; ++i) {
    if (i % kFreeStride != 0 && !sample_is_free(i)) return Samples::Blocked;
  }
  return found;
}

/// A start/goal pair and the lower bound of its duration.
struct Pair {
  std::size_t start = 0;
  std::size_t goal = 0;
  double bound = 0.0;  ///< rest-to-rest bound of the joint that moves the most [s]
};

/// The best path found so far for one pair, timed on the coarse grid.
struct Seed {
  Pair pair;
  PathOrigin origin = PathOrigin::StraightLine;
  std::vector<Joints> points;
  double duration = kInfinity;   ///< coarse [s]
  std::vector<Joints> frontier;  ///< where the next level of the shape search starts from
};

class Search {
 public:
  Search(const dynamics::DynamicModel& model, const planning::Planner& paths,
         const std::vector<Joints>& starts, const std::vector<planning::GoalCandidate>& goals,
         const JointConstraints& limits, bool allow_restricted, const Termination& termination,
         const TimeOptimalOptions& options, const CandidateCheck& accept)
      : model_(model),
        paths_(paths),
        starts_(starts),
        goals_(goals),
        limits_(topp_limits(limits)),
        allow_restricted_(allow_restricted),
        options_(options),
        termination_(termination),
        accept_(accept) {
    limits_.jerk = options.max_jerk;
  }

  TimeOptimalResult run() {
    TimeOptimalResult result;
    std::vector<Pair> pairs;
    for (std::size_t s = 0; s < starts_.size(); ++s) {
      for (std::size_t g = 0; g < goals_.size(); ++g) {
        pairs.push_back(
            {s, g,
             rest_to_rest_bound(goals_[g].q - starts_[s], limits_.velocity, limits_.acceleration)});
      }
    }
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const Pair& a, const Pair& b) { return a.bound < b.bound; });
    result.pairs = static_cast<int>(pairs.size());

    std::vector<Seed> seeds;
    double best = kInfinity;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (pairs[k].bound >= best || out_of_time()) {
        result.pruned = static_cast<int>(pairs.size() - k);
        break;
      }
      if (auto found = seed(pairs[k])) {
        best = std::min(best, found->duration);
        seeds.push_back(std::move(*found));
      }
    }
    // Multi-start in two rounds: the graph paths among the fastest seeds get a first level of
    // the shape search on their own points (their corners make their seed time a poor guide),
    // then the fastest seeds get every level. A seed far slower than the best is left alone.
    const auto by_duration = [](const Seed& a, const Seed& b) { return a.duration < b.duration; };
    for (const auto& [count, via_points] :
         {std::pair{options_.screened_seeds, std::size_t{0}},
          std::pair{options_.optimized_seeds, static_cast<std::size_t>(options_.max_via_points)}}) {
      std::stable_sort(seeds.begin(), seeds.end(), by_duration);
      for (std::size_t k = 0; k < std::min<std::size_t>(seeds.size(), count) && !out_of_time();
           ++k) {
        Seed& seed = seeds[k];
        if (seed.pair.bound >= best || seed.duration > kHopeless * best) continue;
        if (via_points == 0 && seed.origin != PathOrigin::GraphPath) continue;
        optimize(seed, via_points, best);
        best = std::min(best, seed.duration);
      }
    }
    std::stable_sort(seeds.begin(), seeds.end(), by_duration);

    double taken = kInfinity;  // coarse time of the first candidate accept_ took [s]
    for (const Seed& s : seeds) {
      if (result.ranked.size() >= static_cast<std::size_t>(options_.results)) break;
      if (s.duration > (1.0 + kCoarseError) * taken) break;
      auto candidate = finish(s);
      if (!candidate) continue;
      if (accept_ && accept_(*candidate)) taken = std::min(taken, s.duration);
      result.ranked.push_back(std::move(*candidate));
    }
    std::stable_sort(result.ranked.begin(), result.ranked.end(),
                     [](const TimeOptimalCandidate& a, const TimeOptimalCandidate& b) {
                       return a.timing.duration < b.timing.duration;
                     });
    result.evaluations = evaluations_;
    if (!result.ranked.empty()) {
      result.status = TimeOptimalStatus::Ok;
      result.message = timed_out_ ? "time budget reached; best paths so far" : "ok";
    } else if (timed_out_) {
      result.status = TimeOptimalStatus::Timeout;
      result.message = "the time budget ran out before any path was timed";
    } else {
      result.status = TimeOptimalStatus::NoPath;
      result.message =
          pairs.empty() ? "no goal candidate" : "no start/goal pair has a path that can be timed";
    }
    return result;
  }

 private:
  bool out_of_time() {
    if (termination_.reached()) timed_out_ = true;
    return timed_out_;
  }

  /// Coarse time-optimal duration of the spline through `points`, or infinity (also when the
  /// spline is more curved than `max_curvature` [1/rad], without timing it). `path` receives the
  /// spline when it can be built.
  double coarse_time(const std::vector<Joints>& points, std::optional<JointPath>& path,
                     double max_curvature = kInfinity) {
    // At least kStationsPerPiece grid points per spline piece, so that no shape can bend between
    // the points where the coarse grid checks it.
    return timed(points,
                 std::max(options_.search_intervals,
                          kStationsPerPiece * static_cast<int>(points.size() - 1)),
                 path, max_curvature);
  }

  /// Time-optimal duration of the spline through `points` on `intervals`, or infinity (also when
  /// the spline is more curved than `max_curvature` [1/rad]).
  double timed(const std::vector<Joints>& points, int intervals, std::optional<JointPath>& path,
               double max_curvature = kInfinity) {
    try {
      path.emplace(points);
    } catch (const std::invalid_argument&) {
      return kInfinity;
    }
    if (path->max_curvature() > max_curvature) return kInfinity;
    ToppOptions options;
    options.intervals = intervals;
    options.sample_period = 0.0;
    options.build_motion = false;
    options.bending_bound = true;
    options.friction = options_.friction;
    ++evaluations_;
    const ToppResult result = parameterize(*path, model_, limits_, options);
    return result.ok() ? result.duration : kInfinity;
  }

  /// The seed's duration on a grid kCheckFactor times finer than the search's.
  double checked_time(const Seed& seed) {
    std::optional<JointPath> path;
    return timed(seed.points, kCheckFactor * options_.search_intervals, path);
  }

  bool free(const JointPath& path) const {
    return path_is_free(path, paths_.checker(), allow_restricted_);
  }

  /// The straight line where its cells are passable, else the spline through the reduced A*
  /// path, densified up to three times while it strays; nothing when neither can be timed.
  std::optional<Seed> seed(const Pair& pair) {
    const Joints& start = starts_[pair.start];
    const Joints& goal = goals_[pair.goal].q;
    if ((goal - start).norm() <= 1e-12) return std::nullopt;
    const auto& map = paths_.map();
    Seed found{pair, PathOrigin::StraightLine, {start, goal}, kInfinity, {}};
    std::optional<JointPath> path;
    if (planning::segment_passable(map, start, goal, allow_restricted_)) {
      found.duration = coarse_time(found.points, path);
      return std::isfinite(found.duration) ? std::optional<Seed>(found) : std::nullopt;
    }
    const planning::Path graph =
        paths_.connect(start, goal, allow_restricted_, planning::SearchSpace::Graph, true);
    if (graph.status != planning::Status::Ok) return std::nullopt;
    found.origin = PathOrigin::GraphPath;
    found.points = graph.waypoints;
    for (int round = 0; round < 4; ++round, found.points = with_midpoints(found.points)) {
      const double duration = coarse_time(found.points, path);
      if (path && free(*path)) {
        if (!std::isfinite(duration)) return std::nullopt;
        found.duration = duration;
        return found;
      }
    }
    return std::nullopt;
  }

  /// Moves the seed's interior points to shorten its coarse time, level by level: from the
  /// seed's own interior points (three evenly spaced ones on a straight line), then with a point
  /// inserted between each pair, while the levels have at most `via_points` points (the first
  /// level always runs). Branch and bound: no level after the seed's first runs while the seed is
  /// slower than (1 + level_margin) times the `best` coarse time of all seeds.
  void optimize(Seed& seed, std::size_t via_points, double best) {
    double checked = checked_time(seed);
    while (!out_of_time()) {
      if (!seed.frontier.empty() && seed.duration > (1.0 + options_.level_margin) * best) return;
      std::vector<Joints> interior;
      if (seed.frontier.empty()) {
        interior.assign(seed.points.begin() + 1, seed.points.end() - 1);
        const Joints start = seed.points.front(), goal = seed.points.back();
        for (const double f : {0.25, 0.5, 0.75}) {
          if (seed.points.size() == 2) interior.push_back(start + f * (goal - start));
        }
      } else {
        const JointPath path(seed.frontier);
        for (std::size_t i = 0; i + 1 < seed.frontier.size(); ++i) {
          if (i > 0) interior.push_back(seed.frontier[i]);
          interior.push_back(path.position(0.5 * (path.knots()[i] + path.knots()[i + 1])));
        }
        if (interior.size() > via_points) return;
      }
      // A level whose gain the finer grid does not confirm exploited the coarse grid: undone.
      const Seed before = seed;
      search_level(seed, interior);
      const double now = checked_time(seed);
      if (now > checked) {
        seed = before;
        seed.frontier.clear();
        return;
      }
      checked = now;
    }
  }

  /// One level of the shape search: subplex over the interior points' coordinates, from the
  /// given points, the seed keeping the fastest free path seen.
  void search_level(Seed& seed, const std::vector<Joints>& interior) {
    const double remaining = termination_.remaining();
    if (remaining <= 0.0) return;
    std::vector<double> x;
    for (const Joints& q : interior) x.insert(x.end(), {q[0], q[1]});
    struct Level {
      Search* search;
      Seed* seed;
      std::vector<Joints> points;
    } level{this, &seed, seed.points};
    level.points.resize(interior.size() + 2);
    level.points.back() = seed.points.back();
    for (std::size_t i = 0; i < interior.size(); ++i) level.points[i + 1] = interior[i];
    seed.frontier = level.points;
    const Seed start = seed;
    screened_.clear();
    nlopt::opt optimizer(nlopt::LN_SBPLX, static_cast<unsigned>(x.size()));
    optimizer.set_min_objective(
        [](unsigned n, const double* v, double*, void* data) {
          auto& l = *static_cast<Level*>(data);
          for (unsigned i = 0; i + 1 < n; i += 2) l.points[i / 2 + 1] = Joints(v[i], v[i + 1]);
          return l.search->shape_cost(*l.seed, l.points);
        },
        &level);
    const Joints chord = seed.points.back() - seed.points.front();
    optimizer.set_initial_step(0.05 * std::max(chord.norm(), 0.2));
    optimizer.set_maxeval(
        std::max(40, options_.evaluations_per_point * static_cast<int>(x.size())));
    optimizer.set_xtol_abs(1e-4);
    optimizer.set_ftol_rel(1e-3);  // a level stops once its steps gain less than 0.1 %
    optimizer.set_maxtime(remaining);
    double value = 0.0;
    try {
      optimizer.optimize(x, value);
    } catch (const std::exception&) {
      // Round-off or the time limit: the seed keeps the best free path seen.
    }
    keep_fastest_free(seed, start);
  }

  /// The seed becomes the fastest shape the level screened that is free at every sample, or the
  /// level's start when none is.
  void keep_fastest_free(Seed& seed, const Seed& start) {
    for (; !screened_.empty(); screened_.pop_back()) {
      auto& [duration, points, checked] = screened_.back();
      if (!checked && !free(JointPath(points))) continue;
      seed.duration = duration;
      seed.points = std::move(points);
      seed.frontier = seed.points;
      seed.origin = PathOrigin::Optimized;
      return;
    }
    seed = start;
  }

  /// The coarse time of a trial shape; a shape that would improve the seed but leaves the free
  /// cells costs twice the seed's time. Far from blocked cells (its screening samples in cells the
  /// map cleared), a shape that improves the seed is kept for keep_fastest_free to check at every
  /// sample; nearer, where the rejection steers the search, it is checked at once.
  double shape_cost(Seed& seed, const std::vector<Joints>& points) {
    std::optional<JointPath> path;
    const double duration = coarse_time(points, path, kMaxCurvature);
    const double rejected = 2.0 * seed.duration + 1.0;
    if (!std::isfinite(duration)) return rejected;
    if (duration < seed.duration) {
      const Samples screen = samples_free(*path, paths_.checker(), allow_restricted_, true);
      if (screen == Samples::Blocked) return rejected;
      const bool checked = screen == Samples::Free;
      if (checked && !free(*path)) return rejected;
      seed.duration = duration;
      screened_.push_back({duration, points, checked});
    }
    return duration;
  }

  /// The seed timed on the fine grid and checked at the samples, if it is free.
  std::optional<TimeOptimalCandidate> finish(const Seed& seed) {
    std::optional<JointPath> path;
    try {
      path.emplace(seed.points);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
    if (!free(*path)) return std::nullopt;
    ToppOptions options;
    options.intervals = options_.final_intervals;
    options.sample_period = options_.sample_period;
    options.friction = options_.friction;
    ++evaluations_;
    ToppResult timed = parameterize(*path, model_, limits_, options);
    if (!timed.ok()) return std::nullopt;
    return TimeOptimalCandidate{seed.pair.start, goals_[seed.pair.goal], seed.origin, seed.points,
                                std::move(timed)};
  }

  const dynamics::DynamicModel& model_;
  const planning::Planner& paths_;
  const std::vector<Joints>& starts_;
  const std::vector<planning::GoalCandidate>& goals_;
  ToppLimits limits_;
  bool allow_restricted_;
  TimeOptimalOptions options_;
  const Termination& termination_;
  const CandidateCheck& accept_;
  bool timed_out_ = false;
  /// A shape of the running level that improved its seed.
  struct Screened {
    double duration;  ///< coarse [s]
    std::vector<Joints> points;
    bool checked;  ///< free at every sample
  };
  /// In the order found.
  std::vector<Screened> screened_;
  int evaluations_ = 0;
};

}  // namespace

void TimeOptimalOptions::validate() const {
  const auto require = [](bool condition, const char* message) {
    if (!condition) throw std::invalid_argument(std::string("time-optimal options: ") + message);
  };
  require(search_intervals >= 2 && final_intervals >= 2, "at least 2 TOPP intervals");
  require(max_via_points >= 1, "max_via_points must be at least 1");
  require(evaluations_per_point >= 1, "evaluations_per_point must be at least 1");
  require(screened_seeds >= 0 && optimized_seeds >= 0, "the seed counts must not be negative");
  require(results >= 1, "results must be at least 1");
  require(level_margin >= 0.0, "level_margin must not be negative (infinity: none)");
  require(std::isfinite(sample_period) && sample_period >= 0.0,
          "sample_period must not be negative");
  require((max_jerk.array() > 0.0).all(), "max_jerk must be positive (infinity: none)");
  require(friction.valid(), "friction coefficients must be >= 0, coulomb_velocity > 0");
}

std::string_view to_string(PathOrigin origin) {
  switch (origin) {
    case PathOrigin::StraightLine:
      return "straight line";
    case PathOrigin::GraphPath:
      return "graph path";
    case PathOrigin::Optimized:
      return "optimized";
  }
  return "unknown";
}

std::string_view to_string(TimeOptimalStatus status) {
  switch (status) {
    case TimeOptimalStatus::Ok:
      return "ok";
    case TimeOptimalStatus::NoPath:
      return "no_path";
    case TimeOptimalStatus::Timeout:
      return "timeout";
    case TimeOptimalStatus::Invalid:
      return "invalid";
  }
  return "invalid";
}

double rest_to_rest_bound(double distance, double velocity, double acceleration) {
  distance = std::abs(distance);
  if (distance * acceleration >= velocity * velocity)
    return distance / velocity + velocity / acceleration;
  return 2.0 * std::sqrt(distance / acceleration);
}

double rest_to_rest_bound(const Joints& distance, const Eigen::Vector2d& velocity,
                          const Eigen::Vector2d& acceleration) {
  return std::max(rest_to_rest_bound(distance[0], velocity[0], acceleration[0]),
                  rest_to_rest_bound(distance[1], velocity[1], acceleration[1]));
}

bool path_is_free(const JointPath& path, const MotionChecker& checker, bool allow_restricted) {
  return samples_free(path, checker, allow_restricted, false) != Samples::Blocked;
}

TimeOptimalResult plan_time_optimal(
    const dynamics::DynamicModel& model, const planning::Planner& paths,
    const std::vector<Joints>& starts, const std::vector<planning::GoalCandidate>& goals,
    const JointConstraints& limits, bool allow_restricted, const Termination& termination,
    const TimeOptimalOptions& options, const CandidateCheck& accept) {
  TimeOptimalResult invalid;
  try {
    options.validate();
    topp_limits(limits).validate();
  } catch (const std::invalid_argument& error) {
    invalid.message = error.what();
    return invalid;
  }
  for (const Joints& q : starts) {
    if (!q.allFinite()) {
      invalid.message = "time-optimal: a start is not finite";
      return invalid;
    }
  }
  return Search(model, paths, starts, goals, limits, allow_restricted, termination, options, accept)
      .run();
}

}  // namespace fivebar::trajectory
