#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/topp.hpp"
#include "fivebar/trajectory/validator.hpp"
#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::trajectory {
namespace {

/// DexTAR in "-+" with the tool at (-150, 350) mm: free of interference 0.3 rad along q1 and
/// 0.4 rad either way along the zero-inertia direction below.
const Joints kCentre(2.311892, 2.083063);

/// Thesis move 1 from "++" to "-+" along the path the time-optimal planner finds there: it
/// crosses a type-1 singularity (the working mode changes) and bends [rad].
JointPath move_one_path() {
  return JointPath({Joints(-0.9695, 1.6831), Joints(-0.5737, 1.1599), Joints(-0.1913, -0.2413),
                    Joints(0.0384, -1.0192), Joints(0.2359, -1.6750)});
}

class ToppTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new dynamics::DynamicModel(model::dextar());
    checker_ = new MotionChecker(model_->kinematics(), {},
                                 std::make_shared<const workspace::JointMap>(
                                     workspace::JointMap::build(model_->kinematics())));
  }
  static void TearDownTestSuite() {
    delete checker_;
    delete model_;
  }
  static ToppLimits planning_limits() { return topp_limits(model_->robot().planning); }
  /// Move 1's path timed without and with the robot's jerk limit; fails the test unless both ok.
  static std::pair<ToppResult, ToppResult> move_one_free_and_bounded() {
    const JointPath path = move_one_path();
    ToppLimits limits = planning_limits();
    ToppResult free = parameterize(path, *model_, limits);
    limits.jerk.setConstant(model_->robot().planning.max_jerk);
    ToppResult bounded = parameterize(path, *model_, limits);
    EXPECT_TRUE(free.ok() && bounded.ok()) << bounded.message;
    return {std::move(free), std::move(bounded)};
  }

  static dynamics::DynamicModel* model_;
  static MotionChecker* checker_;
};

dynamics::DynamicModel* ToppTest::model_ = nullptr;
MotionChecker* ToppTest::checker_ = nullptr;

/// Validates a motion sampled every `period` with the planning limits, "with dynamics".
ValidationReport validate(const Motion& motion, const dynamics::DynamicModel& model,
                          const MotionChecker& checker, double period, bool jerk = false) {
  const SampleResult sampled = sample(motion, Method::TimeOptimal, period, model);
  EXPECT_TRUE(sampled.ok) << sampled.message;
  ValidationOptions options;
  options.limits = model.robot().planning;
  options.restricted = model.robot().restricted;
  options.check_jerk = jerk;
  options.start = motion.at(0.0).position;
  options.goal_joints = motion.at(motion.duration()).position;
  return validate_trajectory(sampled.trajectory, model, checker, options);
}

TEST(JointPath, InterpolatesWithContinuousSecondDerivativeAndNaturalEnds) {
  const JointPath path = move_one_path();
  ASSERT_EQ(path.knots().size(), 5u);
  for (std::size_t i = 0; i < path.points().size(); ++i) {
    EXPECT_LT((path.at(path.knots()[i]).q - path.points()[i]).norm(), 1e-12);
  }
  EXPECT_LT(path.at(0.0).ddq.norm(), 1e-12);
  EXPECT_LT(path.at(path.length()).ddq.norm(), 1e-12);
  for (std::size_t i = 1; i + 1 < path.knots().size(); ++i) {
    const PathPoint before = path.at(path.knots()[i] - 1e-9),
                    after = path.at(path.knots()[i] + 1e-9);
    EXPECT_LT((before.dq - after.dq).norm(), 1e-6) << "knot " << i;
    EXPECT_LT((before.ddq - after.ddq).norm(), 1e-6) << "knot " << i;
  }
}

TEST(JointPath, PositionIsBitForBitThePositionOfAt) {
  const JointPath path = move_one_path();
  for (int i = -10; i <= 1010; ++i) {
    const double s = path.length() * i / 1000.0;  // beyond both ends too: clamped alike
    const Joints q = path.position(s);
    ASSERT_EQ(q[0], path.at(s).q[0]) << s;
    ASSERT_EQ(q[1], path.at(s).q[1]) << s;
  }
}

