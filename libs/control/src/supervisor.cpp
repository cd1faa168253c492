#include "fivebar/control/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace fivebar::control {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Absolute slack on position and velocity comparisons (rounding of the samples).
constexpr double kEpsilon = 1e-9;

bool finite(const trajectory::TrajectoryPoint& p) {
  return std::isfinite(p.time) && p.position.allFinite() && p.velocity.allFinite() &&
         p.acceleration.allFinite() && p.effort.allFinite();
}

/// First joint where |v| > limit, as a failed check; None when both are within.
CheckResult over_limit(const Vec2& v, double limit, Violation reason, std::size_t sample) {
  for (int j = 0; j < 2; ++j) {
    if (std::abs(v[j]) > limit) return {reason, sample, j, v[j], limit};
  }
  return {};
}

/// 2 pi k closest to `difference`, per joint.
Vec2 whole_turns(const Vec2& difference) {
  return kTwoPi * (difference / kTwoPi).array().round().matrix();
}

}  // namespace

std::string_view to_string(SupervisorState state) {
  switch (state) {
    case SupervisorState::Idle:
      return "IDLE";
    case SupervisorState::Executing:
      return "EXECUTING";
    case SupervisorState::Holding:
      return "HOLDING";
    case SupervisorState::Fault:
      return "FAULT";
    case SupervisorState::Estop:
      return "ESTOP";
  }
  return "UNKNOWN";
}

std::string_view to_string(Fault fault) {
  switch (fault) {
    case Fault::None:
      return "none";
    case Fault::TrackingError:
      return "tracking error above the cutoff";
    case Fault::ControlFailure:
      return "the controller could not compute a command";
    case Fault::ClockError:
      return "the loop time did not increase";
  }
  return "unknown fault";
}

std::string_view to_string(StopCause cause) {
  switch (cause) {
    case StopCause::None:
      return "none";
    case StopCause::Command:
      return "stop command";
    case StopCause::Watchdog:
      return "watchdog: no command or heartbeat in time";
  }
  return "unknown cause";
}

void SupervisorConfig::validate() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("supervisor config: ") + what);
  };
  require(std::isfinite(period) && period > 0.0, "period must be positive");
  require(std::isfinite(max_tracking_error) && max_tracking_error > 0.0,
          "max_tracking_error must be positive");
  require(std::isfinite(watchdog_timeout) && watchdog_timeout >= 0.0,
          "watchdog_timeout must be >= 0");
  require(std::isfinite(start_tolerance) && start_tolerance > 0.0 && start_tolerance < 1.0,
          "start_tolerance must be in (0, 1) rad");
  require(std::isfinite(rest_velocity) && rest_velocity >= 0.0, "rest_velocity must be >= 0");
  require(std::isfinite(interference_step) && interference_step > 0.0,
          "interference_step must be positive");
  require(std::isfinite(limit_tolerance) && limit_tolerance >= 0.0 && limit_tolerance < 1.0,
          "limit_tolerance must be in [0, 1)");
  require(std::isfinite(stop_acceleration) && stop_acceleration >= 0.0,
          "stop_acceleration must be >= 0");
}

Supervisor::Supervisor(dynamics::DynamicModel model, const ControllerOptions& controller,
                       const SupervisorConfig& config, const std::array<EncoderConfig, 2>& encoders)
    : controller_(std::move(model), controller),
      config_((config.validate(), config)),
      checker_(controller_.model().kinematics(), {}, nullptr, config_.interference_step),
      stop_acceleration_(config.stop_acceleration > 0.0
                             ? config.stop_acceleration
                             : controller_.model().robot().robot.max_acceleration_kinematic),
      decoders_{EncoderDecoder(encoders[0]), EncoderDecoder(encoders[1])} {}

