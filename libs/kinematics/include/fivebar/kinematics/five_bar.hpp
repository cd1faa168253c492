#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "fivebar/model/robot_model.hpp"

namespace fivebar::kinematics {

using Vec2 = Eigen::Vector2d;
/// Actuated joint angles (q1, q3) [rad], unwrapped.
using Joints = Eigen::Vector2d;

using model::ArmSign;
using model::WorkingMode;

/// Assembly mode: sign of cross(C - A1, C - A2). DexTAR always works in the positive one.
enum class Assembly { Positive, Negative };

/// Interference verdict of a configuration.
enum class CellState : char { Free = 'F', Restricted = 'R', Blocked = 'B' };

/// Why a configuration is not free.
enum class Reason {
  None,
  Disassembled,
  DistalAngle,
  RestrictedBand,
  ProximalContact,
  Obstacle,
  ModeNotAllowed,  ///< the robot does not allow the working mode of the configuration
};

std::string_view to_string(CellState state);
std::string_view to_string(Reason reason);

/// Every point of the chain at one configuration.
struct Pose {
  Vec2 base_1, base_2;    ///< O1, O2 [m]
  Vec2 elbow_1, elbow_2;  ///< A1, A2 [m]
  Vec2 tool;              ///< C [m]
};

/// Passive joint angles, each relative to its proximal link [rad], in (-pi, pi].
struct PassiveJoints {
  double q2 = 0.0;
  double q4 = 0.0;
};

/// One inverse-kinematics solution.
struct IkSolution {
  WorkingMode mode;
  Joints q;    ///< in (-pi, pi]
  bool valid;  ///< this mode reaches the point in the positive assembly mode
};

/// Interference verdict with the measures it was made from.
struct Interference {
  CellState state = CellState::Blocked;
  Reason reason = Reason::Disassembled;
  double distal_angle = 0.0;  ///< [rad], 0 when disassembled
  double proximal_gap = 0.0;  ///< distance between the proximal link axes [m]
};

/// Velocity relation A x_dot = B q_dot of the closed chain (thesis 4.3).
struct Jacobians {
  Eigen::Matrix2d a;  ///< rows (C - A_i)^T; singular at type-2 singularities
  Eigen::Matrix2d b;  ///< diagonal cross(A_i - O_i, C - A_i); singular at type-1 singularities
  double det_a() const { return a.determinant(); }
  double det_b() const { return b.determinant(); }
};

/// Kinematics of one five-bar robot: direct and inverse models, modes, interference, singularities.
/// Stateless apart from the robot; every method is const and thread-safe.
class FiveBar {
 public:
  /// Throws model::ModelError when the robot does not validate.
  explicit FiveBar(model::RobotModel robot);

  const model::RobotModel& robot() const { return robot_; }

  /// O1 (arm 0) or O2 (arm 1) [m].
  Vec2 base(int arm) const;
  /// A1 (arm 0, angle q1) or A2 (arm 1, angle q3) [m].
  Vec2 elbow(int arm, double q) const;

  /// End effector C, or nullopt when the distal links cannot meet (disassembled).
  std::optional<Vec2> direct(const Joints& q, Assembly assembly = Assembly::Positive) const;
  /// All points of the chain in the given assembly mode, or nullopt when disassembled.
  std::optional<Pose> pose(const Joints& q, Assembly assembly = Assembly::Positive) const;
  /// All points of the chain from given elbow positions A1, A2 [m] (grids precompute them).
  std::optional<Pose> pose_at_elbows(const Vec2& elbow_1, const Vec2& elbow_2,
                                     Assembly assembly = Assembly::Positive) const;

  /// Angle of arm `arm` that puts its distal end at `c` with working-mode sign `sign`.
  std::optional<double> inverse_arm(int arm, const Vec2& c, ArmSign sign) const;
  /// Both angles for one working mode, whether or not the positive assembly mode reaches c.
  std::optional<Joints> inverse(const Vec2& c, WorkingMode mode) const;
  /// Solutions for the four working modes that reach c with either arm (up to 4).
  std::vector<IkSolution> inverse_all(const Vec2& c) const;

  /// Working mode of a configuration in the positive assembly mode (a zero sign counts as +).
  std::optional<WorkingMode> working_mode(const Joints& q) const;
  /// Working mode of an assembled pose (a zero sign counts as +).
  WorkingMode working_mode(const Pose& pose) const;
  /// Passive joint angles in the positive assembly mode.
  std::optional<PassiveJoints> passive(const Joints& q) const;

  /// Angle between the distal links, in [0, pi] in the positive assembly mode [rad].
  std::optional<double> distal_angle(const Joints& q) const;
  /// Segment-to-segment distance between the proximal link axes O1A1 and O2A2 [m].
  double proximal_gap(const Joints& q) const;
  /// Free, restricted (distal angle in the restricted band) or blocked, with the reason.
  Interference interference(const Joints& q) const;
  /// The same verdict from an assembled pose (what interference(q) computes once assembled).
  Interference interference(const Pose& pose) const;

  /// Signed type-1 measure of one arm: sin of the angle between its proximal and distal links;
  /// 0 when the arm is extended or folded, its sign is the arm's working-mode sign.
  std::optional<double> type1_measure(const Joints& q, int arm) const;
  /// Type-2 measure: sin of the distal angle, 0 when A1, C, A2 are aligned or A1 = A2.
  std::optional<double> type2_measure(const Joints& q) const;
  bool is_type1_singular(const Joints& q, double tolerance = 1e-9) const;
  bool is_type2_singular(const Joints& q, double tolerance = 1e-9) const;

  /// The kinematic Jacobians at q, or nullopt when disassembled.
  std::optional<Jacobians> jacobians(const Joints& q) const;
  /// Tool velocity per joint velocity (A^-1 B), or nullopt when disassembled or type-2 singular.
  std::optional<Eigen::Matrix2d> tool_jacobian(const Joints& q) const;

 private:
  model::RobotModel robot_;
};

/// Wraps an angle into (-pi, pi].
double wrap_angle(double angle);

}  // namespace fivebar::kinematics
