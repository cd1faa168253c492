#include "fivebar/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace fivebar::sim {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw model::ModelError("plant options: " + what);
}

}  // namespace

std::string_view to_string(PlantStatus status) {
  switch (status) {
    case PlantStatus::Ok:
      return "ok";
    case PlantStatus::InvalidCommand:
      return "torque command or duration is not a finite number: ignored";
    case PlantStatus::ModelFailure:
      return "forward dynamics undefined at the plant state: not advanced";
  }
  return "unknown status";
}

void PlantOptions::validate() const {
  require(std::isfinite(step) && step > 0.0 && step <= 0.01, "step must be in (0, 0.01] s");
  require(std::isfinite(mass_scale) && mass_scale > 0.0, "mass_scale must be positive");
  require(std::isfinite(inertia_scale) && inertia_scale > 0.0, "inertia_scale must be positive");
  require(friction.valid(), "friction coefficients must be >= 0, coulomb_velocity > 0");
  require(counts_per_turn >= 4 && counts_per_turn <= (std::int64_t{1} << 40),
          "counts_per_turn must be in [4, 2^40]");
  require(counter_bits >= 2 && counter_bits <= 32, "counter_bits must be in [2, 32]");
  require(std::isfinite(encoder_noise) && encoder_noise >= 0.0, "encoder_noise must be >= 0");
  require(std::isfinite(torque_limit) && torque_limit >= 0.0, "torque_limit must be >= 0");
}

model::RobotModel scaled_robot(const model::RobotModel& robot, double mass_scale,
                               double inertia_scale) {
  model::RobotModel scaled = robot;
  for (auto& link : scaled.links) {
    link.mass *= mass_scale;
    link.inertia_zz *= inertia_scale;
  }
  scaled.rotor_inertia *= inertia_scale;
  return scaled;
}

Plant::Plant(const model::RobotModel& robot, const PlantOptions& options, const Joints& q0,
             const Vec2& qd0)
    : options_((options.validate(), options)),
      model_(scaled_robot(robot, options.mass_scale, options.inertia_scale)),
      torque_limit_(options.torque_limit > 0.0 ? options.torque_limit : robot.peak_torque),
      q_(q0),
      qd_(qd0),
      random_(options.seed) {
  Vec2 qdd;
  if (!q0.allFinite() || !qd0.allFinite() || !acceleration(q_, qd_, qdd)) {
    throw model::ModelError("plant: the initial state is not a valid configuration");
  }
}

PlantStatus Plant::write_torque(const Vec2& tau) {
  if (!tau.allFinite()) {
    command_.setZero();
    return PlantStatus::InvalidCommand;
  }
  for (int j = 0; j < 2; ++j) {
    if (std::abs(tau[j]) > torque_limit_) ++saturations_[static_cast<std::size_t>(j)];
    command_[j] = std::clamp(tau[j], -torque_limit_, torque_limit_);
  }
  return PlantStatus::Ok;
}

Vec2 Plant::applied_torque() const {
  return enabled_ ? command_ : Vec2::Zero();
}

bool Plant::acceleration(const Joints& q, const Vec2& qd, Vec2& qdd) const {
  const auto result =
      model_.forward(q, qd, applied_torque() + disturbance_ - options_.friction.torque(qd));
  qdd = result.value;
  return result.ok();
}

bool Plant::rk4_step(double h) {
  Vec2 a1, a2, a3, a4;
  const Vec2 v1 = qd_;
  if (!acceleration(q_, v1, a1)) return false;
  const Vec2 v2 = qd_ + 0.5 * h * a1;
  if (!acceleration(q_ + 0.5 * h * v1, v2, a2)) return false;
  const Vec2 v3 = qd_ + 0.5 * h * a2;
  if (!acceleration(q_ + 0.5 * h * v2, v3, a3)) return false;
  const Vec2 v4 = qd_ + h * a3;
  if (!acceleration(q_ + h * v3, v4, a4)) return false;
  q_ += h / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  qd_ += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  return true;
}

PlantStatus Plant::advance(double duration) {
  if (!std::isfinite(duration) || duration < 0.0) return PlantStatus::InvalidCommand;
  const double end = time_ + duration;
  // Whole steps, then one shorter step when duration is not a multiple of the step.
  const auto steps = static_cast<std::int64_t>(std::floor(duration / options_.step + 1e-9));
  for (std::int64_t i = 0; i < steps; ++i) {
    if (!rk4_step(options_.step)) return PlantStatus::ModelFailure;
    time_ += options_.step;
  }
  const double rest = end - time_;
  if (rest > 1e-12 && !rk4_step(rest)) return PlantStatus::ModelFailure;
  time_ = end;
  return PlantStatus::Ok;
}

EncoderReading Plant::read_encoders() {
  EncoderReading reading;
  reading.time = time_;
  const double counts_per_radian =
      static_cast<double>(options_.counts_per_turn) / (2.0 * std::numbers::pi);
  const std::uint64_t mask =
      options_.counter_bits == 32 ? 0xFFFFFFFFull : (std::uint64_t{1} << options_.counter_bits) - 1;
  for (std::size_t j = 0; j < 2; ++j) {
    const double noise =
        options_.encoder_noise > 0.0 ? options_.encoder_noise * noise_(random_) : 0.0;
    const auto count = static_cast<std::int64_t>(
        std::floor(q_[static_cast<Eigen::Index>(j)] * counts_per_radian + noise + 0.5));
    reading.counts[j] = static_cast<std::uint32_t>(
        (static_cast<std::uint64_t>(count) + options_.counter_offset[j]) & mask);
  }
  return reading;
}

double Plant::kinetic_energy() const {
  const auto energy = model_.kinetic_energy(q_, qd_);
  return energy.ok() ? energy.value : std::nan("");
}

}  // namespace fivebar::sim