/// Bit for bit (NaN included).
std::uint64_t bits(double value) {
  return std::bit_cast<std::uint64_t>(value);
}

void expect_same_point(const PathPoint& a, const PathPoint& b, double s) {
  for (int j = 0; j < 2; ++j) {
    ASSERT_EQ(bits(a.q[j]), bits(b.q[j])) << s;
    ASSERT_EQ(bits(a.dq[j]), bits(b.dq[j])) << s;
    ASSERT_EQ(bits(a.ddq[j]), bits(b.ddq[j])) << s;
    ASSERT_EQ(bits(a.dddq[j]), bits(b.dddq[j])) << s;
  }
}

// A walk along the path finds each piece from the one before; asked in any order (rising, on the
// knots, repeated, back again, beyond the ends, NaN) it must still give at() and position().
TEST(JointPath, AWalkIsBitForBitAtAndPositionInAnyOrder) {
  std::mt19937_64 random(24);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Joints> points;
    const int count = 2 + trial % 15;
    for (int i = 0; i < count; ++i) points.emplace_back(angle(random), angle(random));
    const JointPath path(points);
    std::vector<double> where;
    for (int i = -2; i <= 62; ++i) where.push_back(path.length() * i / 60.0);
    for (const double knot : path.knots()) where.insert(where.end(), {knot, knot});
    std::uniform_real_distribution<double> anywhere(-0.1, path.length() + 0.1);
    for (int i = 0; i < 40; ++i) where.push_back(anywhere(random));
    where.push_back(std::nan(""));
    where.push_back(0.3 * path.length());
    JointPath::Walk walk(path), positions(path);
    for (const double s : where) {
      expect_same_point(walk.at(s), path.at(s), s);
      const Joints q = positions.position(s), expected = path.position(s);
      ASSERT_EQ(bits(q[0]), bits(expected[0])) << s;
      ASSERT_EQ(bits(q[1]), bits(expected[1])) << s;
    }
  }
}

TEST(JointPath, DerivativesMatchFiniteDifferences) {
  const JointPath path = move_one_path();
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> where(0.01, path.length() - 0.01);
  const double h = 1e-5;
  for (int k = 0; k < 200; ++k) {
    const double s = where(random);
    const PathPoint p = path.at(s), plus = path.at(s + h), minus = path.at(s - h);
    EXPECT_LT((p.dq - (plus.q - minus.q) / (2 * h)).norm(), 1e-7);
    EXPECT_LT((p.ddq - (plus.dq - minus.dq) / (2 * h)).norm(), 1e-6);
    // q''' is piecewise constant: compare inside the piece only.
    if ((plus.dddq - minus.dddq).norm() < 1e-12) {
      EXPECT_LT((p.dddq - (plus.ddq - minus.ddq) / (2 * h)).norm(), 1e-5);
    }
    EXPECT_LE(p.dq.cwiseAbs().maxCoeff(), path.max_slope() + 1e-12);
  }
}

TEST(JointPath, CurvatureOfACircularArc) {
  // 21 points on a quarter circle of radius 0.5 rad: the curvature is 2 / rad inside (the
  // natural ends, straight, make it overshoot a little next to them); bunched points make it large.
  std::vector<Joints> arc;
  for (int k = 0; k <= 20; ++k)
    arc.emplace_back(0.5 * std::cos(0.025 * M_PI * k), 0.5 * std::sin(0.025 * M_PI * k));
  const JointPath path(arc);
  EXPECT_GT(path.max_curvature(), 2.0);
  EXPECT_LT(path.max_curvature(), 3.0);
  EXPECT_NEAR(path.at(path.length() / 2).ddq.norm(), 2.0, 0.02);
  EXPECT_GT(
      JointPath({Joints(0, 0), Joints(1e-3, 0), Joints(1e-3, 1e-3), Joints(1, 1)}).max_curvature(),
      100.0);
  EXPECT_EQ(JointPath({Joints(0, 0), Joints(1, 2)}).max_curvature(), 0.0);
}