CheckResult Supervisor::prepare(trajectory::Trajectory candidate, const Joints& current, bool loop,
                                PreparedTrajectory& out) const {
  auto& samples = candidate.points;
  if (samples.size() < 2) return {Violation::TooShort, 0, -1, 0.0, 0.0};
  if (!current.allFinite()) return {Violation::NoPosition, 0, -1, 0.0, 0.0};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!finite(samples[i])) return {Violation::NotFinite, i, -1, 0.0, 0.0};
    if (i == 0 && samples[0].time != 0.0)
      return {Violation::TimeNotFromZero, 0, -1, samples[0].time, 0.0};
    if (i > 0 && !(samples[i].time > samples[i - 1].time)) {
      return {Violation::TimeNotIncreasing, i, -1, samples[i].time, samples[i - 1].time};
    }
  }
  for (const std::size_t i : {std::size_t{0}, samples.size() - 1}) {
    if (auto bad = over_limit(samples[i].velocity, config_.rest_velocity, Violation::NotAtRest, i);
        !bad.ok()) {
      return bad;
    }
  }

  const dynamics::DynamicModel& model = controller_.model();
  const model::RobotModel& robot = model.robot();
  const double slack = 1.0 + config_.limit_tolerance;
  // The path first: no blocked configuration at or between the samples. The dense check costs
  // one verdict per step of travel: a jump farther than the loosest limits allow in dt (what the
  // continuity check below would refuse) is refused before it.
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const double travel = (samples[i + 1].position - samples[i].position).cwiseAbs().maxCoeff();
    const double dt = samples[i + 1].time - samples[i].time;
    const double reach = robot.robot.max_velocity * slack * dt +
                         0.25 * robot.robot.max_acceleration_dynamic * slack * dt * dt;
    if (travel > reach + kEpsilon) return {Violation::Discontinuous, i + 1, -1, travel, reach};
  }
  const trajectory::MotionChecker::TrajectoryCheck path = checker_.check_trajectory(samples, true);
  if (!path.result.ok()) return path.result;
  const std::vector<bool>& restricted = path.restricted;
  // Limits of each sample: the restricted set inside the restricted distal-angle band.
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const trajectory::TrajectoryPoint& s = samples[i];
    const model::ConstraintSet& set = restricted[i] ? robot.restricted : robot.robot;
    const auto torque = model.inverse(s.position, s.velocity, s.acceleration);
    if (!torque.ok()) return {Violation::Singular, i, -1, 0.0, 0.0};
    const Vec2 drive =
        trajectory::drive_torque(torque.value, s.velocity, controller_.options().friction);
    for (auto bad : {over_limit(s.velocity, set.max_velocity * slack, Violation::Velocity, i),
                     over_limit(s.acceleration, set.max_acceleration_dynamic * slack,
                                Violation::Acceleration, i),
                     over_limit(s.effort, set.max_torque * slack, Violation::Torque, i),
                     over_limit(drive, set.max_torque * slack, Violation::Torque, i)}) {
      if (!bad.ok()) return bad;
    }
  }
  // Continuity between samples, with the looser of the two samples' sets (the band is entered
  // somewhere in between). With |qdd| <= A: |qd_b - qd_a| <= A dt and
  // |q_b - q_a - dt (qd_a + qd_b) / 2| <= A dt^2 / 4.
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const trajectory::TrajectoryPoint& a = samples[i];
    const trajectory::TrajectoryPoint& b = samples[i + 1];
    const double dt = b.time - a.time;
    const model::ConstraintSet& set =
        restricted[i] && restricted[i + 1] ? robot.restricted : robot.robot;
    const double accel = set.max_acceleration_dynamic * slack;
    const Vec2 velocity_jump = b.velocity - a.velocity;
    const Vec2 position_defect = b.position - a.position - 0.5 * dt * (a.velocity + b.velocity);
    for (int j = 0; j < 2; ++j) {
      if (std::abs(velocity_jump[j]) > accel * dt + kEpsilon) {
        return {Violation::Discontinuous, i + 1, j, velocity_jump[j], accel * dt};
      }
      if (std::abs(position_defect[j]) > 0.25 * accel * dt * dt + kEpsilon) {
        return {Violation::Discontinuous, i + 1, j, b.position[j] - a.position[j],
                0.25 * accel * dt * dt};
      }
    }
  }

  const Vec2 offset = whole_turns(current - samples.front().position);
  const Vec2 start_error = samples.front().position + offset - current;
  if (auto bad = over_limit(start_error, config_.start_tolerance, Violation::StartMismatch, 0);
      !bad.ok()) {
    return bad;
  }
  const Vec2 shift = whole_turns(samples.back().position - samples.front().position);
  if (loop) {
    const Vec2 closure = samples.back().position - samples.front().position - shift;
    if (auto bad = over_limit(closure, config_.start_tolerance, Violation::LoopNotClosed,
                              samples.size() - 1);
        !bad.ok()) {
      return bad;
    }
  }
  for (trajectory::TrajectoryPoint& s : samples) s.position += offset;
  out.trajectory = std::move(candidate);
  out.loop = loop;
  out.offset = offset;
  out.loop_shift = loop ? shift : Vec2::Zero();
  return {};
}

