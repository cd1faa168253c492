#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fivebar/control/controller.hpp"

namespace {

using fivebar::control::ComputedTorque;
using fivebar::control::ControllerOptions;
using fivebar::control::ControlStatus;
using fivebar::control::Gains;
using fivebar::control::Joints;
using fivebar::control::Vec2;
using fivebar::dynamics::DynamicModel;
using fivebar::trajectory::JointState;

constexpr double kDeg = std::numbers::pi / 180.0;
const Joints kHome(106.378 * kDeg, 73.622 * kDeg);

TEST(Gains, TriplePoleOfEquations5_5To5_7) {
  const Gains g = Gains::from_pole(60.0);
  EXPECT_DOUBLE_EQ(g.kd, 180.0);
  EXPECT_DOUBLE_EQ(g.kp, 10800.0);
  EXPECT_DOUBLE_EQ(g.ki, 216000.0);
  // s^3 + kd s^2 + kp s + ki = (s + lambda)^3: its value and two derivatives vanish at -lambda.
  const double s = -60.0;
  EXPECT_NEAR(s * s * s + g.kd * s * s + g.kp * s + g.ki, 0.0, 1e-6);
  EXPECT_NEAR(3 * s * s + 2 * g.kd * s + g.kp, 0.0, 1e-9);
  EXPECT_NEAR(6 * s + 2 * g.kd, 0.0, 1e-12);
  EXPECT_THROW(Gains::from_pole(0.0), std::invalid_argument);
}

TEST(ComputedTorque, OnTrackItIsInverseDynamicsPlusFriction) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions options;
  options.friction.viscous = Vec2(0.1, 0.2);
  options.mid_period_model = false;  // the model at the measured state itself
  ComputedTorque controller(model, options);
  const JointState desired{kHome, Vec2(3.0, -2.0), Vec2(100.0, 50.0)};
  const auto out = controller.compute(desired, desired.position, desired.velocity, 1e-3);
  ASSERT_EQ(out.status, ControlStatus::Ok);
  const Vec2 expected =
      model.inverse(desired.position, desired.velocity, desired.acceleration).value +
      Vec2(0.3, -0.4);
  EXPECT_LT((out.torque - expected).norm(), 1e-12);
  EXPECT_EQ(out.error, Vec2::Zero());
}

TEST(ComputedTorque, ErrorTermsFollowTheGains) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions options;
  options.mid_period_model = false;
  ComputedTorque controller(model, options);
  const JointState desired{kHome + Vec2(1e-3, 0.0), Vec2::Zero(), Vec2::Zero()};
  const auto out = controller.compute(desired, kHome, Vec2::Zero(), 1e-3);
  const auto mass = model.mass_matrix(kHome).value;
  const Gains g = controller.gains();
  const Vec2 u(g.kp * 1e-3 + g.ki * 1e-6, 0.0);
  EXPECT_LT((out.torque - mass * u).norm(), 1e-12);
  EXPECT_NEAR(controller.integral()[0], 1e-6, 1e-18);
}

TEST(ComputedTorque, SaturationClampsAndStopsTheIntegralWindingUp) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions options;
  options.torque_limit = 5.0;
  ComputedTorque controller(model, options);
  const JointState far{kHome + Vec2(0.5, -0.5), Vec2::Zero(), Vec2::Zero()};
  for (int k = 0; k < 100; ++k) {
    const auto out = controller.compute(far, kHome, Vec2::Zero(), 1e-3);
    ASSERT_TRUE(out.saturated[0] && out.saturated[1]);
    EXPECT_DOUBLE_EQ(std::abs(out.torque[0]), 5.0);
    EXPECT_DOUBLE_EQ(std::abs(out.torque[1]), 5.0);
  }
  EXPECT_EQ(controller.integral(), Vec2::Zero());
  // Unsaturated, the integral is bounded by max_integral_acceleration / ki.
  options.torque_limit = 1e6;
  ComputedTorque free_controller(model, options);
  for (int k = 0; k < 1000; ++k) free_controller.compute(far, kHome, Vec2::Zero(), 1e-3);
  EXPECT_NEAR(free_controller.integral()[0], 200.0 / 216000.0, 1e-15);
}

TEST(ComputedTorque, ReportsBadInputWithZeroTorque) {
  const DynamicModel model(fivebar::model::dextar());
  ComputedTorque controller(model, ControllerOptions{});
  const JointState desired{kHome, Vec2::Zero(), Vec2::Zero()};
  auto out = controller.compute(desired, Joints(std::nan(""), 0.0), Vec2::Zero(), 1e-3);
  EXPECT_EQ(out.status, ControlStatus::InvalidInput);
  EXPECT_EQ(out.torque, Vec2::Zero());
  out = controller.compute(desired, kHome, Vec2::Zero(), 0.0);
  EXPECT_EQ(out.status, ControlStatus::InvalidInput);
  ControllerOptions bad;
  bad.pole = -1.0;
  EXPECT_THROW(ComputedTorque(model, bad), std::invalid_argument);
  EXPECT_EQ(controller.integral(), Vec2::Zero());
}

}  // namespace