TEST(JointPath, RejectsBadPoints) {
  EXPECT_THROW(JointPath({Joints(0, 0)}), std::invalid_argument);
  EXPECT_THROW(JointPath({Joints(0, 0), Joints(0, 0)}), std::invalid_argument);
  EXPECT_THROW(JointPath({Joints(0, 0), Joints(std::nan(""), 1)}), std::invalid_argument);
}

/// tau(t) + friction(qd(t)) of q(s(t)) with s(t) = s0 + v t + w t^2 / 2 at 100 random (s0, v, w)
/// with v in [slowest, 40], its rates by central differences in time (independent of the path's
/// own derivatives), against a sdd + b sd^2 + v sd + c at t = 0.
void expect_path_dynamics_match(const JointPath& path, const dynamics::DynamicModel& model,
                                const dynamics::Friction& friction, double slowest) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> where(0.05, path.length() - 0.05), rate(slowest, 40.0),
      accel(-900.0, 900.0);
  const double h = 1e-5;
  for (int k = 0; k < 100; ++k) {
    const double s0 = where(random), v = rate(random), w = accel(random);
    const auto q = [&](double t) { return path.at(s0 + v * t + 0.5 * w * t * t).q; };
    const Joints qd = (q(h) - q(-h)) / (2 * h);
    const Joints qdd = (q(h) - 2 * q(0) + q(-h)) / (h * h);
    const auto tau = model.inverse(q(0), qd, qdd);
    const auto d = path_dynamics(model, path.at(s0), friction);
    ASSERT_TRUE(tau.ok() && d.ok());
    const Eigen::Vector2d effort = tau.value + friction.torque(qd);
    const Eigen::Vector2d projected =
        d.value.a * w + d.value.b * v * v + d.value.viscous * v + d.value.c;
    EXPECT_LT((effort - projected).norm(), 1e-4 * (1.0 + effort.norm())) << "s = " << s0;
  }
}

TEST_F(ToppTest, PathDynamicsMatchTheInverseDynamicsOfATimedPath) {
  const JointPath path = move_one_path();
  expect_path_dynamics_match(path, *model_, {}, -40.0);
  // Gravity along z and no friction: nothing depends on neither sdd nor sd.
  EXPECT_EQ(path_dynamics(*model_, path.at(0.3)).value.c, Eigen::Vector2d::Zero());
}

TEST_F(ToppTest, PathDynamicsWithFrictionMatchTheInverseDynamicsPlusTheFriction) {
  // Forward along the path (sd > 0), at rates far above the tanh smoothing of the Coulomb step.
  dynamics::Friction friction;
  friction.viscous = Eigen::Vector2d(0.05, 0.07);
  friction.coulomb = Eigen::Vector2d(0.3, 0.2);
  friction.coulomb_velocity = 1e-9;
  expect_path_dynamics_match(move_one_path(), *model_, friction, 1.0);
}

TEST_F(ToppTest, TorqueLimitsHoldForTheModelTorquePlusTheFriction) {
  // Planned without friction, the motion needs more than the torque limit once the drives also
  // overcome the plant's friction; planned with it, every sample stays within the limit.
  dynamics::Friction friction;
  friction.viscous = Eigen::Vector2d(0.05, 0.05);
  friction.coulomb = Eigen::Vector2d(0.3, 0.3);
  const JointPath path = move_one_path();
  const ToppLimits limits = planning_limits();
  const auto peak_effort = [&](const ToppMotion& motion) {
    double peak = 0.0;
    for (double t = 0.0; t <= motion.duration(); t += 1e-4) {
      const JointState state = motion.at(t);
      const auto tau = model_->inverse(state.position, state.velocity, state.acceleration);
      EXPECT_TRUE(tau.ok());
      peak = std::max(peak, (tau.value + friction.torque(state.velocity)).cwiseAbs().maxCoeff());
    }
    return peak;
  };
  const ToppResult without = parameterize(path, *model_, limits);
  ToppOptions options;
  options.friction = friction;
  const ToppResult with = parameterize(path, *model_, limits, options);
  ASSERT_TRUE(without.ok() && with.ok()) << with.message;
  EXPECT_GT(peak_effort(*without.motion), 1.02 * limits.torque[0]);
  EXPECT_LT(peak_effort(*with.motion), limits.torque[0] * (1.0 + 1e-3));
  EXPECT_GT(with.duration, without.duration);
  EXPECT_LT(with.time_scale, 1.01);  // the rows bound the friction: little left to the samples
  std::printf("move 1 path: %.4f s without friction, %.4f s with it\n", without.duration,
              with.duration);
}

