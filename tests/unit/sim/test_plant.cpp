#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "fivebar/sim/plant.hpp"

namespace {

using fivebar::model::dextar;
using fivebar::model::ModelError;
using fivebar::sim::Joints;
using fivebar::sim::Plant;
using fivebar::sim::PlantOptions;
using fivebar::sim::PlantStatus;
using fivebar::sim::Vec2;

constexpr double kDeg = std::numbers::pi / 180.0;
/// (0, 330) mm in the -+ mode (DESIGN.md §2).
const Joints kHome(106.378 * kDeg, 73.622 * kDeg);
/// A free swing that stays away from type-2 singularities for several seconds.
const Vec2 kSwing(-4.0, -4.0);

/// Relative drift |E(t) - E(0)| / E(0), max over `seconds` of free motion with internal step h.
double energy_drift(double h, double seconds) {
  PlantOptions options;
  options.step = h;
  Plant plant(dextar(), options, kHome, kSwing);
  const double e0 = plant.kinetic_energy();
  double drift = 0.0;
  for (int k = 0; k < static_cast<int>(std::lround(seconds / 1e-2)); ++k) {
    EXPECT_EQ(plant.advance(1e-2), PlantStatus::Ok);
    drift = std::max(drift, std::abs(plant.kinetic_energy() - e0) / e0);
  }
  return drift;
}

TEST(Plant, FreeMotionConservesEnergyWithFourthOrderDrift) {
  // 2 s of free motion: the default 0.1 ms step keeps the energy to a few parts per billion.
  const double fine_step = energy_drift(1e-4, 2.0);
  std::printf("relative energy drift over 2 s: %.3g (0.1 ms step)\n", fine_step);
  EXPECT_LT(fine_step, 1e-8);
  // RK4: halving the step divides the drift by about 2^4.
  const double coarse = energy_drift(2e-3, 2.0);
  const double fine = energy_drift(1e-3, 2.0);
  std::printf("relative energy drift: %.3g (2 ms), %.3g (1 ms), ratio %.1f\n", coarse, fine,
              coarse / fine);
  EXPECT_GT(fine, 1e-12);  // well above rounding, so the ratio measures the method
  EXPECT_GT(coarse / fine, 10.0);
  EXPECT_LT(coarse / fine, 24.0);
}

TEST(Plant, FrictionDissipatesWhatTheEnergyBalanceSays) {
  PlantOptions options;
  options.friction.viscous = Vec2(0.02, 0.03);
  options.friction.coulomb = Vec2(0.2, 0.1);
  Plant plant(dextar(), options, kHome, kSwing);
  const double e0 = plant.kinetic_energy();
  double previous = e0, dissipated = 0.0;
  // dE/dt = -qd . f(qd): the friction power integrated by the trapezoid rule on a fine grid.
  double power = plant.velocity().dot(options.friction.torque(plant.velocity()));
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(plant.advance(1e-4), PlantStatus::Ok);
    const double next_power = plant.velocity().dot(options.friction.torque(plant.velocity()));
    dissipated += 0.5 * (power + next_power) * 1e-4;
    power = next_power;
    const double energy = plant.kinetic_energy();
    EXPECT_LE(energy, previous + 1e-12);
    previous = energy;
  }
  EXPECT_LT(previous, 0.9 * e0);
  EXPECT_NEAR(e0 - previous, dissipated, 1e-4 * e0);
}

TEST(Plant, DisabledDrivesApplyNoTorqueAndCommandsSaturate) {
  Plant plant(dextar(), PlantOptions{}, kHome);
  EXPECT_EQ(plant.write_torque(Vec2(100.0, -100.0)), PlantStatus::Ok);
  EXPECT_EQ(plant.applied_torque(), Vec2::Zero());
  ASSERT_EQ(plant.advance(0.01), PlantStatus::Ok);
  EXPECT_EQ(plant.position(), kHome);
  EXPECT_EQ(plant.velocity(), Vec2::Zero());

  plant.enable();
  EXPECT_DOUBLE_EQ(plant.applied_torque()[0], 60.6);
  EXPECT_DOUBLE_EQ(plant.applied_torque()[1], -60.6);
  EXPECT_EQ(plant.saturation_count()[0], 1);
  EXPECT_EQ(plant.write_torque(Vec2(10.0, 0.0)), PlantStatus::Ok);
  EXPECT_EQ(plant.saturation_count()[0], 1);
  EXPECT_DOUBLE_EQ(plant.applied_torque()[0], 10.0);

  // From rest, over one short step the motion is qdd = M^-1 tau (c = 0 at rest).
  const auto qdd = plant.model().forward(kHome, Vec2::Zero(), Vec2(10.0, 0.0)).value;
  ASSERT_EQ(plant.advance(1e-4), PlantStatus::Ok);
  EXPECT_NEAR(plant.velocity()[0], qdd[0] * 1e-4, 1e-3 * std::abs(qdd[0] * 1e-4));

  EXPECT_EQ(plant.write_torque(Vec2(std::nan(""), 1.0)), PlantStatus::InvalidCommand);
  EXPECT_EQ(plant.applied_torque(), Vec2::Zero());
  plant.disable();
  EXPECT_EQ(plant.applied_torque(), Vec2::Zero());
}