CheckResult Supervisor::execute(PreparedTrajectory& prepared, double now) {
  if (state_ != SupervisorState::Idle && state_ != SupervisorState::Holding) {
    return {Violation::Busy, 0, -1, 0.0, 0.0};
  }
  if (!measured_) return {Violation::NoPosition, 0, -1, 0.0, 0.0};
  if (prepared.trajectory.points.size() < 2) return {Violation::TooShort, 0, -1, 0.0, 0.0};
  const Vec2 start_error = prepared.trajectory.points.front().position - q_;
  if (auto bad = over_limit(start_error, config_.start_tolerance, Violation::StartMismatch, 0);
      !bad.ok()) {
    return bad;
  }
  if (state_ == SupervisorState::Idle) controller_.reset();
  std::swap(active_, prepared);
  last_desired_ = active_.trajectory.points.front().position;
  state_ = SupervisorState::Executing;
  stopping_ = StopCause::None;
  starting_ = true;
  hint_ = 0;
  time_ = 0.0;
  rate_ = 1.0;
  loop_offset_.setZero();
  repetitions_ = 0;
  saturations_ = 0;
  max_error_.setZero();
  last_heartbeat_ = now;
  return {};
}

bool Supervisor::stop() {
  if (state_ != SupervisorState::Executing) return false;
  if (stopping_ == StopCause::None) stopping_ = StopCause::Command;
  return true;
}

bool Supervisor::end_loop() {
  if (state_ != SupervisorState::Executing || !active_.loop || stopping_ != StopCause::None) {
    return false;
  }
  active_.loop = false;
  return true;
}

bool Supervisor::hold() {
  if (state_ == SupervisorState::Executing) return stop();
  if (state_ != SupervisorState::Idle || !measured_) return false;
  controller_.reset();
  max_error_.setZero();
  saturations_ = 0;
  begin_hold(q_);
  return true;
}

void Supervisor::estop() {
  state_ = SupervisorState::Estop;
  stopping_ = StopCause::None;
}

bool Supervisor::reset() {
  if (state_ != SupervisorState::Fault && state_ != SupervisorState::Estop &&
      state_ != SupervisorState::Holding) {
    return false;
  }
  state_ = SupervisorState::Idle;
  fault_ = Fault::None;
  stopping_ = StopCause::None;
  controller_.reset();
  return true;
}

void Supervisor::trip(Fault fault) {
  state_ = SupervisorState::Fault;
  fault_ = fault;
  stopping_ = StopCause::None;
}

void Supervisor::begin_hold(const Joints& position) {
  state_ = SupervisorState::Holding;
  stopping_ = StopCause::None;
  hold_position_ = position;
}

