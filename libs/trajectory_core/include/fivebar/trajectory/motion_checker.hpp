#pragma once

#include <cstddef>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/workspace/joint_map.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::trajectory {

/// The first rule a trajectory or a motion breaks: one vocabulary for the validator of the
/// planners and the supervisor of the executor.
enum class Violation {
  None,
  Busy,               ///< the supervisor is not Idle or Holding
  NoPosition,         ///< no encoder reading yet: the robot's position is unknown
  TooShort,           ///< fewer samples than the check needs
  NotFinite,          ///< a value is NaN or infinite
  TimeNotFromZero,    ///< the first sample's time is not 0
  TimeNotIncreasing,  ///< sample times do not strictly increase
  StartMismatch,      ///< the first sample is not at the requested start (the robot's position)
  GoalMismatch,       ///< the last sample is not at the requested goal
  NotAtRest,          ///< the first or the last sample moves
  Velocity,           ///< |qd| above the limit
  Acceleration,       ///< |qdd| above the limit
  Jerk,               ///< jerk from finite differences above the limit
  Torque,             ///< stored effort or model torque above the limit
  EffortMismatch,     ///< stored effort differs from the dynamic model's torque
  Discontinuous,      ///< position or velocity jumps between samples beyond the limits
  Interference,       ///< a blocked configuration at or between samples
  Restricted,         ///< enters the restricted band when not allowed
  Singular,           ///< the dynamic model is undefined at a sample (type-2 singular)
  LoopNotClosed,      ///< loop mode, but the end is not the start modulo 2 pi
};

/// One sentence per violation ("accepted" for None).
std::string_view to_string(Violation violation);

/// The first failure of a check, where and by how much.
struct CheckResult {
  Violation reason = Violation::None;
  std::size_t sample = 0;  ///< index of the offending sample (the first of its segment)
  int joint = -1;          ///< offending joint (0: q1, 1: q3), -1 when not joint-specific
  double value = 0.0;      ///< offending value (SI; the distal angle for interference)
  double limit = 0.0;      ///< the limit it broke (SI)

  bool ok() const { return reason == Violation::None; }
  /// One sentence for a person (allocates; not for the control loop).
  std::string message() const;
};

/// The verdict on one configuration.
struct ConfigurationVerdict {
  kinematics::CellState state = kinematics::CellState::Blocked;
  kinematics::Reason reason = kinematics::Reason::Disassembled;
  double distal_angle = 0.0;  ///< [rad], 0 when disassembled or judged by the map
  double proximal_gap = 0.0;  ///< [m], 0 when disassembled or judged by the map

  bool passable(bool allow_restricted) const {
    return state == kinematics::CellState::Free ||
           (allow_restricted && state == kinematics::CellState::Restricted);
  }
};

/// Where the verdicts come from.
enum class Lookup {
  Exact,  ///< the kinematics, the allowed modes and the obstacles at the configuration itself
  Map,    ///< the map's cell where it and its eight neighbours are passable, Exact elsewhere
};

/// Clearance asked of an exact verdict beyond the robot's own limits: the margins a planner keeps
/// so that samples slightly off its curve (the validator's Hermite curves) stay free too.
struct Clearance {
  double distal_angle = 0.0;  ///< from both ends of the allowed distal-angle range [rad]
  double proximal_gap = 0.0;  ///< beyond the smallest proximal gap [m]
};

/// Judges configurations and joint-space motions (OMPL's state validity checker and discrete
/// motion validator in one): a configuration is free by the exact kinematics (interference,
/// allowed working mode, obstacles; inside the map's search range when there is a map), and a
/// motion is free when its samples at most step() apart on either joint are. The map only makes
/// the verdict cheap far from its blocked cells (Lookup::Map). Immutable: thread-safe.
class MotionChecker {
 public:
  /// A quarter of a map cell of 1 deg [rad].
  static constexpr double kDefaultStep = 0.25 * std::numbers::pi / 180.0;

  /// `map` may be null (no search range, no Lookup::Map); `step` 0: a quarter of the map's cell,
  /// kDefaultStep without a map. Throws ObstacleError or std::invalid_argument (step).
  explicit MotionChecker(kinematics::FiveBar five_bar, const workspace::ObstacleSet& obstacles = {},
                         std::shared_ptr<const workspace::JointMap> map = nullptr,
                         double step = 0.0);

  const kinematics::FiveBar& five_bar() const { return five_bar_; }
  const workspace::ObstacleField& obstacles() const { return obstacles_; }
  /// Null when the checker has no map.
  const workspace::JointMap* map() const { return map_.get(); }
  /// Largest joint step between two checked samples of a motion [rad].
  double step() const { return step_; }
  /// Samples after the first that keep a motion of `span` [rad] (largest joint travel, or a bound
  /// of it) at most step() apart: at least 1.
  int intervals(double span) const;

  /// The exact verdict at q.
  ConfigurationVerdict verdict(const Joints& q) const;
  /// True when q is free (restricted too when allowed), with the clearance on exact verdicts.
  bool free(const Joints& q, bool allow_restricted, Lookup lookup = Lookup::Exact,
            const Clearance& clearance = {}) const;
  /// True when q's map cell and its eight neighbours are passable (restricted too when allowed):
  /// then q is free by Lookup::Map whatever the clearance, and so is every q in that cell. False
  /// without a map.
  bool clear_of_cells(const Joints& q, bool allow_restricted) const;
  /// True when the straight joint-space segment from a to b is free at every sample.
  bool segment_free(const Joints& a, const Joints& b, bool allow_restricted,
                    Lookup lookup = Lookup::Exact) const;

  /// What check_trajectory found.
  struct TrajectoryCheck {
    CheckResult result;
    double time = 0.0;                                         ///< of the failure [s]
    kinematics::Reason blocked_by = kinematics::Reason::None;  ///< when interference
    bool enters_restricted = false;  ///< some checked configuration is restricted
    std::vector<bool> restricted;    ///< per sample: lies in the restricted band
  };
  /// Every sample and the cubic Hermite curves between consecutive samples (exact verdicts).
  /// A segment longer than kMaxChecksPerSegment steps is refused as Discontinuous.
  TrajectoryCheck check_trajectory(const std::vector<TrajectoryPoint>& points,
                                   bool allow_restricted) const;
  /// Most checked samples between two samples of a trajectory.
  static constexpr double kMaxChecksPerSegment = 1e6;

 private:
  kinematics::FiveBar five_bar_;
  workspace::ObstacleField obstacles_;
  std::shared_ptr<const workspace::JointMap> map_;
  double step_;
};

}  // namespace fivebar::trajectory
