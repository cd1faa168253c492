#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fivebar/trajectory/straight_line.hpp"

namespace fivebar::trajectory {
namespace {

/// Steps through a profile and checks position, velocity and acceleration against finite
/// differences of the levels above, the limits, and rest at both ends.
void check_profile(const StraightLine& line, const JointLimits& limits, bool jerk_limited) {
  const double total = line.duration();
  const double dt = total / 20000.0;
  double peak_velocity = 0.0;      // of |v_j| / its limit [-]
  double peak_acceleration = 0.0;  // of |a_j| / its limit [-]
  JointState previous = line.at(0.0);
  EXPECT_LT((previous.position - line.start()).norm(), 1e-12);
  EXPECT_LT(previous.velocity.norm(), 1e-12);
  for (int i = 1; i <= 20000; ++i) {
    const JointState now = line.at(i * dt);
    // Trapezoidal: position and velocity continuous; smoothed: acceleration too.
    const Joints mean_velocity = (now.position - previous.position) / dt;
    EXPECT_LT((mean_velocity - 0.5 * (now.velocity + previous.velocity)).norm(),
              limits.acceleration.maxCoeff() * dt + 1e-9)
        << "t = " << i * dt;
    if (jerk_limited) {
      EXPECT_LT((now.acceleration - previous.acceleration)
                    .cwiseAbs()
                    .cwiseQuotient(limits.jerk * dt * 1.0001 + Joints::Constant(1e-9))
                    .maxCoeff(),
                1.0)
          << "acceleration jumps at t = " << i * dt;
    }
    peak_velocity =
        std::max(peak_velocity, now.velocity.cwiseAbs().cwiseQuotient(limits.velocity).maxCoeff());
    peak_acceleration =
        std::max(peak_acceleration,
                 now.acceleration.cwiseAbs().cwiseQuotient(limits.acceleration).maxCoeff());
    previous = now;
  }
  EXPECT_LT((previous.position - line.goal()).norm(), 1e-9);
  EXPECT_LT(previous.velocity.norm(), 1e-9);
  EXPECT_LE(peak_velocity, 1.0 + 1e-9);
  EXPECT_LE(peak_acceleration, 1.0 + 1e-9);
  // Minimum time: the binding limit is reached by the joint that moves the most.
  EXPECT_TRUE(peak_velocity > 0.999 || peak_acceleration > 0.999 || jerk_limited);
}

TEST(StraightLine, TrapezoidClosedFormDurations) {
  const JointLimits limits{52.0, 220.0, 60000.0};
  // Long move: v^2/a = 12.3 rad < 20 rad, so it cruises: T = d/v + v/a.
  const StraightLine cruise(Joints(0.0, 0.0), Joints(20.0, -5.0), limits,
                            StraightLine::Shape::Trapezoid);
  EXPECT_NEAR(cruise.duration(), 20.0 / 52.0 + 52.0 / 220.0, 1e-12);
  // Short move: T = 2 sqrt(d / a).
  const StraightLine short_move(Joints(1.0, 2.0), Joints(0.0, 3.5), limits,
                                StraightLine::Shape::Trapezoid);
  EXPECT_NEAR(short_move.duration(), 2.0 * std::sqrt(1.5 / 220.0), 1e-12);
}

TEST(StraightLine, ProfilesRespectLimitsAndEndAtRest) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> angle(-9.0, 9.0);
  const JointLimits limits{52.0, 220.0, 60000.0};
  for (int i = 0; i < 40; ++i) {
    const Joints start(angle(random), angle(random));
    const Joints goal(angle(random), angle(random));
    const StraightLine trapezoid(start, goal, limits, StraightLine::Shape::Trapezoid);
    const StraightLine smoothed(start, goal, limits, StraightLine::Shape::Smoothed);
    check_profile(trapezoid, limits, false);
    check_profile(smoothed, limits, true);
    // Bounding the jerk never makes the motion faster.
    EXPECT_GE(smoothed.duration(), trapezoid.duration() - 1e-12);
    // Both joints move along the line: the state stays on the segment.
    const JointState middle = smoothed.at(0.37 * smoothed.duration());
    const Joints delta = goal - start;
    const Joints offset = middle.position - start;
    EXPECT_NEAR(offset.x() * delta.y() - offset.y() * delta.x(), 0.0, 1e-9);
  }
}

TEST(StraightLine, SmoothedCoversAllPhaseCases) {
  // Low jerk: acceleration limit never reached; tiny move: no cruise; long move: all seven phases.
  for (const auto& [distance, limits] : {std::pair{0.001, JointLimits{52.0, 220.0, 60000.0}},
                                         std::pair{0.5, JointLimits{52.0, 220.0, 60000.0}},
                                         std::pair{30.0, JointLimits{52.0, 220.0, 60000.0}},
                                         std::pair{3.0, JointLimits{52.0, 1000.0, 500.0}},
                                         std::pair{30.0, JointLimits{5.0, 1000.0, 100.0}}}) {
    const StraightLine line(Joints(0.0, 0.0), Joints(distance, 0.0), limits,
                            StraightLine::Shape::Smoothed);
    check_profile(line, limits, true);
  }
}

// Issue 24: limits per joint. Motor 1 moves twice as far as motor 2; with motor 2 held to 4 rad/s
// and motor 1 to 10, motor 2 cruises at its own limit and motor 1 at twice that, below its own.
TEST(StraightLine, EachJointIsHeldToItsOwnLimits) {
  const Joints start(0.0, 0.0), goal(6.0, 3.0);
  const StraightLine line(start, goal, Eigen::Vector2d(10.0, 4.0), Eigen::Vector2d(220.0, 220.0),
                          Eigen::Vector2d(6e4, 6e4), StraightLine::Shape::Trapezoid);
  Eigen::Vector2d peak = Eigen::Vector2d::Zero();  // [rad/s]
  for (double t = 0.0; t <= line.duration(); t += 1e-3)
    peak = peak.cwiseMax(line.at(t).velocity.cwiseAbs());
  EXPECT_NEAR(peak[1], 4.0, 1e-9);
  EXPECT_NEAR(peak[0], 8.0, 1e-9);
  EXPECT_NEAR(line.duration(), 3.0 / 4.0 + 4.0 / 110.0, 1e-12);  // s: v = 4/3, a = 220/6
  // The same limits on both joints as one value give the same line as JointLimits.
  const StraightLine both(start, goal, Eigen::Vector2d::Constant(4.0),
                          Eigen::Vector2d::Constant(220.0), Eigen::Vector2d::Constant(6e4),
                          StraightLine::Shape::Smoothed);
  EXPECT_EQ(both.duration(),
            StraightLine(start, goal, {4.0, 220.0, 6e4}, StraightLine::Shape::Smoothed).duration());
}

TEST(StraightLine, ZeroLengthAndBadLimits) {
  const JointLimits limits{52.0, 220.0, 60000.0};
  const StraightLine still(Joints(1.0, 1.0), Joints(1.0, 1.0), limits,
                           StraightLine::Shape::Smoothed);
  EXPECT_EQ(still.duration(), 0.0);
  EXPECT_EQ(still.at(0.5).position, Joints(1.0, 1.0));
  EXPECT_THROW(
      StraightLine(Joints(0, 0), Joints(1, 1), {0.0, 1.0, 1.0}, StraightLine::Shape::Trapezoid),
      std::invalid_argument);
  EXPECT_THROW(StraightLine(Joints(NAN, 0), Joints(1, 1), limits, StraightLine::Shape::Trapezoid),
               std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::trajectory
