#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fivebar/planning/planner.hpp"
#include "fivebar/trajectory/random_splines.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {
namespace {

using kinematics::Vec2;

Vec2 mm(double x, double y) {
  return {x / 1000.0, y / 1000.0};
}

/// A start, an A* path to the nearest goal candidate, and its interior points.
struct Move {
  Joints start;
  Joints goal;
  std::vector<Joints> path;
  std::vector<Joints> interior;
};

class RandomSplinesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dynamics_ = new dynamics::DynamicModel(model::dextar());
    planner_ = new planning::Planner(dynamics_->kinematics(), {});
  }
  static void TearDownTestSuite() {
    delete planner_;
    delete dynamics_;
  }

  /// The first working mode free at `from` whose A* search reaches `to`.
  static Move move(Vec2 from, Vec2 to) {
    for (const auto& ik : dynamics_->kinematics().inverse_all(from)) {
      if (!ik.valid || planner_->map().cell_at(ik.q).state != kinematics::CellState::Free) continue;
      planning::PlanRequest request;
      request.start = ik.q;
      request.goal = to;
      const planning::PlanResult plan = planner_->plan(request);
      if (plan.status != planning::Status::Ok || !plan.best) continue;
      const auto& waypoints = plan.candidates[*plan.best].path.waypoints;
      return {ik.q, waypoints.back(), waypoints,
              std::vector<Joints>(waypoints.begin() + 1, waypoints.end() - 1)};
    }
    ADD_FAILURE() << "no start mode reaches the goal";
    return {};
  }

  static RandomSplineResult plan(const Move& m, bool fixed, const RandomSplineOptions& options = {},
                                 double budget = 5.0) {
    return plan_random_splines(*dynamics_, planner_->checker(), m.start, m.goal,
                               dynamics_->robot().planning, fixed ? &m.path : nullptr, m.interior,
                               Termination::after(budget), options);
  }

  /// Samples the result at 1 ms and runs the validator with the dynamic acceleration limit.
  static ValidationReport validate(const RandomSplineResult& result, const Move& m) {
    const SampleResult sampled = sample(*result.motion, Method::RandomSplines, 1e-3, *dynamics_);
    EXPECT_TRUE(sampled.ok) << sampled.message;
    ValidationOptions options;
    options.limits = dynamics_->robot().planning;
    options.restricted = dynamics_->robot().restricted;
    options.dynamic_acceleration = true;
    options.start = m.start;
    options.goal_joints = m.goal;
    return validate_trajectory(sampled.trajectory, *dynamics_, planner_->checker(), options);
  }

  static dynamics::DynamicModel* dynamics_;
  static planning::Planner* planner_;
};

dynamics::DynamicModel* RandomSplinesTest::dynamics_ = nullptr;
planning::Planner* RandomSplinesTest::planner_ = nullptr;

/// A smooth normalized spline (durations summing to 1) through a few configurations.
CubicSplineMotion normalized_spline() {
  const std::vector<Joints> waypoints{{1.9, 1.3}, {1.6, 1.0}, {1.2, 1.2}, {1.0, 0.8}};
  const std::vector<double> durations{0.3, 0.4, 0.3};
  return CubicSplineMotion(waypoints, durations);
}

/// The same path timed over T [s].
CubicSplineMotion timed(const CubicSplineMotion& normalized, double duration) {
  std::vector<double> durations = normalized.durations();
  for (double& d : durations) d *= duration;
  CubicSplineMotion spline = normalized;
  spline.set_durations(durations);
  return spline;
}

