#include "fivebar/trajectory/motion_checker.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace fivebar::trajectory {
namespace {

using kinematics::CellState;
using kinematics::Reason;

ConfigurationVerdict blocked(Reason reason) {
  return {CellState::Blocked, reason, 0.0, 0.0};
}

}  // namespace

std::string_view to_string(Violation violation) {
  switch (violation) {
    case Violation::None:
      return "accepted";
    case Violation::Busy:
      return "busy: not idle or holding";
    case Violation::NoPosition:
      return "the robot's position is not known yet";
    case Violation::TooShort:
      return "a trajectory needs at least two samples";
    case Violation::NotFinite:
      return "a value is not a finite number";
    case Violation::TimeNotFromZero:
      return "the first sample's time is not 0";
    case Violation::TimeNotIncreasing:
      return "sample times do not strictly increase";
    case Violation::StartMismatch:
      return "the start is not the robot's position modulo 2 pi";
    case Violation::GoalMismatch:
      return "the end is not at the requested goal";
    case Violation::NotAtRest:
      return "the trajectory does not start and end at rest";
    case Violation::Velocity:
      return "velocity above the limit";
    case Violation::Acceleration:
      return "acceleration above the limit";
    case Violation::Jerk:
      return "jerk above the limit";
    case Violation::Torque:
      return "torque above the limit";
    case Violation::EffortMismatch:
      return "stored effort differs from the dynamic model";
    case Violation::Discontinuous:
      return "jump between samples beyond what the limits allow";
    case Violation::Interference:
      return "the path goes through a blocked configuration";
    case Violation::Restricted:
      return "the path enters the restricted band";
    case Violation::Singular:
      return "the dynamic model is undefined at a sample";
    case Violation::LoopNotClosed:
      return "loop mode needs the end equal to the start modulo 2 pi";
  }
  return "unknown violation";
}

std::string CheckResult::message() const {
  std::ostringstream out;
  out << to_string(reason);
  if (ok()) return out.str();
  out << " (sample " << sample;
  if (joint >= 0) out << ", joint " << (joint == 0 ? "q1" : "q3");
  if (value != 0.0 || limit != 0.0) out << ": " << value << ", limit " << limit;
  out << ")";
  return out.str();
}

MotionChecker::MotionChecker(kinematics::FiveBar five_bar, const workspace::ObstacleSet& obstacles,
                             std::shared_ptr<const workspace::JointMap> map, double step)
    : five_bar_(std::move(five_bar)),
      obstacles_(obstacles),
      map_(std::move(map)),
      step_(step > 0.0 ? step : (map_ ? map_->grid().resolution() / 4.0 : kDefaultStep)) {
  if (!std::isfinite(step) || step < 0.0) {
    throw std::invalid_argument("motion checker: the step must not be negative");
  }
}

int MotionChecker::intervals(double span) const {
  return std::max(1, static_cast<int>(std::ceil(span / step_)));
}

ConfigurationVerdict MotionChecker::verdict(const Joints& q) const {
  if (map_ && !map_->grid().in_search_range(q)) return blocked(Reason::Disassembled);
  const auto pose = five_bar_.pose(q);
  if (!pose) return blocked(Reason::Disassembled);
  const kinematics::Interference interference = five_bar_.interference(*pose);
  ConfigurationVerdict verdict{interference.state, interference.reason, interference.distal_angle,
                               interference.proximal_gap};
  if (verdict.state == CellState::Blocked) return verdict;
  if (!five_bar_.robot().allows(five_bar_.working_mode(*pose))) {
    verdict.state = CellState::Blocked;
    verdict.reason = Reason::ModeNotAllowed;
  } else if (!obstacles_.set().empty() &&
             obstacles_.pose_hit(*pose, five_bar_.robot().interference.link_width)) {
    verdict.state = CellState::Blocked;
    verdict.reason = Reason::Obstacle;
  }
  return verdict;
}

