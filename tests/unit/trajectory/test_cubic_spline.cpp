#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fivebar/trajectory/cubic_spline.hpp"

namespace fivebar::trajectory {
namespace {

struct RandomPath {
  std::vector<Joints> waypoints;
  std::vector<double> durations;
};

/// n + 1 seeded waypoints (a few radians apart) and n durations of 20-200 ms.
RandomPath random_path(std::mt19937_64& random, int n) {
  std::uniform_real_distribution<double> step(-2.0, 2.0);
  std::uniform_real_distribution<double> time(0.02, 0.2);
  RandomPath path;
  path.waypoints.push_back(Joints(step(random), step(random)));
  for (int i = 0; i < n; ++i) {
    path.waypoints.push_back(path.waypoints.back() + Joints(step(random), step(random)));
    path.durations.push_back(time(random));
  }
  return path;
}

/// Waypoint counts the property tests run on: the single interval and longer paths.
constexpr int kIntervals[] = {1, 2, 3, 5, 12};

TEST(CubicSpline, PassesThroughEveryWaypointAtItsTime) {
  std::mt19937_64 random(11);
  for (const int n : kIntervals) {
    const RandomPath path = random_path(random, n);
    const CubicSplineMotion spline(path.waypoints, path.durations);
    double time = 0.0;
    for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
      EXPECT_NEAR(spline.waypoint_time(i), time, 1e-12);
      EXPECT_LT((spline.at(time).position - path.waypoints[i]).norm(), 1e-10)
          << "n = " << n << ", waypoint " << i;
      if (i < path.durations.size()) time += path.durations[i];
    }
    EXPECT_NEAR(spline.duration(), time, 1e-12);
    EXPECT_EQ(spline.pieces().size(), path.durations.size() + 2);
  }
}

TEST(CubicSpline, RestsAtBothEnds) {
  std::mt19937_64 random(12);
  for (const int n : kIntervals) {
    const RandomPath path = random_path(random, n);
    const CubicSplineMotion spline(path.waypoints, path.durations);
    for (const double t : {0.0, spline.duration()}) {
      const JointState state = spline.at(t);
      EXPECT_LT(state.velocity.cwiseAbs().maxCoeff(), 1e-9) << "n = " << n << ", t = " << t;
      EXPECT_LT(state.acceleration.cwiseAbs().maxCoeff(), 1e-8) << "n = " << n << ", t = " << t;
    }
    // Outside [0, T] the motion holds its end states.
    EXPECT_LT((spline.at(-1.0).position - spline.waypoints().front()).norm(), 1e-12);
    EXPECT_LT((spline.at(spline.duration() + 1.0).position - spline.waypoints().back()).norm(),
              1e-10);
  }
}

TEST(CubicSpline, IsTwiceContinuouslyDifferentiableAtTheKnots) {
  std::mt19937_64 random(13);
  for (const int n : kIntervals) {
    const RandomPath path = random_path(random, n);
    const CubicSplineMotion spline(path.waypoints, path.durations);
    const JointPeaks peaks = spline.peaks();
    const double eps = 1e-7;
    const auto& knots = spline.knot_times();
    for (std::size_t k = 1; k + 1 < knots.size(); ++k) {
      const JointState left = spline.at(knots[k] - eps);
      const JointState right = spline.at(knots[k] + eps);
      // Across 2 eps each level may change by at most 2 eps times the level above; the jerk
      // alone may jump.
      EXPECT_LT((right.position - left.position).cwiseAbs().maxCoeff(),
                2.0 * eps * peaks.velocity.maxCoeff() + 1e-12)
          << "knot " << k;
      EXPECT_LT((right.velocity - left.velocity).cwiseAbs().maxCoeff(),
                2.0 * eps * peaks.acceleration.maxCoeff() + 1e-9)
          << "knot " << k;
      EXPECT_LT((right.acceleration - left.acceleration).cwiseAbs().maxCoeff(),
                2.0 * eps * peaks.jerk.maxCoeff() + 1e-6)
          << "knot " << k;
      // The pieces themselves meet exactly.
      const CubicPiece& before = spline.pieces()[k - 1];
      const JointState end = before.at(before.length);
      const JointState start = spline.pieces()[k].at(0.0);
      const double scale = 1.0 + peaks.acceleration.maxCoeff();
      EXPECT_LT((end.position - start.position).norm(), 1e-10 * scale);
      EXPECT_LT((end.velocity - start.velocity).norm(), 1e-10 * scale);
      EXPECT_LT((end.acceleration - start.acceleration).norm(), 1e-9 * scale);
    }
  }
}

TEST(CubicSpline, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 random(14);
  const RandomPath path = random_path(random, 6);
  const CubicSplineMotion spline(path.waypoints, path.durations);
  const double dt = 1e-6;
  std::uniform_real_distribution<double> when(dt, spline.duration() - dt);
  for (int i = 0; i < 500; ++i) {
    const double t = when(random);
    const JointState before = spline.at(t - dt);
    const JointState now = spline.at(t);
    const JointState after = spline.at(t + dt);
    const JointPeaks peaks = spline.peaks();
    EXPECT_LT(((after.position - before.position) / (2 * dt) - now.velocity).norm(),
              1e-6 * (1.0 + peaks.velocity.maxCoeff()));
    EXPECT_LT(((after.velocity - before.velocity) / (2 * dt) - now.acceleration).norm(),
              1e-5 * (1.0 + peaks.acceleration.maxCoeff()));
    // The jerk is piecewise constant: its central difference is exact unless a knot lies between.
    const Joints jerk = (after.acceleration - before.acceleration) / (2 * dt);
    if ((after.jerk - before.jerk).norm() == 0.0) {
      EXPECT_LT((jerk - now.jerk).norm(), 1e-4 * (1.0 + peaks.jerk.maxCoeff())) << "t = " << t;
    }
  }
}

/// The same spline from the full 4 coefficients per piece linear system, solved densely: position
/// at the known knots, continuity of position, velocity and acceleration at every interior knot,
/// rest at both ends.
Eigen::VectorXd dense_coefficients(const CubicSplineMotion& spline, int joint) {
  const auto& pieces = spline.pieces();
  const int m = static_cast<int>(pieces.size());
  const int size = 4 * m;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(size);
  int row = 0;
  // Row vectors of q, qd, qdd of piece p at tau.
  const auto level = [&](int p, double tau, int derivative, double sign) {
    const double basis[3][4] = {
        {1, tau, tau * tau, tau * tau * tau}, {0, 1, 2 * tau, 3 * tau * tau}, {0, 0, 2, 6 * tau}};
    for (int c = 0; c < 4; ++c) a(row, 4 * p + c) += sign * basis[derivative][c];
  };
  const int n = static_cast<int>(spline.waypoints().size()) - 1;
  const auto known_position = [&](int knot) -> std::optional<double> {
    if (knot == 0) return spline.waypoints().front()[joint];
    if (knot == m) return spline.waypoints().back()[joint];
    if (knot == 1 || knot == m - 1) return std::nullopt;  // the free extra knots
    return spline.waypoints()[static_cast<std::size_t>(knot - 1)][joint];
  };
  for (int derivative = 0; derivative < 3; ++derivative) {
    level(0, 0.0, derivative, 1.0);
    b[row++] = derivative == 0 ? *known_position(0) : 0.0;
    level(m - 1, pieces[m - 1].length, derivative, 1.0);
    b[row++] = derivative == 0 ? *known_position(m) : 0.0;
  }
  for (int knot = 1; knot < m; ++knot) {
    if (const auto y = known_position(knot)) {
      level(knot, 0.0, 0, 1.0);
      b[row++] = *y;
    }
    for (int derivative = 0; derivative < 3; ++derivative) {
      level(knot - 1, pieces[knot - 1].length, derivative, 1.0);
      level(knot, 0.0, derivative, -1.0);
      ++row;
    }
  }
  EXPECT_EQ(row, size) << "n = " << n;
  return a.fullPivLu().solve(b);
}

TEST(CubicSpline, MatchesTheDenseLinearSystem) {
  std::mt19937_64 random(15);
  for (const int n : kIntervals) {
    const RandomPath path = random_path(random, n);
    const CubicSplineMotion spline(path.waypoints, path.durations);
    for (int joint = 0; joint < 2; ++joint) {
      const Eigen::VectorXd dense = dense_coefficients(spline, joint);
      for (std::size_t p = 0; p < spline.pieces().size(); ++p) {
        const CubicPiece& piece = spline.pieces()[p];
        const double ours[4] = {piece.c0[joint], piece.c1[joint], piece.c2[joint], piece.c3[joint]};
        for (int c = 0; c < 4; ++c) {
          EXPECT_NEAR(ours[c], dense[static_cast<Eigen::Index>(4 * p) + c],
                      1e-7 * (1.0 + std::abs(ours[c])))
              << "n = " << n << ", piece " << p << ", coefficient " << c;
        }
      }
    }
  }
}

TEST(CubicSpline, ExtraKnotsSplitTheEndIntervals) {
  const std::vector<Joints> waypoints{Joints(0, 0), Joints(1, 0), Joints(2, 1), Joints(2, 2)};
  const std::vector<double> durations{0.2, 0.1, 0.4};
  const CubicSplineMotion spline(waypoints, durations);
  const std::vector<double> expected{0.0, 0.1, 0.2, 0.3, 0.5, 0.7};
  ASSERT_EQ(spline.knot_times().size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(spline.knot_times()[k], expected[k], 1e-15);
  }
}

TEST(CubicSpline, TwoWaypointsFollowTheClosedForm) {
  // One interval T split in thirds: knot accelerations 0, 9 D/T^2, -9 D/T^2, 0.
  const Joints delta(1.5, -0.5);
  const double total = 0.3;
  const std::vector<double> durations{total};
  const CubicSplineMotion spline({Joints(0.2, 0.1), Joints(0.2, 0.1) + delta}, durations);
  const JointPeaks peaks = spline.peaks();
  for (int joint = 0; joint < 2; ++joint) {
    const double d = std::abs(delta[joint]);
    EXPECT_NEAR(peaks.acceleration[joint], 9.0 * d / (total * total), 1e-9);
    // The middle piece swings from 9 D/T^2 to -9 D/T^2 in T/3.
    EXPECT_NEAR(peaks.jerk[joint], 54.0 * d / (total * total * total), 1e-7);
    // The velocity peaks at the middle: the area under the acceleration up to T/2.
    EXPECT_NEAR(peaks.velocity[joint], 2.25 * d / total, 1e-9);
  }
  EXPECT_LT((spline.at(0.5 * total).position - (Joints(0.2, 0.1) + 0.5 * delta)).norm(), 1e-12);
}

TEST(CubicSpline, ExactPeaksMatchDenseSampling) {
  std::mt19937_64 random(16);
  for (int trial = 0; trial < 30; ++trial) {
    const RandomPath path = random_path(random, 1 + trial % 9);
    const CubicSplineMotion spline(path.waypoints, path.durations);
    const JointPeaks exact = spline.peaks();
    JointPeaks sampled;
    const int samples = 200000;
    for (int i = 0; i <= samples; ++i) {
      const JointState s = spline.at(spline.duration() * i / samples);
      sampled.include({s.velocity.cwiseAbs(), s.acceleration.cwiseAbs(), s.jerk.cwiseAbs()});
    }
    const double dt = spline.duration() / samples;
    for (int joint = 0; joint < 2; ++joint) {
      // Sampling never exceeds the exact peak and misses it by at most a step's worth.
      EXPECT_LE(sampled.velocity[joint], exact.velocity[joint] * (1 + 1e-12));
      EXPECT_GE(sampled.velocity[joint],
                exact.velocity[joint] - exact.acceleration[joint] * dt - 1e-12);
      EXPECT_LE(sampled.acceleration[joint], exact.acceleration[joint] * (1 + 1e-12));
      EXPECT_GE(sampled.acceleration[joint],
                exact.acceleration[joint] - exact.jerk[joint] * dt - 1e-9);
      EXPECT_NEAR(sampled.jerk[joint], exact.jerk[joint], 1e-9 * exact.jerk[joint]);
    }
  }
}

TEST(CubicSpline, UniformTimeScalingDividesTheDerivatives) {
  std::mt19937_64 random(17);
  RandomPath path = random_path(random, 7);
  CubicSplineMotion spline(path.waypoints, path.durations);
  const JointPeaks before = spline.peaks();
  const double k = 1.7;
  for (double& h : path.durations) h *= k;
  spline.set_durations(path.durations);
  const JointPeaks after = spline.peaks();
  EXPECT_LT((after.velocity * k - before.velocity).norm(), 1e-9 * before.velocity.norm());
  EXPECT_LT((after.acceleration * k * k - before.acceleration).norm(),
            1e-9 * before.acceleration.norm());
  EXPECT_LT((after.jerk * k * k * k - before.jerk).norm(), 1e-9 * before.jerk.norm());
  // Re-timing gives the spline a fresh construction gives.
  const CubicSplineMotion fresh(path.waypoints, path.durations);
  EXPECT_LT((fresh.at(0.37).position - spline.at(0.37).position).norm(), 1e-14);
}

TEST(CubicSpline, RejectsBadInputWithClearErrors) {
  const std::vector<Joints> two{Joints(0, 0), Joints(1, 1)};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  const std::vector<double> one_step{0.1};
  EXPECT_NE(message([&] {
              CubicSplineMotion({Joints(0, 0)}, std::vector<double>{});
            }).find("at least 2 waypoints"),
            std::string::npos);
  EXPECT_NE(message([&] {
              CubicSplineMotion({Joints(0, 0), Joints(nan, 1)}, one_step);
            }).find("waypoint 1 is not finite"),
            std::string::npos);
  EXPECT_NE(message([&] {
              CubicSplineMotion(two, std::vector<double>{0.1, 0.2});
            }).find("need 1 interval durations, got 2"),
            std::string::npos);
  for (const double bad : {0.0, -0.1, nan, std::numeric_limits<double>::infinity()}) {
    EXPECT_NE(message([&] {
                CubicSplineMotion(two, std::vector<double>{bad});
              }).find("interval duration 0 must be positive and finite"),
              std::string::npos)
        << bad;
  }
  // A rejected re-timing leaves the spline as it was.
  CubicSplineMotion spline(two, one_step);
  EXPECT_THROW(spline.set_durations(std::vector<double>{-1.0}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(spline.duration(), 0.1);
  EXPECT_LT((spline.at(0.1).position - two[1]).norm(), 1e-12);
}

}  // namespace
}  // namespace fivebar::trajectory