trajectory::JointState Supervisor::trajectory_setpoint(double dt) {
  const trajectory::Trajectory& path = active_.trajectory;
  double rate_change = 0.0;  // -d(rate)/dt over this step [1/s]
  if (starting_) {
    starting_ = false;
  } else if (stopping_ == StopCause::None) {
    time_ += dt;
  } else {
    // Along the path with d(rate)/dt = -A / max|q'|: the path term q' rate_dot stays within A,
    // A the restricted set's acceleration inside the restricted band.
    const trajectory::JointState here = trajectory::interpolate(path, time_, hint_);
    const bool in_band =
        controller_.model().kinematics().interference(here.position + loop_offset_).state ==
        kinematics::CellState::Restricted;
    const double acceleration =
        in_band ? std::min(stop_acceleration_,
                           controller_.model().robot().restricted.max_acceleration_kinematic)
                : stop_acceleration_;
    const double speed = here.velocity.cwiseAbs().maxCoeff();
    rate_change = speed > 0.0 ? std::min(acceleration / speed, rate_ / dt) : rate_ / dt;
    const double rate = std::max(0.0, rate_ - rate_change * dt);
    time_ += 0.5 * (rate_ + rate) * dt;
    rate_ = rate;
  }
  if (active_.loop && stopping_ == StopCause::None && time_ >= path.duration()) {
    time_ -= path.duration();
    loop_offset_ += active_.loop_shift;
    ++repetitions_;
    hint_ = 0;
  }
  trajectory::JointState s = trajectory::interpolate(path, time_, hint_);
  s.position += loop_offset_;
  if (stopping_ != StopCause::None) {
    s.acceleration = s.acceleration * rate_ * rate_ - s.velocity * rate_change;
    s.velocity *= rate_;
  } else {
    // The command is held over the next period: feed forward its mean acceleration.
    std::size_t ahead = hint_;
    feedforward_acceleration_ =
        0.5 * (s.acceleration + trajectory::interpolate(path, time_ + dt, ahead).acceleration);
    return s;
  }
  feedforward_acceleration_ = s.acceleration;
  return s;
}

StepOutput Supervisor::step(double now, const std::array<std::uint32_t, 2>& counts) {
  StepOutput out;
  const Joints q(decoders_[0].update(counts[0]), decoders_[1].update(counts[1]));
  double dt = config_.period;
  if (measured_) {
    dt = now - last_time_;
    if (dt > 0.0) {
      qd_ = (q - q_) / dt;
    } else {
      if (state_ == SupervisorState::Executing || state_ == SupervisorState::Holding) {
        trip(Fault::ClockError);
      }
      dt = config_.period;
    }
  }
  q_ = q;
  last_time_ = now;
  measured_ = true;

  const bool executing = state_ == SupervisorState::Executing;
  if (executing && stopping_ == StopCause::None && config_.watchdog_timeout > 0.0 &&
      now - last_heartbeat_ > config_.watchdog_timeout) {
    stopping_ = StopCause::Watchdog;
  }
  if (executing) {
    out.desired = trajectory_setpoint(dt);
    const double duration = active_.trajectory.duration();
    out.progress = duration > 0.0 ? std::clamp(time_ / duration, 0.0, 1.0) : 1.0;
    const bool finished = (stopping_ == StopCause::None && time_ >= duration) ||
                          (stopping_ != StopCause::None && (rate_ <= 0.0 || time_ >= duration));
    if (finished) begin_hold(out.desired.position);
  } else if (state_ == SupervisorState::Holding) {
    out.desired.position = hold_position_;
  } else {
    out.desired.position = q_;
  }

  if (state_ == SupervisorState::Executing || state_ == SupervisorState::Holding) {
    // The backward difference of q lags by dt / 2; correct it by the same lag of the setpoint's
    // difference, so that qd_d - qd is the backward difference of the error.
    if (controlling_) qd_ += out.desired.velocity - (out.desired.position - last_desired_) / dt;
    last_desired_ = out.desired.position;
    controlling_ = true;
    trajectory::JointState command = out.desired;
    if (state_ == SupervisorState::Executing) command.acceleration = feedforward_acceleration_;
    const ControlOutput control = controller_.compute(command, q_, qd_, dt);
    out.error = control.error;
    if (control.status != ControlStatus::Ok) {
      trip(Fault::ControlFailure);
    } else if (control.error.cwiseAbs().maxCoeff() > config_.max_tracking_error) {
      trip(Fault::TrackingError);
    } else {
      out.torque = control.torque;
      out.drives_enabled = true;
      if (control.saturated[0] || control.saturated[1]) ++saturations_;
    }
    max_error_ = max_error_.cwiseMax(control.error.cwiseAbs());
  }
  if (state_ != SupervisorState::Executing && state_ != SupervisorState::Holding) {
    controller_.reset();
    controlling_ = false;
  }
  out.state = state_;
  out.fault = fault_;
  out.stopping = stopping_;
  out.q = q_;
  out.qd = qd_;
  out.max_error = max_error_;
  out.repetitions = repetitions_;
  out.saturations = saturations_;
  return out;
}

}  // namespace fivebar::control