bool MotionChecker::clear_of_cells(const Joints& q, bool allow_restricted) const {
  if (!map_) return false;
  const workspace::GridSpec& grid = map_->grid();
  if (!grid.in_search_range(q)) return false;
  return map_->cleared_unwrapped(grid.unwrapped_index(q[0]), grid.unwrapped_index(q[1]),
                                 allow_restricted);
}

bool MotionChecker::free(const Joints& q, bool allow_restricted, Lookup lookup,
                         const Clearance& clearance) const {
  // Far from every cell that is not passable, the cells' verdict stands for the exact one.
  if (lookup == Lookup::Map && clear_of_cells(q, allow_restricted)) return true;
  const ConfigurationVerdict exact = verdict(q);
  if (!exact.passable(allow_restricted)) return false;
  if (clearance.distal_angle <= 0.0 && clearance.proximal_gap <= 0.0) return true;
  const auto& limits = five_bar_.robot().interference;
  const double angle_min = allow_restricted ? limits.restricted_angle_min : limits.distal_angle_min;
  const double angle_max = allow_restricted ? limits.restricted_angle_max : limits.distal_angle_max;
  return exact.distal_angle >= angle_min + clearance.distal_angle &&
         exact.distal_angle <= angle_max - clearance.distal_angle &&
         exact.proximal_gap >= limits.min_proximal_gap + clearance.proximal_gap;
}

bool MotionChecker::segment_free(const Joints& a, const Joints& b, bool allow_restricted,
                                 Lookup lookup) const {
  const int n = intervals((b - a).cwiseAbs().maxCoeff());
  for (int k = 0; k <= n; ++k) {
    const double u = static_cast<double>(k) / n;
    if (!free(a + u * (b - a), allow_restricted, lookup)) return false;
  }
  return true;
}

MotionChecker::TrajectoryCheck MotionChecker::check_trajectory(
    const std::vector<TrajectoryPoint>& points, bool allow_restricted) const {
  TrajectoryCheck check;
  check.restricted.assign(points.size(), false);
  // One configuration: false (and the failure recorded) when it is not passable.
  const auto judge = [&](const Joints& q, std::size_t sample, double time) {
    const ConfigurationVerdict exact = verdict(q);
    if (exact.state == CellState::Blocked) {
      check.result = {Violation::Interference, sample, -1, exact.distal_angle, 0.0};
      check.blocked_by = exact.reason;
    } else if (exact.state == CellState::Restricted) {
      check.enters_restricted = true;
      if (!allow_restricted)
        check.result = {Violation::Restricted, sample, -1, exact.distal_angle, 0.0};
    }
    check.time = time;
    return check.result.ok() ? std::optional<CellState>(exact.state) : std::nullopt;
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto state = judge(points[i].position, i, points[i].time);
    if (!state) return check;
    check.restricted[i] = *state == CellState::Restricted;
    if (i + 1 == points.size()) break;
    const TrajectoryPoint& a = points[i];
    const TrajectoryPoint& b = points[i + 1];
    // Hermite curves bulge at most ~ dt |v| / 4 beyond the chord: count that in the samples.
    const double span =
        (b.position - a.position).cwiseAbs().maxCoeff() +
        0.25 * (b.time - a.time) *
            std::max(a.velocity.cwiseAbs().maxCoeff(), b.velocity.cwiseAbs().maxCoeff());
    if (span > kMaxChecksPerSegment * step_) {
      check.result = {Violation::Discontinuous, i + 1, -1, span, kMaxChecksPerSegment * step_};
      check.time = b.time;
      return check;
    }
    const int n = intervals(span);
    for (int k = 1; k < n; ++k) {
      const double u = static_cast<double>(k) / n;
      if (!judge(hermite_position(a, b, u), i, a.time + u * (b.time - a.time))) return check;
    }
  }
  return check;
}

}  // namespace fivebar::trajectory
