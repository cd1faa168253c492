#pragma once

// Seeded random robots anywhere within the physical bounds of model::RobotModel::validate()
// (libs/model/include/fivebar/model/robot_model.hpp), for property tests.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::test {

/// A robot whose every value is drawn within its documented bound (scales log-uniformly), with a
/// chain that closes: the elbow distances reachable by the proximal links, [max(0, d - l1 - l3,
/// |l1 - l3| - d), d + l1 + l3], meet those of the distal pair, [|l2 - l4|, l2 + l4].
inline model::RobotModel random_robot(std::mt19937_64& random) {
  namespace bounds = model::bounds;
  const auto uniform = [&](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random);
  };
  const auto log_uniform = [&](double low, double high) {
    return std::clamp(low * std::pow(high / low, uniform(0.0, 1.0)), low, high);
  };
  model::RobotModel robot = model::dextar();
  robot.name = "random";
  auto& g = robot.geometry;
  for (;;) {
    g.proximal_1 = log_uniform(bounds::kMinLength, bounds::kMaxLength);
    g.proximal_3 = log_uniform(bounds::kMinLength, bounds::kMaxLength);
    g.distal_2 = log_uniform(bounds::kMinLength, bounds::kMaxLength);
    g.base_distance = log_uniform(bounds::kMinLength, bounds::kMaxLength);
    const double elbow_min = std::max({0.0, g.base_distance - g.proximal_1 - g.proximal_3,
                                       std::abs(g.proximal_1 - g.proximal_3) - g.base_distance});
    const double elbow_max = g.base_distance + g.proximal_1 + g.proximal_3;
    const double low =
        std::max({bounds::kMinLength, elbow_min - g.distal_2, g.distal_2 - elbow_max});
    const double high = std::min(bounds::kMaxLength, g.distal_2 + elbow_max);
    if (low > high) continue;
    g.distal_4 = log_uniform(low, high);
    break;
  }
  const double lengths[] = {g.proximal_1, g.distal_2, g.proximal_3, g.distal_4};
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    auto& link = robot.links[i];
    link.mass = log_uniform(1e-3, bounds::kMaxMass);
    link.com_x = lengths[i] * uniform(-1.0, 1.0);
    link.com_y = lengths[i] * uniform(-1.0, 1.0);
    link.inertia_zz = link.mass * lengths[i] * lengths[i] * uniform(0.0, 1.0);
  }
  robot.rotor_inertia = uniform(0.0, bounds::kMaxRotorInertia);
  robot.peak_torque = log_uniform(0.1, bounds::kMaxPeakTorque);

  const double shortest = *std::min_element(std::begin(lengths), std::end(lengths));
  constexpr double kDeg = std::numbers::pi / 180.0;
  auto& lim = robot.interference;
  lim.link_width = shortest * uniform(0.01, 1.0);
  lim.min_proximal_gap = shortest * uniform(0.0, 1.0);
  lim.restricted_angle_min = uniform(0.0, 60.0) * kDeg;
  lim.distal_angle_min = uniform(lim.restricted_angle_min, 89.0 * kDeg);
  lim.distal_angle_max = uniform(91.0, 180.0) * kDeg;
  lim.restricted_angle_max = uniform(lim.distal_angle_max, std::numbers::pi);

  robot.robot = {log_uniform(0.1, bounds::kMaxVelocity), log_uniform(1.0, bounds::kMaxAcceleration),
                 log_uniform(1.0, bounds::kMaxAcceleration), log_uniform(10.0, bounds::kMaxJerk),
                 robot.peak_torque * uniform(0.01, 1.0)};
  const auto within_robot = [&] {
    const auto& hard = robot.robot;
    return model::ConstraintSet{hard.max_velocity * uniform(0.01, 1.0),
                                hard.max_acceleration_kinematic * uniform(0.01, 1.0),
                                hard.max_acceleration_dynamic * uniform(0.01, 1.0),
                                hard.max_jerk * uniform(0.01, 1.0),
                                hard.max_torque * uniform(0.01, 1.0)};
  };
  robot.planning = within_robot();
  robot.restricted = within_robot();
  robot.working_modes.clear();
  for (const model::WorkingMode mode : model::kAllWorkingModes) {
    if (uniform(0.0, 1.0) < 0.5) robot.working_modes.push_back(mode);
  }
  if (robot.working_modes.empty()) robot.working_modes.push_back(model::WorkingMode::MinusPlus);
  return robot;
}

}  // namespace fivebar::test