TEST_F(ToppTest, SingleJointWithoutTorqueLimitIsTheTrapezoid) {
  // Joint 1 alone, velocity and acceleration limits only: bang-bang, T = 2 sqrt(d / a) when the
  // velocity limit is not reached, T = d / v + v / a when it is.
  for (const auto& [velocity, expected] :
       {std::pair{52.0, 2.0 * std::sqrt(0.3 / 500.0)}, std::pair{5.0, 0.3 / 5.0 + 5.0 / 500.0}}) {
    const ToppLimits limits{Eigen::Vector2d::Constant(velocity), Eigen::Vector2d::Constant(500.0)};
    const Joints goal = kCentre + Joints(0.3, 0.0);
    const ToppResult result = parameterize(JointPath({kCentre, goal}), *model_, limits);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_NEAR(result.duration, expected, 1e-3 * expected) << "v = " << velocity;
    const StraightLine trapezoid(kCentre, goal, {velocity, 500.0, 1e9},
                                 StraightLine::Shape::Trapezoid);
    EXPECT_NEAR(result.duration, trapezoid.duration(), 1e-3 * expected);
    EXPECT_GE(result.duration, trapezoid.duration() * (1.0 - 1e-9));  // never beats the optimum
  }
}

TEST_F(ToppTest, EveryGridPointHasAnActiveConstraint) {
  // The optimality signature: each step of the forward pass is limited by a velocity,
  // acceleration or torque limit at its grid points, or joins the boundary of the next
  // controllable set (a switch to the deceleration curve), where the next step is limited.
  const JointPath path = move_one_path();
  const ToppLimits limits = planning_limits();
  ToppOptions options;
  options.intervals = 400;
  const ToppResult result = parameterize(path, *model_, limits, options);
  ASSERT_TRUE(result.ok()) << result.message;
  const ToppProfile& p = result.profile;
  const std::size_t n = p.u.size();
  const auto ratio = [&](std::size_t k, double u, double x) {
    const PathPoint point = path.at(p.s[k]);
    const PathDynamics d = path_dynamics(*model_, point).value;
    const double torque = (d.a * u + d.b * x).cwiseAbs().cwiseQuotient(limits.torque).maxCoeff();
    const double acceleration =
        (point.dq * u + point.ddq * x).cwiseAbs().cwiseQuotient(limits.acceleration).maxCoeff();
    const double velocity = x / p.max_x[k];
    return std::max({torque, acceleration, velocity});
  };
  const auto active = [&](std::size_t i) {
    return std::max(ratio(i, p.u[i], p.x[i]), ratio(i + 1, p.u[i], p.x[i + 1])) > 1.0 - 1e-6;
  };
  int joins = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_LE(std::max(ratio(i, p.u[i], p.x[i]), ratio(i + 1, p.u[i], p.x[i + 1])), 1.0 + 1e-9)
        << i;
    if (active(i)) continue;
    ++joins;
    ASSERT_LT(i + 1, n) << "the last step stops on a limit";
    EXPECT_NEAR(p.x[i + 1], p.upper[i + 1], 1e-9 * (1.0 + p.upper[i + 1])) << i;
    EXPECT_TRUE(active(i + 1)) << i;
  }
  EXPECT_LE(joins, 10);  // a handful of switches, not a slack profile
  EXPECT_EQ(p.x.front(), 0.0);
  EXPECT_EQ(p.x.back(), 0.0);
  for (std::size_t i = 0; i <= n; ++i) {
    EXPECT_LE(p.x[i], p.upper[i] * (1.0 + 1e-12) + 1e-12);
    EXPECT_GE(p.x[i], p.lower[i] - 1e-12);
  }
}