/// Golden-section minimum of f over [lo, hi].
template <class F>
double golden_minimum(F f, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int i = 0; i < 80; ++i) {
    const double a = hi - r * (hi - lo), b = lo + r * (hi - lo);
    if (f(a) < f(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  return 0.5 * (lo + hi);
}

TEST(RandomSplines, OptimalDurationIsTheMinimumOfTheObjective) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> positive(0.01, 2.0), any(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const ObjectiveCoefficients c{positive(random) * 1e-3, any(random) * 1e-2, positive(random)};
    // Brute force: a log grid, then golden section around its best point.
    double best = 1e-4;
    for (double t = 1e-4; t < 100.0; t *= 1.01) {
      if (c.objective(t) < c.objective(best)) best = t;
    }
    const double brute =
        golden_minimum([&](double t) { return c.objective(t); }, best / 1.02, best * 1.02);
    EXPECT_NEAR(c.optimal_duration(), brute, 1e-6 * brute) << trial;
  }
  EXPECT_EQ((ObjectiveCoefficients{0.0, 0.0, 1.0}.optimal_duration()), 0.0);  // minimum time
  EXPECT_TRUE(std::isinf(ObjectiveCoefficients{1.0, 0.0, 0.0}.optimal_duration()));
}

TEST_F(RandomSplinesTest, CoefficientsGiveTheObjectiveOfTheTimedMotion) {
  // Independent of the S coefficients: mu T + (1 - mu) integral of |tau / tau_max|^2 dt from the
  // inverse dynamics of the timed spline.
  const CubicSplineMotion normalized = normalized_spline();
  const double mu = 0.3, tau_max = 20.0;
  const NormalizedDynamics dyn =
      normalized_dynamics(normalized, *dynamics_, Eigen::Vector2d::Constant(tau_max), mu, 2000);
  ASSERT_EQ(dyn.status, dynamics::Status::Ok);
  const auto direct = [&](double duration) {
    const CubicSplineMotion spline = timed(normalized, duration);
    const int n = 2000;
    double integral = 0.0;
    for (int i = 0; i <= n; ++i) {
      const JointState s = spline.at(duration * i / n);
      const auto tau = dynamics_->inverse(s.position, s.velocity, s.acceleration);
      integral +=
          (i == 0 || i == n ? 0.5 : 1.0) * duration / n * (tau.value / tau_max).squaredNorm();
    }
    return mu * duration + (1.0 - mu) * integral;
  };
  for (double duration : {0.1, 0.3, 1.0}) {
    EXPECT_NEAR(dyn.coefficients.objective(duration), direct(duration), 1e-9 * direct(duration));
  }
  const double brute = golden_minimum(direct, 0.01, 3.0);
  EXPECT_NEAR(dyn.coefficients.optimal_duration(), brute, 1e-5 * brute);
}

// Each joint against its own limits (motor 2 held lower than motor 1): the larger ratio of a peak
// to its joint's limit is exactly 1.
TEST_F(RandomSplinesTest, BoundsPutThePeaksExactlyOnTheLimits) {
  const CubicSplineMotion normalized = normalized_spline();
  JointConstraints limits = dynamics_->robot().planning;
  limits.max_velocity[1] = 0.6 * limits.max_velocity[0];
  limits.max_acceleration_dynamic[1] = 0.6 * limits.max_acceleration_dynamic[0];
  limits.max_torque[1] = 0.6 * limits.max_torque[0];
  const Eigen::Vector2d unbounded = Eigen::Vector2d::Constant(1e30);
  const auto dense_peaks = [](const CubicSplineMotion& spline) {
    JointPeaks peaks;
    for (int i = 0; i <= 100000; ++i) {
      const JointState s = spline.at(spline.duration() * i / 100000);
      peaks.velocity = peaks.velocity.cwiseMax(s.velocity.cwiseAbs());
      peaks.acceleration = peaks.acceleration.cwiseMax(s.acceleration.cwiseAbs());
    }
    return peaks;
  };
  // T* (eq. 6.19): the larger of the velocity and acceleration ratios is exactly 1.
  const double bound =
      velocity_acceleration_bound(normalized, limits.max_velocity, limits.max_acceleration_dynamic);
  const JointPeaks peaks = dense_peaks(timed(normalized, bound));
  EXPECT_NEAR(
      std::max(peaks.velocity.cwiseQuotient(limits.max_velocity).maxCoeff(),
               peaks.acceleration.cwiseQuotient(limits.max_acceleration_dynamic).maxCoeff()),
      1.0, 1e-6);
  // Each bound alone puts its own peak on its limit.
  EXPECT_NEAR(dense_peaks(timed(normalized, velocity_acceleration_bound(
                                                normalized, limits.max_velocity, unbounded)))
                  .velocity.cwiseQuotient(limits.max_velocity)
                  .maxCoeff(),
              1.0, 1e-6);
  EXPECT_NEAR(
      dense_peaks(timed(normalized, velocity_acceleration_bound(normalized, unbounded,
                                                                limits.max_acceleration_dynamic)))
          .acceleration.cwiseQuotient(limits.max_acceleration_dynamic)
          .maxCoeff(),
      1.0, 1e-6);
  // T_L (table 6): at T_L the largest |tau| over the same samples is the torque limit.
  const int samples = 500;
  const NormalizedDynamics dyn =
      normalized_dynamics(normalized, *dynamics_, limits.max_torque, 1.0, samples);
  ASSERT_EQ(dyn.status, dynamics::Status::Ok);
  EXPECT_TRUE(std::isinf(dyn.torque_interval.upper));  // no gravity in the plane
  const double lower = dyn.torque_interval.lower;
  const CubicSplineMotion spline = timed(normalized, lower);
  double peak_ratio = 0.0;
  for (int i = 0; i <= samples; ++i) {
    const JointState s = spline.at(lower * i / samples);
    const auto tau = dynamics_->inverse(s.position, s.velocity, s.acceleration).value;
    peak_ratio = std::max(peak_ratio, tau.cwiseAbs().cwiseQuotient(limits.max_torque).maxCoeff());
  }
  EXPECT_NEAR(peak_ratio, 1.0, 1e-9);
}

TEST_F(RandomSplinesTest, ThesisMovesOneAndTwoAreValidFreeAndOnTheFixedPath) {
  for (const auto& [from, to] :
       {std::pair{mm(-20, 40), mm(280, -70)}, std::pair{mm(-150, 225), mm(150, 225)}}) {
    const Move m = move(from, to);
    for (bool fixed : {false, true}) {
      const RandomSplineResult result = plan(m, fixed);
      ASSERT_EQ(result.status, RandomSplineStatus::Ok) << result.message;
      ASSERT_TRUE(result.motion.has_value());
      EXPECT_NEAR(result.motion->duration(), result.duration, 1e-12);
      EXPECT_GT(result.trials, 0);
      EXPECT_GE(result.free_points, 1);
      const ValidationReport report = validate(result, m);
      EXPECT_TRUE(report.ok()) << report.message;
      // Minimum time: the timing sits on a limit (torque through the dynamics, or velocity).
      EXPECT_GT(std::max({report.peak_torque_ratio, report.peak_velocity_ratio,
                          report.peak_acceleration_ratio}),
                0.99);
      if (fixed) {  // every via point lies on the A* polyline
        const auto& w = result.motion->waypoints();
        for (std::size_t i = 1; i + 1 < w.size(); ++i) {
          double distance = 1e9;
          for (std::size_t k = 1; k < m.path.size(); ++k) {
            const Joints d = m.path[k] - m.path[k - 1];
            const double u = std::clamp((w[i] - m.path[k - 1]).dot(d) / d.squaredNorm(), 0.0, 1.0);
            distance = std::min(distance, (m.path[k - 1] + u * d - w[i]).norm());
          }
          EXPECT_LT(distance, 1e-9);
        }
      }
    }
  }
}

TEST_F(RandomSplinesTest, EffortWeightGivesAValidSlowerTradeOff) {
  const Move m = move(mm(-150, 225), mm(150, 225));
  RandomSplineOptions options;
  options.mu = 0.5;
  const RandomSplineResult result = plan(m, false, options);
  ASSERT_EQ(result.status, RandomSplineStatus::Ok) << result.message;
  const ValidationReport report = validate(result, m);
  EXPECT_TRUE(report.ok()) << report.message;
  // The objective is mu T + (1 - mu) integral of |tau / tau_max|^2 dt of the returned motion.
  const double tau_max = dynamics_->robot().planning.max_torque;
  const int n = 4000;
  double integral = 0.0;
  for (int i = 0; i <= n; ++i) {
    const JointState s = result.motion->at(result.duration * i / n);
    const auto tau = dynamics_->inverse(s.position, s.velocity, s.acceleration);
    integral +=
        (i == 0 || i == n ? 0.5 : 1.0) * result.duration / n * (tau.value / tau_max).squaredNorm();
  }
  EXPECT_NEAR(result.objective, 0.5 * result.duration + 0.5 * integral, 1e-3 * result.objective);
  // Effort counts, so no limit is reached: the duration is the interior minimum of eq. 6.17.
  EXPECT_LT(report.peak_torque_ratio, 0.99);
  EXPECT_LT(report.peak_velocity_ratio, 0.99);
}

TEST_F(RandomSplinesTest, ReproducibleWithASeed) {
  const Move m = move(mm(-150, 225), mm(150, 225));
  RandomSplineOptions options;
  options.seed = 7;
  const RandomSplineResult a = plan(m, false, options), b = plan(m, false, options);
  options.seed = 8;
  const RandomSplineResult c = plan(m, false, options);
  ASSERT_EQ(a.status, RandomSplineStatus::Ok) << a.message;
  ASSERT_EQ(c.status, RandomSplineStatus::Ok) << c.message;
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.trials, b.trials);
  EXPECT_EQ(a.motion->waypoints(), b.motion->waypoints());
  EXPECT_NE(a.motion->waypoints(), c.motion->waypoints());
}

