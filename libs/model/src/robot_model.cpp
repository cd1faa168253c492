#include "fivebar/model/robot_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "shortest_text.hpp"

namespace fivebar::model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw ModelError(field + ": " + what);
}

void require_positive(double value, const std::string& field) {
  require(std::isfinite(value), field, "must be a finite number");
  require(value > 0.0, field, "must be positive");
}

void require_non_negative(double value, const std::string& field) {
  require(std::isfinite(value), field, "must be a finite number");
  require(value >= 0.0, field, "must not be negative");
}

void require_at_most(double value, double high, const std::string& field, const std::string& unit) {
  require(value <= high, field,
          "must not exceed " + shortest(high) + " " + unit + ", not " + shortest(value));
}

/// Positive and within [low, high].
void require_within(double value, double low, double high, const std::string& field,
                    const std::string& unit) {
  require_positive(value, field);
  require(value >= low && value <= high, field,
          "must lie in [" + shortest(low) + ", " + shortest(high) + "] " + unit + ", not " +
              shortest(value));
}

/// The limits of a set with their field names, in declaration order.
std::array<std::pair<double, const char*>, 5> named_limits(const ConstraintSet& set) {
  return {{{set.max_velocity, "max_velocity"},
           {set.max_acceleration_kinematic, "max_acceleration_kinematic"},
           {set.max_acceleration_dynamic, "max_acceleration_dynamic"},
           {set.max_jerk, "max_jerk"},
           {set.max_torque, "max_torque"}}};
}

/// Every limit positive and at most its bound (the torque at most `peak_torque` [N m]).
void validate_constraints(const ConstraintSet& set, const std::string& prefix, double peak_torque) {
  const std::array<std::pair<double, const char*>, 5> highs{{{bounds::kMaxVelocity, "rad/s"},
                                                             {bounds::kMaxAcceleration, "rad/s^2"},
                                                             {bounds::kMaxAcceleration, "rad/s^2"},
                                                             {bounds::kMaxJerk, "rad/s^3"},
                                                             {peak_torque, "N m (peak_torque)"}}};
  const auto limits = named_limits(set);
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const std::string field = prefix + "." + limits[i].second;
    require_positive(limits[i].first, field);
    require_at_most(limits[i].first, highs[i].first, field, highs[i].second);
  }
}

/// Each limit of `set` at most the same limit of the robot's hard set.
void require_within_robot(const ConstraintSet& set, const ConstraintSet& robot,
                          const std::string& prefix) {
  const auto limits = named_limits(set);
  const auto hard = named_limits(robot);
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const std::string name = limits[i].second;
    require(limits[i].first <= hard[i].first, prefix + "." + name,
            "must not exceed the hard limit constraints.robot." + name + " = " +
                shortest(hard[i].first) + ", not " + shortest(limits[i].first));
  }
}

/// Each coefficient within its bound, the Coulomb torques below `max_torque` [N m].
void validate_friction(const MotorFriction& friction, double max_torque) {
  for (const std::size_t motor : {std::size_t{0}, std::size_t{1}}) {
    const std::string which = " (motor " + std::to_string(motor + 1) + ")";
    const double viscous = friction.viscous[motor];
    const double coulomb = friction.coulomb[motor];
    require_non_negative(viscous, "friction.viscous");
    require_at_most(viscous, bounds::kMaxViscousFriction, "friction.viscous", "N m s/rad" + which);
    require_non_negative(coulomb, "friction.coulomb");
    require(coulomb < max_torque, "friction.coulomb",
            "must be below constraints.robot.max_torque = " + shortest(max_torque) +
                " N m (the drives could not move the motor), not " + shortest(coulomb) + which);
  }
  require_positive(friction.coulomb_velocity, "friction.coulomb_velocity");
  require_at_most(friction.coulomb_velocity, bounds::kMaxCoulombVelocity,
                  "friction.coulomb_velocity", "rad/s");
}