TEST_F(ToppTest, FinerGridsConvergeFromAbove) {
  // Each grid's solution is feasible for the continuous problem at its points: durations shrink
  // towards the optimum as the grid is refined.
  const JointPath path = move_one_path();
  double previous = std::numeric_limits<double>::infinity();
  for (const int intervals : {50, 100, 200, 400, 800, 1600}) {
    ToppOptions options;
    options.intervals = intervals;
    options.build_motion = false;
    const ToppResult result = parameterize(path, *model_, planning_limits(), options);
    ASSERT_TRUE(result.ok());
    EXPECT_LT(result.duration, previous * (1.0 + 1e-4)) << intervals;
    if (intervals == 1600) {
      EXPECT_NEAR(result.duration, previous, 1e-3 * previous);
    }
    previous = result.duration;
  }
}

TEST_F(ToppTest, MotionPassesTheValidatorAtSeveralPeriods) {
  const JointPath path = move_one_path();
  for (const double period : {5e-4, 1e-3, 2e-3}) {
    ToppOptions options;
    options.sample_period = period;
    const ToppResult result = parameterize(path, *model_, planning_limits(), options);
    ASSERT_TRUE(result.ok() && result.motion) << result.message;
    EXPECT_LT(result.time_scale, 1.001);  // the discretization excess is tiny
    const ValidationReport report = validate(*result.motion, *model_, *checker_, period);
    EXPECT_TRUE(report.ok()) << period << ": " << report.message;
    EXPECT_GT(report.peak_torque_ratio, 0.999);  // torque-limited: the limit is reached
    // Rest to rest along the path.
    EXPECT_LT(result.motion->at(0.0).velocity.norm(), 1e-12);
    EXPECT_LT(result.motion->at(result.duration).velocity.norm(), 1e-12);
    EXPECT_LT((result.motion->at(result.duration).position - path.points().back()).norm(), 1e-9);
  }
}

TEST_F(ToppTest, WorkEqualsKineticEnergy) {
  // Energy balance of the sampled motion: the integral of tau . q_dot is the kinetic energy.
  const ToppResult result = parameterize(move_one_path(), *model_, planning_limits());
  ASSERT_TRUE(result.ok());
  const int steps = 20000;
  const double dt = result.duration / steps;
  double work = 0.0, peak_energy = 0.0, previous_power = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const JointState s = result.motion->at(k * dt);
    const double power =
        model_->inverse(s.position, s.velocity, s.acceleration).value.dot(s.velocity);
    if (k > 0) work += 0.5 * dt * (power + previous_power);
    previous_power = power;
    const double energy = model_->kinetic_energy(s.position, s.velocity).value;
    peak_energy = std::max(peak_energy, energy);
    if (k % 1000 == 0) {
      EXPECT_NEAR(work, energy, 2e-3 * peak_energy + 1e-9) << "t = " << k * dt;
    }
  }
  EXPECT_NEAR(work, 0.0, 2e-3 * peak_energy);
}