TEST_F(RandomSplinesTest, StallPointsRescueASearchThatFindsNothing) {
  // Thesis move 1 to each goal candidate: where the random search alone finds no spline (a long
  // detour around blocked regions), the A* interior points injected on the stall give one.
  const Move m = move(mm(-20, 40), mm(280, -70));
  planning::PlanRequest request;
  request.start = m.start;
  request.goal = mm(280, -70);
  const planning::PlanResult paths = planner_->plan(request);
  int rescued = 0;
  for (const auto& candidate : paths.candidates) {
    if (candidate.path.status != planning::Status::Ok) continue;
    const auto& w = candidate.path.waypoints;
    const Move detour{m.start, w.back(), w, std::vector<Joints>(w.begin() + 1, w.end() - 1)};
    Move alone = detour;
    alone.interior.clear();
    const RandomSplineResult without = plan(alone, false);
    if (without.status == RandomSplineStatus::Ok) continue;
    EXPECT_EQ(without.status, RandomSplineStatus::NoPath) << without.message;
    const RandomSplineResult with = plan(detour, false);
    if (with.status != RandomSplineStatus::Ok) continue;
    ++rescued;
    EXPECT_GE(with.free_points, static_cast<int>(detour.interior.size()));
    const ValidationReport report = validate(with, detour);
    EXPECT_TRUE(report.ok()) << report.message;
  }
  EXPECT_GT(rescued, 0);
}