ConstraintSet constraint_set(double velocity, double accel_kinematic, double accel_dynamic,
                             double jerk, double torque) {
  return {velocity, accel_kinematic, accel_dynamic, jerk, torque};
}

}  // namespace

void RobotModel::validate() const {
  require(!name.empty(), "name", "must not be empty");
  const std::pair<double, const char*> lengths[] = {
      {geometry.proximal_1, "geometry.proximal_1"},
      {geometry.distal_2, "geometry.distal_2"},
      {geometry.proximal_3, "geometry.proximal_3"},
      {geometry.distal_4, "geometry.distal_4"},
      {geometry.base_distance, "geometry.base_distance"}};
  for (const auto& [length, field] : lengths) {
    require_within(length, bounds::kMinLength, bounds::kMaxLength, field, "m");
  }

  // The chain closes when some distance |A1 A2| is reachable by both the proximal links and the
  // distal pair: [max(0, d - l1 - l3, |l1 - l3| - d), d + l1 + l3] meets [|l2 - l4|, l2 + l4].
  const auto& g = geometry;
  const double elbow_min = std::max({0.0, g.base_distance - g.proximal_1 - g.proximal_3,
                                     std::abs(g.proximal_1 - g.proximal_3) - g.base_distance});
  const double elbow_max = g.base_distance + g.proximal_1 + g.proximal_3;
  const double distal_min = std::abs(g.distal_2 - g.distal_4);
  const double distal_max = g.distal_2 + g.distal_4;
  require(elbow_min <= distal_max && distal_min <= elbow_max, "geometry",
          "the links cannot close the chain (no elbow distance reachable by both sides)");

  static constexpr std::array<const char*, 4> kLinkNames{"links.proximal_1", "links.distal_2",
                                                         "links.proximal_3", "links.distal_4"};
  const std::array<double, 4> link_lengths{g.proximal_1, g.distal_2, g.proximal_3, g.distal_4};
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string prefix = kLinkNames[i];
    const LinkDynamics& link = links[i];
    const double length = link_lengths[i];
    require_positive(link.mass, prefix + ".mass");
    require_at_most(link.mass, bounds::kMaxMass, prefix + ".mass", "kg");
    for (const auto& [offset, key] :
         {std::pair{link.com_x, ".com_x"}, std::pair{link.com_y, ".com_y"}}) {
      require(std::isfinite(offset), prefix + key, "must be a finite number");
      require(std::abs(offset) <= length, prefix + key,
              "must lie within the link's length " + shortest(length) + " m of its joint, not " +
                  shortest(offset));
    }
    // All of a link's mass within one link length of its centre: I <= m l^2.
    require_non_negative(link.inertia_zz, prefix + ".inertia_zz");
    require(link.inertia_zz <= link.mass * length * length, prefix + ".inertia_zz",
            "must not exceed mass * length^2 = " + shortest(link.mass * length * length) +
                " kg m^2, not " + shortest(link.inertia_zz));
  }
  require_non_negative(rotor_inertia, "rotor_inertia");
  require_at_most(rotor_inertia, bounds::kMaxRotorInertia, "rotor_inertia", "kg m^2");
  require_positive(peak_torque, "peak_torque");
  require_at_most(peak_torque, bounds::kMaxPeakTorque, "peak_torque", "N m");

  const auto& lim = interference;
  const double shortest_link = *std::min_element(link_lengths.begin(), link_lengths.end());
  require_positive(lim.link_width, "interference.link_width");
  require_at_most(lim.link_width, shortest_link, "interference.link_width",
                  "m (the shortest link)");
  require_non_negative(lim.min_proximal_gap, "interference.min_proximal_gap");
  require_at_most(lim.min_proximal_gap, shortest_link, "interference.min_proximal_gap",
                  "m (the shortest link)");
  for (const auto& [value, field] :
       {std::pair{lim.restricted_angle_min, "interference.restricted_angle_min_deg"},
        std::pair{lim.distal_angle_min, "interference.distal_angle_min_deg"},
        std::pair{lim.distal_angle_max, "interference.distal_angle_max_deg"},
        std::pair{lim.restricted_angle_max, "interference.restricted_angle_max_deg"}}) {
    require(std::isfinite(value) && value >= 0.0 && value <= std::numbers::pi, field,
            "must lie in [0, 180] degrees");
  }
  require(lim.restricted_angle_min <= lim.distal_angle_min, "interference.restricted_angle_min_deg",
          "limits inverted: must not exceed distal_angle_min_deg");
  require(lim.distal_angle_min < lim.distal_angle_max, "interference.distal_angle_min_deg",
          "limits inverted: must be below distal_angle_max_deg");
  require(lim.distal_angle_max <= lim.restricted_angle_max, "interference.restricted_angle_max_deg",
          "limits inverted: must not be below distal_angle_max_deg");

  validate_constraints(robot, "constraints.robot", peak_torque);
  validate_constraints(planning, "constraints.planning", peak_torque);
  validate_constraints(restricted, "constraints.restricted", peak_torque);
  require_within_robot(planning, robot, "constraints.planning");
  require_within_robot(restricted, robot, "constraints.restricted");
  require(!working_modes.empty(), "working_modes", "must name at least one working mode");
  validate_friction(friction, robot.max_torque);
}