TEST_F(ToppTest, ZeroInertiaPointNeedsNoSpecialCase) {
  // A straight line through q* along (M01, -M00)(q*): a_1(s*) = (M(q*) q')_1 = 0 there, the point
  // where the torque of joint 1 no longer depends on sdd. The profile must go through it without
  // stalling and stay valid.
  const Eigen::Matrix2d m = model_->mass_matrix(kCentre).value;
  const Joints direction = Joints(m(0, 1), -m(0, 0)).normalized();
  const JointPath path({kCentre - 0.4 * direction, kCentre + 0.4 * direction});
  const auto at_middle = path_dynamics(*model_, path.at(0.4));
  ASSERT_TRUE(at_middle.ok());
  EXPECT_LT(std::abs(at_middle.value.a[0]), 1e-12);
  ToppOptions options;
  options.intervals = 1000;  // s* = 0.4 is the grid point 500
  const ToppResult result = parameterize(path, *model_, planning_limits(), options);
  ASSERT_TRUE(result.ok()) << result.message;
  for (std::size_t i = 1; i + 1 < result.profile.x.size(); ++i)
    EXPECT_GT(result.profile.x[i], 0.0) << i;
  const ValidationReport report = validate(*result.motion, *model_, *checker_, 1e-3);
  EXPECT_TRUE(report.ok()) << report.message;
}

TEST_F(ToppTest, JerkBoundHoldsWhenAsked) {
  const auto [free, bounded] = move_one_free_and_bounded();
  EXPECT_GT(bounded.duration, free.duration);
  EXPECT_LT(bounded.duration, 1.3 * free.duration);
  EXPECT_GT(bounded.motion->ramps().width, 0.0);
  const ValidationReport report = validate(*bounded.motion, *model_, *checker_, 1e-3, true);
  EXPECT_TRUE(report.ok()) << report.message;
  // Without the bound the acceleration jumps (bang-bang): the same check fails.
  EXPECT_EQ(validate(*free.motion, *model_, *checker_, 1e-3, true).where.reason, Violation::Jerk);
}

// A ramped motion that exceeded a limit at some samples was slowed as a whole by a uniform time
// scale: thesis move 1 took 6.8 % longer with the jerk limit, of which the ramps from and to
// rest (a / j) are 5.1 %. Now only the grid points near the samples in excess are slowed.
TEST_F(ToppTest, AJerkLimitedMotionIsSlowedWhereItExceedsNotUniformly) {
  const auto [free, bounded] = move_one_free_and_bounded();
  EXPECT_EQ(bounded.time_scale, 1.0);
  const double ends = bounded.motion->ramps().added_time();
  EXPECT_LT(bounded.duration, free.duration + ends + 0.015 * free.duration);
  const ValidationReport report = validate(*bounded.motion, *model_, *checker_, 1e-3, true);
  EXPECT_TRUE(report.ok()) << report.message;
}

// The samples of a jerk-limited motion were checked against the acceleration limit where they
// lie, not between them: on this path (bench jerk, seed 2026, move 130, the shape the jerk-limited
// search found) motor 2 held 499 rad/s^2 at two samples and more between them, so that its
// velocity rose by 500.2 rad/s^2 times the period and the validator refused the motion.
TEST_F(ToppTest, AJerkLimitedMotionIsCheckedBetweenItsSamplesAsTheValidatorChecksIt) {
  const JointPath path({Joints(0.22250508872967512, -0.47459549688097491),
                        Joints(0.079304019956232791, -0.23343087142569879),
                        Joints(-0.026894630511277464, -0.048965535404479524),
                        Joints(-0.14348932595190733, 0.17835962608370684),
                        Joints(-0.24036795984243506, 0.38459245801781594),
                        Joints(-0.32440654185187001, 0.56800329442091513),
                        Joints(-0.42615790888788824, 0.77905787431148377),
                        Joints(-0.53863777236140398, 0.9831942711192253),
                        Joints(-0.62733610813148488, 1.1381268443474899)});
  ToppLimits limits = planning_limits();
  limits.jerk.setConstant(model_->robot().planning.max_jerk);
  const ToppResult bounded = parameterize(path, *model_, limits);
  ASSERT_TRUE(bounded.ok()) << bounded.message;
  const ValidationReport report = validate(*bounded.motion, *model_, *checker_, 1e-3, true);
  EXPECT_TRUE(report.ok()) << report.message;
}

