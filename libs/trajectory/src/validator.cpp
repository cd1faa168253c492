#include "fivebar/trajectory/validator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

std::string format_time(double t) {
  std::ostringstream text;
  text << "t = " << t << " s";
  return text.str();
}

struct Limits {
  double velocity;
  double acceleration;
  double jerk;
  double torque;
};

Limits limits_of(const model::ConstraintSet& set, bool dynamic_acceleration) {
  return {set.max_velocity,
          dynamic_acceleration ? set.max_acceleration_dynamic : set.max_acceleration_kinematic,
          set.max_jerk, set.max_torque};
}

class Checker {
 public:
  Checker(const Trajectory& trajectory, const dynamics::DynamicModel& dynamics,
          const MotionChecker& checker, const ValidationOptions& options)
      : trajectory_(trajectory), dynamics_(dynamics), checker_(checker), options_(options) {}

  ValidationReport run() {
    const auto& points = trajectory_.points;
    if (points.empty()) return fail(Violation::TooShort, 0.0, "the trajectory has no sample");
    if (!check_form() || !check_ends() || !check_path()) return report_;
    const Limits limits =
        limits_of(report_.enters_restricted ? options_.restricted : options_.limits,
                  options_.dynamic_acceleration);
    check_limits(limits);
    return report_;
  }

 private:
  ValidationReport fail(Violation violation, double time, const std::string& message,
                        CheckResult where = {}) {
    report_.time = time;
    report_.message = message;
    report_.where = where;
    report_.where.reason = violation;
    return report_;
  }

  bool check_form() {
    const auto& points = trajectory_.points;
    if (points.front().time != 0.0) {
      fail(Violation::TimeNotFromZero, points.front().time, "the first sample must be at t = 0");
      return false;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      if (!std::isfinite(p.time) || !p.position.allFinite() || !p.velocity.allFinite() ||
          !p.acceleration.allFinite() || !p.effort.allFinite()) {
        fail(Violation::NotFinite, p.time, "sample " + std::to_string(i) + " is not finite");
        return false;
      }
      if (i > 0 && !(p.time > points[i - 1].time)) {
        fail(Violation::TimeNotIncreasing, p.time,
             "time does not increase at sample " + std::to_string(i) + " (" + format_time(p.time) +
                 ")");
        return false;
      }
    }
    return true;
  }

  bool check_ends() {
    const auto& first = trajectory_.points.front();
    const auto& last = trajectory_.points.back();
    if (options_.start &&
        (first.position - *options_.start).cwiseAbs().maxCoeff() > options_.position_tolerance) {
      fail(Violation::StartMismatch, 0.0, "the first sample is not at the requested start");
      return false;
    }
    if (options_.goal_joints && (last.position - *options_.goal_joints).cwiseAbs().maxCoeff() >
                                    options_.position_tolerance) {
      fail(Violation::GoalMismatch, last.time,
           "the last sample is not at the requested goal joints");
      return false;
    }
    if (options_.goal_tool) {
      const auto tool = dynamics_.kinematics().direct(last.position);
      if (!tool || (*tool - *options_.goal_tool).norm() > options_.tool_tolerance) {
        fail(Violation::GoalMismatch, last.time,
             "the last sample does not put the tool at the goal");
        return false;
      }
    }
    for (const auto* end : {&first, &last}) {
      if (end->velocity.cwiseAbs().maxCoeff() > options_.rest_tolerance) {
        fail(Violation::NotAtRest, end->time, "not at rest at " + format_time(end->time));
        return false;
      }
    }
    return true;
  }

  /// The samples and the Hermite curves between them, by the motion checker's exact verdicts.
  bool check_path() {
    const MotionChecker::TrajectoryCheck path =
        checker_.check_trajectory(trajectory_.points, options_.allow_restricted);
    report_.enters_restricted = path.enters_restricted;
    switch (path.result.reason) {
      case Violation::None:
        return true;
      case Violation::Interference:
        fail(Violation::Interference, path.time,
             std::string(to_string(Violation::Interference)) + " (" +
                 std::string(kinematics::to_string(path.blocked_by)) + ") at " +
                 format_time(path.time),
             path.result);
        return false;
      case Violation::Restricted:
        fail(Violation::Restricted, path.time,
             "enters the restricted band at " + format_time(path.time), path.result);
        return false;
      default:
        fail(path.result.reason, path.time, path.result.message(), path.result);
        return false;
    }
  }

