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

/// Per joint (index 0: q1, 1: q3).
struct Limits {
  Eigen::Vector2d velocity;
  Eigen::Vector2d acceleration;
  Eigen::Vector2d jerk;
  Eigen::Vector2d torque;
};

Limits limits_of(const JointConstraints& set, bool dynamic_acceleration) {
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
    // Each joint against its own limit; v, a: the joints nearest theirs.
    Eigen::Index v = 0, a = 0, torque_joint = 0;
    const Eigen::Vector2d velocity = p.velocity.cwiseAbs();
    const Eigen::Vector2d acceleration = p.acceleration.cwiseAbs();
    report_.peak_velocity_ratio =
        std::max(report_.peak_velocity_ratio, velocity.cwiseQuotient(limits.velocity).maxCoeff(&v));
    report_.peak_acceleration_ratio =
        std::max(report_.peak_acceleration_ratio,
                 acceleration.cwiseQuotient(limits.acceleration).maxCoeff(&a));
    if (velocity[v] > limits.velocity[v] * slack) {
      return over({Violation::Velocity, i, static_cast<int>(v), velocity[v], limits.velocity[v]},
                  "velocity", "rad/s");
    }
    if (acceleration[a] > limits.acceleration[a] * slack) {
      return over({Violation::Acceleration, i, static_cast<int>(a), acceleration[a],
                   limits.acceleration[a]},
                  "acceleration", "rad/s^2");
    }
    const auto torque = dynamics_.inverse(p.position, p.velocity, p.acceleration);
    if (!torque.ok()) {
      fail(Violation::Singular, p.time,
           std::string(torque.message()) + " at " + format_time(p.time));
      return false;
    }
    const Eigen::Vector2d drive = drive_torque(torque.value, p.velocity, dynamics_.friction());
    report_.peak_torque_ratio = std::max(
        report_.peak_torque_ratio, drive.cwiseQuotient(limits.torque).maxCoeff(&torque_joint));
    if (drive[torque_joint] > limits.torque[torque_joint] * slack) {
      return over({Violation::Torque, i, static_cast<int>(torque_joint), drive[torque_joint],
                   limits.torque[torque_joint]},
                  "torque", "N m");
    }
    if (((torque.value - p.effort).cwiseAbs().array() >
         (options_.relative_tolerance * limits.torque).array() + 1e-9)
            .any()) {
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
    const Eigen::Vector2d velocity_jump = (b.velocity - a.velocity).cwiseAbs();
    const Eigen::Vector2d position_error =
        (b.position - a.position - 0.5 * dt * (a.velocity + b.velocity)).cwiseAbs();
    if ((velocity_jump.array() > (limits.acceleration * dt * slack).array() + 1e-9).any() ||
        (position_error.array() > (0.25 * limits.acceleration * dt * dt * slack).array() + 1e-9)
            .any()) {
      fail(Violation::Discontinuous, b.time,
           "position or velocity jumps at " + format_time(b.time));
      return false;
    }
    Eigen::Index j = 0;
    const Eigen::Vector2d jerk = (b.acceleration - a.acceleration).cwiseAbs() / dt;
    jerk.cwiseQuotient(limits.jerk).maxCoeff(&j);
    if (options_.check_jerk && jerk[j] > limits.jerk[j] * slack) {
      return over({Violation::Jerk, i, static_cast<int>(j), jerk[j], limits.jerk[j]}, "jerk",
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
    for (int j = 0; j < 2; ++j) {
      require_positive(set->max_velocity[j], "max_velocity");
      require_positive(set->max_acceleration_kinematic[j], "max_acceleration_kinematic");
      require_positive(set->max_acceleration_dynamic[j], "max_acceleration_dynamic");
      require_positive(set->max_jerk[j], "max_jerk");
      require_positive(set->max_torque[j], "max_torque");
    }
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