bool RobotModel::allows(WorkingMode mode) const {
  return std::find(working_modes.begin(), working_modes.end(), mode) != working_modes.end();
}

double RobotModel::arm_reach(int arm) const {
  return proximal(arm) + distal(arm);
}

RobotModel dextar() {
  RobotModel robot;
  robot.name = "dextar";
  robot.geometry = {0.230, 0.230, 0.230, 0.230, 0.275};
  robot.links = {LinkDynamics{0.838, 0.09163, 0.0, 0.00694},
                 LinkDynamics{0.43309048, 0.09860, 0.0, 0.00306266},
                 LinkDynamics{0.838, 0.09163, 0.0, 0.00694},
                 LinkDynamics{0.51444, 0.12294, 0.00011, 0.00423}};
  robot.interference = {0.040, 0.040, 35.0 * kDeg, 145.0 * kDeg, 18.0 * kDeg, 162.0 * kDeg};
  robot.planning = constraint_set(52.0, 220.0, 500.0, 60000.0, 20.0);
  robot.robot = constraint_set(52.0, 240.0, 1000.0, 60000.0, 22.0);
  robot.restricted = constraint_set(52.0, 10.0, 10.0, 60000.0, 1.0);
  return robot;
}

RobotModel rp5ah() {
  RobotModel robot = dextar();
  robot.name = "rp5ah";
  robot.geometry = {0.200, 0.260, 0.200, 0.260, 0.170};
  // Not published: DexTAR's links scaled by length (mass ~ l, centre ~ l, inertia ~ m l^2),
  // rounded to four digits.
  robot.links = {LinkDynamics{0.7287, 0.07968, 0.0, 0.004563},
                 LinkDynamics{0.4896, 0.1115, 0.0, 0.004424},
                 LinkDynamics{0.7287, 0.07968, 0.0, 0.004563},
                 LinkDynamics{0.5815, 0.1390, 0.000124, 0.006111}};
  robot.working_modes = {WorkingMode::MinusPlus};
  return robot;
}

std::vector<std::string> builtin_robot_names() {
  return {"dextar", "rp5ah"};
}

RobotModel resolve_robot(const std::string& name_or_path) {
  if (name_or_path == "dextar") return dextar();
  if (name_or_path == "rp5ah") return rp5ah();
  if (std::filesystem::exists(name_or_path)) return load_robot(name_or_path);
  throw ModelError("unknown robot '" + name_or_path +
                   "': not a built-in robot (dextar, rp5ah) nor an existing file");
}

}  // namespace fivebar::model
