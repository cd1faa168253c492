#include "fivebar/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace fivebar::control {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("controller options: " + what);
}

}  // namespace

Gains Gains::from_pole(double lambda) {
  require(std::isfinite(lambda) && lambda > 0.0, "pole must be positive");
  return {3.0 * lambda * lambda, lambda * lambda * lambda, 3.0 * lambda};
}

void ControllerOptions::validate() const {
  require(std::isfinite(pole) && pole > 0.0, "pole must be positive");
  require(friction.valid(), "friction coefficients must be >= 0, coulomb_velocity > 0");
  require(std::isfinite(torque_limit) && torque_limit >= 0.0, "torque_limit must be >= 0");
  require(std::isfinite(max_integral_acceleration) && max_integral_acceleration >= 0.0,
          "max_integral_acceleration must be >= 0");
}

ComputedTorque::ComputedTorque(dynamics::DynamicModel model, const ControllerOptions& options)
    : model_(std::move(model)),
      options_((options.validate(), options)),
      gains_(Gains::from_pole(options.pole)),
      torque_limit_(options.torque_limit > 0.0 ? options.torque_limit
                                               : model_.robot().peak_torque) {}

ControlOutput ComputedTorque::compute(const trajectory::JointState& desired, const Joints& q,
                                      const Vec2& qd, double dt) {
  ControlOutput out;
  if (!desired.position.allFinite() || !desired.velocity.allFinite() ||
      !desired.acceleration.allFinite() || !q.allFinite() || !qd.allFinite() ||
      !std::isfinite(dt) || dt <= 0.0) {
    out.status = ControlStatus::InvalidInput;
    return out;
  }
  // The drives hold the command for the whole period: evaluate the model at the middle of it.
  const double lead = options_.mid_period_model ? 0.5 * dt : 0.0;
  const auto terms = model_.terms(q + lead * qd, qd + lead * desired.acceleration);
  if (!terms.ok()) {
    out.status = ControlStatus::ModelFailure;
    return out;
  }
  out.error = desired.position - q;
  const Vec2 error_rate = desired.velocity - qd;
  // Candidate integral; kept below only on joints that do not saturate towards the error.
  const double integral_limit = options_.max_integral_acceleration / gains_.ki;
  const Vec2 integral =
      (integral_ + out.error * dt).cwiseMax(-integral_limit).cwiseMin(integral_limit);
  const Vec2 u =
      desired.acceleration + gains_.kd * error_rate + gains_.kp * out.error + gains_.ki * integral;
  const Vec2 tau =
      terms.value.mass * u + terms.value.coriolis + options_.friction.torque(desired.velocity);
  for (int j = 0; j < 2; ++j) {
    const auto index = static_cast<std::size_t>(j);
    out.saturated[index] = std::abs(tau[j]) > torque_limit_;
    out.torque[j] = std::clamp(tau[j], -torque_limit_, torque_limit_);
    const bool winding = out.saturated[index] && out.error[j] * tau[j] > 0.0;
    if (!winding) integral_[j] = integral[j];
  }
  return out;
}

}  // namespace fivebar::control