TEST(Plant, EncoderQuantizesAndWraps) {
  PlantOptions options;
  options.counts_per_turn = 4096;
  options.counter_offset = {0xFFFFFFFFu - 499u, 100u};
  Plant plant(dextar(), options, kHome, Vec2(-20.0, 0.0));
  const double counts_per_radian = 4096.0 / (2.0 * std::numbers::pi);
  const auto expected = [&](int j) {
    return static_cast<std::int64_t>(std::floor(plant.position()[j] * counts_per_radian + 0.5));
  };
  // Joint 1 starts at +1210 counts: the counter reads offset + 1210, past 2^32, so it wrapped.
  auto reading = plant.read_encoders();
  EXPECT_EQ(expected(0), 1210);
  EXPECT_EQ(reading.counts[0], 710u);
  EXPECT_EQ(reading.counts[1], static_cast<std::uint32_t>(100 + expected(1)));
  // q1 decreasing by about 2 rad (1300 counts) crosses the wrap back.
  ASSERT_EQ(plant.advance(0.1), PlantStatus::Ok);
  reading = plant.read_encoders();
  EXPECT_LT(expected(0), 0);
  EXPECT_EQ(reading.counts[0], static_cast<std::uint32_t>(expected(0) + 0xFFFFFFFFll - 499));
  EXPECT_DOUBLE_EQ(reading.time, 0.1);

  // A narrow counter wraps modulo its width.
  options.counter_bits = 10;
  options.counter_offset = {0, 0};
  Plant narrow(dextar(), options, kHome);
  EXPECT_EQ(narrow.read_encoders().counts[0],
            static_cast<std::uint32_t>(std::floor(kHome[0] * counts_per_radian + 0.5)) % 1024u);
}

TEST(Plant, NoiseIsSeeded) {
  PlantOptions options;
  options.encoder_noise = 3.0;
  Plant a(dextar(), options, kHome), b(dextar(), options, kHome);
  options.seed = 2;
  Plant c(dextar(), options, kHome);
  bool differs = false;
  for (int k = 0; k < 20; ++k) {
    const auto ra = a.read_encoders(), rb = b.read_encoders(), rc = c.read_encoders();
    EXPECT_EQ(ra.counts, rb.counts);
    differs = differs || ra.counts != rc.counts;
  }
  EXPECT_TRUE(differs);
}

TEST(Plant, MismatchScalesTheModel) {
  PlantOptions options;
  options.mass_scale = 1.1;
  options.inertia_scale = 1.1;
  Plant nominal(dextar(), PlantOptions{}, kHome), heavy(dextar(), options, kHome);
  // Masses and inertias scaled together scale the whole mass matrix.
  const auto m0 = nominal.model().mass_matrix(kHome).value;
  const auto m1 = heavy.model().mass_matrix(kHome).value;
  EXPECT_LT((m1 - 1.1 * m0).norm(), 1e-12 * m0.norm());
}

TEST(Plant, RejectsBadOptionsAndStates) {
  const auto with = [](auto change) {
    PlantOptions options;
    change(options);
    return options;
  };
  EXPECT_THROW(Plant(dextar(), with([](PlantOptions& o) { o.step = 0.0; }), kHome), ModelError);
  EXPECT_THROW(Plant(dextar(), with([](PlantOptions& o) { o.mass_scale = -1.0; }), kHome),
               ModelError);
  EXPECT_THROW(Plant(dextar(), with([](PlantOptions& o) { o.friction.viscous[0] = -0.1; }), kHome),
               ModelError);
  EXPECT_THROW(Plant(dextar(), with([](PlantOptions& o) { o.counter_bits = 40; }), kHome),
               ModelError);
  EXPECT_THROW(Plant(dextar(), with([](PlantOptions& o) { o.counts_per_turn = 1; }), kHome),
               ModelError);
  EXPECT_THROW(Plant(dextar(), PlantOptions{}, Joints(std::nan(""), 0.0)), ModelError);
  // q1 = pi, q3 = 0: the elbows are 0.735 m apart, more than two distal lengths: disassembled.
  EXPECT_THROW(Plant(dextar(), PlantOptions{}, Joints(std::numbers::pi, 0.0)), ModelError);
  Plant plant(dextar(), PlantOptions{}, kHome);
  EXPECT_EQ(plant.advance(-1.0), PlantStatus::InvalidCommand);
  EXPECT_EQ(plant.time(), 0.0);
}

}  // namespace