// Issue 24: each joint its own limit. On a straight joint path where motor 1 moves twice as far as
// motor 2, motor 2 held to 5 rad/s reaches it and no more while motor 1 runs at twice that, below
// its own limit; with 5 rad/s on both joints motor 1 is held to it, and the motion is slower.
TEST_F(ToppTest, EachJointReachesItsOwnVelocityLimit) {
  const JointPath path({kCentre, kCentre + Joints(0.6, 0.3)});
  const auto peak_velocity = [](const ToppMotion& motion) {
    Eigen::Vector2d peak = Eigen::Vector2d::Zero();  // [rad/s]
    for (double t = 0.0; t <= motion.duration(); t += 1e-4)
      peak = peak.cwiseMax(motion.at(t).velocity.cwiseAbs());
    return peak;
  };
  ToppLimits limits = planning_limits();
  limits.velocity[1] = 5.0;
  const ToppResult motor2 = parameterize(path, *model_, limits);
  ASSERT_TRUE(motor2.ok()) << motor2.message;
  const Eigen::Vector2d peak = peak_velocity(*motor2.motion);
  EXPECT_LE(peak[1], 5.0 * (1.0 + 1e-6));
  EXPECT_GT(peak[1], 5.0 * 0.97);
  EXPECT_NEAR(peak[0], 2.0 * peak[1], 1e-6);
  limits.velocity.setConstant(5.0);
  const ToppResult both = parameterize(path, *model_, limits);
  ASSERT_TRUE(both.ok()) << both.message;
  EXPECT_LE(peak_velocity(*both.motion)[0], 5.0 * (1.0 + 1e-6));
  EXPECT_GT(both.duration, motor2.duration);
}

TEST_F(ToppTest, ATimeScaleSlowsTheSameTimingUniformly) {
  const JointPath path = move_one_path();
  ToppLimits limits = planning_limits();
  limits.jerk.setConstant(model_->robot().planning.max_jerk);
  const ToppResult bounded = parameterize(path, *model_, limits);
  ASSERT_TRUE(bounded.ok()) << bounded.message;
  ToppMotion slower = *bounded.motion;
  slower.set_time_scale(2.0 * bounded.motion->time_scale());
  EXPECT_DOUBLE_EQ(slower.duration(), 2.0 * bounded.motion->duration());
  for (double f = 0.0; f <= 1.0; f += 0.125) {
    const PathState fast = bounded.motion->path_state(f * bounded.motion->duration());
    const PathState slow = slower.path_state(f * slower.duration());
    EXPECT_NEAR(slow.s, fast.s, 1e-12);
    EXPECT_NEAR(slow.sd, fast.sd / 2.0, 1e-9);
    EXPECT_NEAR(slow.sdd, fast.sdd / 4.0, 1e-9);
  }
  EXPECT_THROW(slower.set_time_scale(0.5), std::invalid_argument);
}

TEST_F(ToppTest, BadInputGivesAStatus) {
  const JointPath path = move_one_path();
  ToppLimits negative = planning_limits();
  negative.velocity[1] = -1.0;
  EXPECT_EQ(parameterize(path, *model_, negative).status, ToppStatus::InvalidInput);
  ToppLimits no_torque = planning_limits();
  no_torque.torque[0] = 0.0;
  EXPECT_EQ(parameterize(path, *model_, no_torque).status, ToppStatus::InvalidInput);
  ToppOptions one_interval;
  one_interval.intervals = 1;
  EXPECT_EQ(parameterize(path, *model_, planning_limits(), one_interval).status,
            ToppStatus::InvalidInput);
  // Through a type-2 singularity (A1 = A2 at q1 = q3 + pi ... disassembled before): undefined.
  const ToppResult singular = parameterize(
      JointPath({kCentre, Joints(kCentre[0] + 2.5, kCentre[1] - 2.5)}), *model_, planning_limits());
  EXPECT_EQ(singular.status, ToppStatus::Singular) << singular.message;
  EXPECT_FALSE(singular.message.empty());
  EXPECT_FALSE(singular.motion);
}

}  // namespace
}  // namespace fivebar::trajectory