TEST_F(RandomSplinesTest, ImpossibleRequestsEndWithAClearStatus) {
  const Move m = move(mm(-150, 225), mm(150, 225));
  const auto& limits = dynamics_->robot().planning;
  // A goal in a blocked cell (the distal links folded onto each other): no spline reaches it.
  Move blocked = m;
  for (int i = 0; i < planner_->map().size() && blocked.goal == m.goal; ++i) {
    const Joints q = planner_->map().centre(i, planner_->map().size() / 2);
    if (planner_->map().cell_at(q).state == kinematics::CellState::Blocked) blocked.goal = q;
  }
  ASSERT_NE(blocked.goal, m.goal);
  blocked.interior.clear();
  RandomSplineOptions quick;
  quick.max_failures = 10;
  const RandomSplineResult none =
      plan_random_splines(*dynamics_, planner_->checker(), m.start, blocked.goal, limits, nullptr,
                          {}, Termination::after(5.0), quick);
  EXPECT_EQ(none.status, RandomSplineStatus::NoPath) << none.message;
  EXPECT_FALSE(none.motion.has_value());
  EXPECT_LE(none.trials, quick.max_trials);

  EXPECT_EQ(plan(m, false, {}, 0.0).status, RandomSplineStatus::Timeout);

  JointConstraints no_torque = limits;
  no_torque.max_torque[1] = 0.0;
  const RandomSplineResult zero =
      plan_random_splines(*dynamics_, planner_->checker(), m.start, m.goal, no_torque, nullptr, {},
                          Termination::after(5.0));
  EXPECT_EQ(zero.status, RandomSplineStatus::Invalid);
  EXPECT_NE(zero.message.find("limits"), std::string::npos);

  RandomSplineOptions bad;
  bad.mu = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  EXPECT_EQ(plan(m, false, bad).status, RandomSplineStatus::Invalid);
  const Joints nan(std::nan(""), 0.0);
  EXPECT_EQ(plan_random_splines(*dynamics_, planner_->checker(), nan, m.goal, limits, nullptr, {},
                                Termination::after(5.0))
                .status,
            RandomSplineStatus::Invalid);
  const std::vector<Joints> wrong_path{m.goal, m.start};
  EXPECT_EQ(plan_random_splines(*dynamics_, planner_->checker(), m.start, m.goal, limits,
                                &wrong_path, {}, Termination::after(5.0))
                .status,
            RandomSplineStatus::Invalid);
}

}  // namespace
}  // namespace fivebar::trajectory
