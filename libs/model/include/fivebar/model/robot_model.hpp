#pragma once

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "fivebar/model/working_mode.hpp"

namespace fivebar::model {

/// Physical bounds that RobotModel::validate() holds every robot to, built in or read from a file.
/// Wide enough for any table-top to industrial five-bar; what lies outside is a typing error.
namespace bounds {
inline constexpr double kMinLength = 0.001;       ///< shortest link or base distance [m]
inline constexpr double kMaxLength = 5.0;         ///< longest link or base distance [m]
inline constexpr double kMaxMass = 100.0;         ///< heaviest link [kg]
inline constexpr double kMaxRotorInertia = 1.0;   ///< [kg m^2]
inline constexpr double kMaxPeakTorque = 1000.0;  ///< drive saturation [N m]
inline constexpr double kMaxVelocity = 1000.0;    ///< [rad/s]
inline constexpr double kMaxAcceleration = 1e6;   ///< [rad/s^2]
inline constexpr double kMaxJerk = 1e9;           ///< [rad/s^3]

inline constexpr double kMaxViscousFriction = 100.0;  ///< of one motor [N m s/rad]
inline constexpr double kMaxCoulombVelocity = 1.0;    ///< Coulomb tanh smoothing [rad/s]
}  // namespace bounds

/// Lengths of the five-bar chain (DESIGN.md §2-3), each in [kMinLength, kMaxLength]; the chain
/// must close for some elbow distance.
struct Geometry {
  double proximal_1 = 0.0;     ///< l1, O1 to A1 [m]
  double distal_2 = 0.0;       ///< l2, A1 to C [m]
  double proximal_3 = 0.0;     ///< l3, O2 to A2 [m]
  double distal_4 = 0.0;       ///< l4, A2 to C [m]
  double base_distance = 0.0;  ///< d, O1 to O2 [m]
};

/// Rigid-body parameters of one link of length l, in the link frame (x along the link, from its
/// proximal joint).
struct LinkDynamics {
  double mass = 0.0;        ///< (0, kMaxMass] [kg]
  double com_x = 0.0;       ///< centre of mass along the link, |com_x| <= l [m]
  double com_y = 0.0;       ///< centre of mass across the link, |com_y| <= l [m]
  double inertia_zz = 0.0;  ///< about the centre of mass, [0, mass l^2] [kg m^2]
};

/// Mechanical interference limits (thesis tables 21-25). Widths in (0, shortest link] (the gap may
/// be 0); angles in [0, pi], ordered restricted_angle_min <= distal_angle_min < distal_angle_max
/// <= restricted_angle_max.
struct InterferenceLimits {
  double link_width = 0.040;          ///< width of every link, modelled as a capsule [m]
  double min_proximal_gap = 0.040;    ///< minimum distance between the proximal link axes [m]
  double distal_angle_min = 0.0;      ///< full constraints: distal angle >= this [rad]
  double distal_angle_max = 0.0;      ///< full constraints: distal angle <= this [rad]
  double restricted_angle_min = 0.0;  ///< restricted band reaches down to this [rad]
  double restricted_angle_max = 0.0;  ///< restricted band reaches up to this [rad]
};

/// One set of motion limits, applied to both motors (thesis tables 7, 23, 25). Every limit is
/// positive and at most its bound; the planning and restricted sets stay within the robot's.
struct ConstraintSet {
  double max_velocity = 0.0;                ///< (0, kMaxVelocity] [rad/s]
  double max_acceleration_kinematic = 0.0;  ///< without dynamics, (0, kMaxAcceleration] [rad/s^2]
  double max_acceleration_dynamic = 0.0;    ///< with dynamics, (0, kMaxAcceleration] [rad/s^2]
  double max_jerk = 0.0;                    ///< (0, kMaxJerk] [rad/s^3]
  double max_torque = 0.0;                  ///< (0, peak_torque] [N m]
};

/// Friction of the two motors (q1, q3), opposing their rates: viscous qd + coulomb tanh(qd /
/// coulomb_velocity) [N m] (dynamics::Friction computes it). All zero: none (the default).
struct MotorFriction {
  std::array<double, 2> viscous{};  ///< [0, kMaxViscousFriction] [N m s/rad]
  /// [0, constraints.robot.max_torque): below it, or the drives could not move the motor [N m]
  std::array<double, 2> coulomb{};
  double coulomb_velocity = 0.01;  ///< (0, kMaxCoulombVelocity] [rad/s]

  /// True when some coefficient is not zero.
  bool any() const {
    return viscous != std::array<double, 2>{} || coulomb != std::array<double, 2>{};
  }
};

/// Error raised by validation and by the YAML loader; the message names the place and the field.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The description of one five-bar robot: everything the maths libraries need.
struct RobotModel {
  std::string name;
  Geometry geometry;
  std::array<LinkDynamics, 4>
      links{};  ///< links 1 (proximal), 2 (distal), 3 (proximal), 4 (distal)
  /// Motor rotor inertia added to both actuated joints, [0, kMaxRotorInertia] [kg m^2].
  double rotor_inertia = 0.0;
  InterferenceLimits interference;
  ConstraintSet planning;    ///< thesis table 7: what the planners use by default
  ConstraintSet robot;       ///< thesis table 23: measured on the robot, hard limits
  ConstraintSet restricted;  ///< thesis table 25: inside the restricted distal-angle band
  std::vector<WorkingMode> working_modes{kAllWorkingModes.begin(), kAllWorkingModes.end()};
  double peak_torque = 60.6;  ///< drive saturation, (0, kMaxPeakTorque] [N m]
  /// Of the motors: the planners hold the torque limits with it, the simulated plant has it and
  /// the controller compensates it (none on the built-in robots: not published).
  MotorFriction friction;

  /// Throws ModelError "field: what" naming the first field that is not finite or breaks a bound
  /// documented on it.
  void validate() const;

  /// True when the robot may use this working mode.
  bool allows(WorkingMode mode) const;

  /// Outer reach of each arm, l_p + l_d [m].
  double arm_reach(int arm) const;

  /// Distal length of arm 0 (l2) or arm 1 (l4) [m].
  double distal(int arm) const { return arm == 0 ? geometry.distal_2 : geometry.distal_4; }
  /// Proximal length of arm 0 (l1) or arm 1 (l3) [m].
  double proximal(int arm) const { return arm == 0 ? geometry.proximal_1 : geometry.proximal_3; }
};

/// DexTAR, DESIGN.md §3.
RobotModel dextar();
/// Mitsubishi RP-5AH (elbows out only), DESIGN.md §3; dynamics scaled from DexTAR (not published).
RobotModel rp5ah();

/// Names of the built-in robots.
std::vector<std::string> builtin_robot_names();

/// A built-in robot by name ("dextar", "rp5ah"), or the YAML file at that path.
RobotModel resolve_robot(const std::string& name_or_path);

/// Parses a robot description; `source` names the text in errors (a file name). Throws ModelError.
RobotModel robot_from_yaml(const std::string& yaml_text, const std::string& source);
/// Reads a robot description file. Throws ModelError naming the file, the line and the field.
RobotModel load_robot(const std::filesystem::path& path);
/// The YAML text of a robot description (degrees for angles, as a person would edit it).
std::string robot_to_yaml(const RobotModel& robot);
/// Writes a robot description file; throws ModelError when it cannot.
void save_robot(const RobotModel& robot, const std::filesystem::path& path);

}  // namespace fivebar::model