  bool check_limits(const Limits& limits) {
    const auto& points = trajectory_.points;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (i > 0 && !check_step(i, limits)) return false;
      if (!check_sample(i, limits)) return false;
    }
    return true;
  }

  /// Limits at sample i, torque recomputed by the dynamic model, the drives' with its friction.
  bool check_sample(std::size_t i, const Limits& limits) {
    const TrajectoryPoint& p = trajectory_.points[i];
    const double slack = 1.0 + options_.relative_tolerance;
    Eigen::Index velocity_joint = 0, acceleration_joint = 0, torque_joint = 0;
    const double velocity = p.velocity.cwiseAbs().maxCoeff(&velocity_joint);
    const double acceleration = p.acceleration.cwiseAbs().maxCoeff(&acceleration_joint);
    report_.peak_velocity_ratio = std::max(report_.peak_velocity_ratio, velocity / limits.velocity);
    report_.peak_acceleration_ratio =
        std::max(report_.peak_acceleration_ratio, acceleration / limits.acceleration);
    if (velocity > limits.velocity * slack) {
      return over(
          {Violation::Velocity, i, static_cast<int>(velocity_joint), velocity, limits.velocity},
          "velocity", "rad/s");
    }
    if (acceleration > limits.acceleration * slack) {
      return over({Violation::Acceleration, i, static_cast<int>(acceleration_joint), acceleration,
                   limits.acceleration},
                  "acceleration", "rad/s^2");
    }
    const auto torque = dynamics_.inverse(p.position, p.velocity, p.acceleration);
    if (!torque.ok()) {
      fail(Violation::Singular, p.time,
           std::string(torque.message()) + " at " + format_time(p.time));
      return false;
    }
    const double peak_torque =
        drive_torque(torque.value, p.velocity, dynamics_.friction()).maxCoeff(&torque_joint);
    report_.peak_torque_ratio = std::max(report_.peak_torque_ratio, peak_torque / limits.torque);
    if (peak_torque > limits.torque * slack) {
      return over(
          {Violation::Torque, i, static_cast<int>(torque_joint), peak_torque, limits.torque},
          "torque", "N m");
    }
    if ((torque.value - p.effort).cwiseAbs().maxCoeff() >
        options_.relative_tolerance * limits.torque + 1e-9) {
      fail(Violation::EffortMismatch, p.time,
           "stored effort differs from the dynamic model at " + format_time(p.time));
      return false;
    }
    return true;
  }

  /// Continuity and jerk between samples i - 1 and i.
  bool check_step(std::size_t i, const Limits& limits) {
    const TrajectoryPoint& a = trajectory_.points[i - 1];
    const TrajectoryPoint& b = trajectory_.points[i];
    const double slack = 1.0 + options_.relative_tolerance;
    const double dt = b.time - a.time;
    // |acceleration| <= limit bounds how far velocity and position can move within one period.
    const double velocity_jump = (b.velocity - a.velocity).cwiseAbs().maxCoeff();
    const double position_error =
        (b.position - a.position - 0.5 * dt * (a.velocity + b.velocity)).cwiseAbs().maxCoeff();
    if (velocity_jump > limits.acceleration * dt * slack + 1e-9 ||
        position_error > 0.25 * limits.acceleration * dt * dt * slack + 1e-9) {
      fail(Violation::Discontinuous, b.time,
           "position or velocity jumps at " + format_time(b.time));
      return false;
    }
    Eigen::Index jerk_joint = 0;
    const double jerk = (b.acceleration - a.acceleration).cwiseAbs().maxCoeff(&jerk_joint) / dt;
    if (options_.check_jerk && jerk > limits.jerk * slack) {
      return over({Violation::Jerk, i, static_cast<int>(jerk_joint), jerk, limits.jerk}, "jerk",
                  "rad/s^3");
    }
    return true;
  }

  /// A limit broken at a sample: the message names the quantity, value, limit and time.
  bool over(const CheckResult& where, const char* what, const char* unit) {
    const double time = trajectory_.points[where.sample].time;
    std::ostringstream text;
    text << what << " " << where.value << " " << unit << " above the limit " << where.limit
         << " at " << format_time(time);
    fail(where.reason, time, text.str(), where);
    return false;
  }

  const Trajectory& trajectory_;
  const dynamics::DynamicModel& dynamics_;
  const MotionChecker& checker_;
  const ValidationOptions& options_;
  ValidationReport report_;
};

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("validation option ") + name + " must be positive");
  }
}

}  // namespace

void ValidationOptions::validate() const {
  for (const auto* set : {&limits, &restricted}) {
    require_positive(set->max_velocity, "max_velocity");
    require_positive(set->max_acceleration_kinematic, "max_acceleration_kinematic");
    require_positive(set->max_acceleration_dynamic, "max_acceleration_dynamic");
    require_positive(set->max_jerk, "max_jerk");
    require_positive(set->max_torque, "max_torque");
  }
  require_positive(position_tolerance, "position_tolerance");
  require_positive(tool_tolerance, "tool_tolerance");
  require_positive(rest_tolerance, "rest_tolerance");
  require_positive(relative_tolerance, "relative_tolerance");
}

ValidationReport validate_trajectory(const Trajectory& trajectory,
                                     const dynamics::DynamicModel& dynamics,
                                     const MotionChecker& checker,
                                     const ValidationOptions& options) {
  options.validate();
  return Checker(trajectory, dynamics, checker, options).run();
}

}  // namespace fivebar::trajectory
