// YAML form of a robot description. Lengths in metres, masses in kg, inertias in kg m^2, limits in
// SI; interference angles in degrees (keys end in _deg) because people edit these files. The
// optional friction block gives one number for both motors or a list [motor 1, motor 2].
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "fivebar/model/robot_model.hpp"
#include "fivebar/yaml/duplicate_keys.hpp"
#include "shortest_text.hpp"

namespace fivebar::model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// 1-based line of `key` inside the mapping `node` (the mapping's own line if it is absent).
int key_line(const YAML::Node& node, const std::string& key) {
  for (const auto& entry : node) {
    if (entry.first.Scalar() == key) return entry.first.Mark().line + 1;
  }
  return node.Mark().line + 1;
}

/// A YAML mapping that must hold exactly the keys read from it; errors name source, line, field.
class StrictMap {
 public:
  /// `line` is the 1-based line of the key that holds this mapping (its own line at the top).
  StrictMap(YAML::Node node, std::string source, std::string path, int line)
      : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)), line_(line) {
    if (!node_.IsMap()) fail(node_, path_.empty() ? "document" : path_, "must be a mapping");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field,
                         const std::string& what) const {
    const int line = &at == &node_ ? line_ : at.Mark().line + 1;
    throw ModelError(source_ + ":" + std::to_string(line) + ": " + field + ": " + what);
  }

  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  YAML::Node required(const std::string& key) {
    seen_.insert(key);
    YAML::Node child = node_[key];
    if (!child) fail(node_, field(key), "missing field");
    return child;
  }

  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  /// The finite number held by `child`, the value of `field`.
  double number_in(const YAML::Node& child, const std::string& field) const {
    if (!child.IsScalar()) fail(child, field, "must be a number");
    const std::string text = child.Scalar();
    double value = 0.0;
    try {
      value = child.as<double>();
    } catch (const YAML::Exception&) {
      fail(child, field, "'" + text + "' is not a number");
    }
    if (!std::isfinite(value)) fail(child, field, "must be a finite number, not " + text);
    return value;
  }

  double number(const std::string& key) { return number_in(required(key), field(key)); }

  /// One value per motor: a number for both, or a list of two [q1, q3].
  std::array<double, 2> per_motor(const std::string& key) {
    const YAML::Node child = required(key);
    if (child.IsScalar()) {
      const double both = number_in(child, field(key));
      return {both, both};
    }
    if (!child.IsSequence() || child.size() != 2) {
      fail(child, field(key), "must be a number or a list of two numbers [motor 1, motor 2]");
    }
    return {number_in(child[0], field(key)), number_in(child[1], field(key))};
  }

  double number_or(const std::string& key, double fallback) {
    return has(key) ? number(key) : (seen_.insert(key), fallback);
  }

  std::string text(const std::string& key) {
    const YAML::Node child = required(key);
    if (!child.IsScalar()) fail(child, field(key), "must be a string");
    return child.Scalar();
  }

  StrictMap map(const std::string& key) {
    YAML::Node child = required(key);
    return StrictMap(child, source_, field(key), key_line(node_, key));
  }

  /// Every key of the mapping must have been read.
  void finish() const {
    for (const auto& entry : node_) {
      const std::string key = entry.first.Scalar();
      if (!seen_.contains(key)) fail(entry.first, field(key), "unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::set<std::string> seen_;
  int line_;
};

LinkDynamics read_link(StrictMap map) {
  LinkDynamics link;
  link.mass = map.number("mass");
  link.com_x = map.number("com_x");
  link.com_y = map.number("com_y");
  link.inertia_zz = map.number("inertia_zz");
  map.finish();
  return link;
}

ConstraintSet read_constraints(StrictMap map) {
  ConstraintSet set;
  set.max_velocity = map.number("max_velocity");
  set.max_acceleration_kinematic = map.number("max_acceleration_kinematic");
  set.max_acceleration_dynamic = map.number("max_acceleration_dynamic");
  set.max_jerk = map.number("max_jerk");
  set.max_torque = map.number("max_torque");
  map.finish();
  return set;
}

/// Line of the node at a dotted field path ("a.b.c"), or of the deepest parent that exists.
int line_of(const YAML::Node& root, const std::string& dotted) {
  YAML::Node node = root;
  int line = 1;
  std::stringstream parts(dotted);
  std::string part;
  while (std::getline(parts, part, '.')) {
    // Field names of angles carry a _deg suffix in the file only.
    if (!node.IsMap()) break;
    if (!node[part] && node[part + "_deg"]) part += "_deg";
    if (!node[part]) break;
    line = key_line(node, part);
    node = node[part];
  }
  return line;
}

void emit_link(YAML::Emitter& out, const char* key, const LinkDynamics& link) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "mass" << YAML::Value << shortest(link.mass);
  out << YAML::Key << "com_x" << YAML::Value << shortest(link.com_x);
  out << YAML::Key << "com_y" << YAML::Value << shortest(link.com_y);
  out << YAML::Key << "inertia_zz" << YAML::Value << shortest(link.inertia_zz);
  out << YAML::EndMap;
}

void emit_constraints(YAML::Emitter& out, const char* key, const ConstraintSet& set) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "max_velocity" << YAML::Value << shortest(set.max_velocity);
  out << YAML::Key << "max_acceleration_kinematic" << YAML::Value
      << shortest(set.max_acceleration_kinematic);
  out << YAML::Key << "max_acceleration_dynamic" << YAML::Value
      << shortest(set.max_acceleration_dynamic);
  out << YAML::Key << "max_jerk" << YAML::Value << shortest(set.max_jerk);
  out << YAML::Key << "max_torque" << YAML::Value << shortest(set.max_torque);
  out << YAML::EndMap;
}

}  // namespace

RobotModel robot_from_yaml(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& error) {
    throw ModelError(source + ":" + std::to_string(error.mark.line + 1) + ": " + error.msg);
  }
  if (const auto duplicate = yaml::find_duplicate_key(root)) {
    throw ModelError(duplicate->describe(source));
  }
  StrictMap doc(root, source, "", 1);
  RobotModel robot;
  robot.name = doc.text("name");

  StrictMap geometry = doc.map("geometry");
  robot.geometry.proximal_1 = geometry.number("proximal_1");
  robot.geometry.distal_2 = geometry.number("distal_2");
  robot.geometry.proximal_3 = geometry.number("proximal_3");
  robot.geometry.distal_4 = geometry.number("distal_4");
  robot.geometry.base_distance = geometry.number("base_distance");
  geometry.finish();

  StrictMap links = doc.map("links");
  robot.links[0] = read_link(links.map("proximal_1"));
  robot.links[1] = read_link(links.map("distal_2"));
  robot.links[2] = read_link(links.map("proximal_3"));
  robot.links[3] = read_link(links.map("distal_4"));
  links.finish();

  robot.rotor_inertia = doc.number_or("rotor_inertia", 0.0);
  robot.peak_torque = doc.number_or("peak_torque", robot.peak_torque);

  if (doc.has("working_modes")) {
    const YAML::Node modes = doc.required("working_modes");
    if (!modes.IsSequence()) doc.fail(modes, "working_modes", "must be a list such as [\"-+\"]");
    robot.working_modes.clear();
    for (const auto& entry : modes) {
      const auto mode = entry.IsScalar() ? parse_working_mode(entry.Scalar()) : std::nullopt;
      if (!mode) doc.fail(entry, "working_modes", "each entry must be one of --, -+, +-, ++");
      robot.working_modes.push_back(*mode);
    }
  }

  StrictMap interference = doc.map("interference");
  robot.interference.link_width = interference.number("link_width");
  robot.interference.min_proximal_gap = interference.number("min_proximal_gap");
  robot.interference.distal_angle_min = interference.number("distal_angle_min_deg") * kDeg;
  robot.interference.distal_angle_max = interference.number("distal_angle_max_deg") * kDeg;
  robot.interference.restricted_angle_min = interference.number("restricted_angle_min_deg") * kDeg;
  robot.interference.restricted_angle_max = interference.number("restricted_angle_max_deg") * kDeg;
  interference.finish();

  StrictMap constraints = doc.map("constraints");
  robot.planning = read_constraints(constraints.map("planning"));
  robot.robot = read_constraints(constraints.map("robot"));
  robot.restricted = read_constraints(constraints.map("restricted"));
  constraints.finish();

  if (doc.has("friction")) {
    StrictMap friction = doc.map("friction");
    robot.friction.viscous = friction.per_motor("viscous");
    robot.friction.coulomb = friction.per_motor("coulomb");
    robot.friction.coulomb_velocity =
        friction.number_or("coulomb_velocity", robot.friction.coulomb_velocity);
    friction.finish();
  }
  doc.finish();

  try {
    robot.validate();
  } catch (const ModelError& error) {
    const std::string message = error.what();
    const std::string field = message.substr(0, message.find(':'));
    throw ModelError(source + ":" + std::to_string(line_of(root, field)) + ": " + message);
  }
  return robot;
}

RobotModel load_robot(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw ModelError(path.string() + ": cannot open robot description");
  std::stringstream text;
  text << file.rdbuf();
  return robot_from_yaml(text.str(), path.string());
}

std::string robot_to_yaml(const RobotModel& robot) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << robot.name;
  out << YAML::Key << "geometry" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "proximal_1" << YAML::Value << shortest(robot.geometry.proximal_1);
  out << YAML::Key << "distal_2" << YAML::Value << shortest(robot.geometry.distal_2);
  out << YAML::Key << "proximal_3" << YAML::Value << shortest(robot.geometry.proximal_3);
  out << YAML::Key << "distal_4" << YAML::Value << shortest(robot.geometry.distal_4);
  out << YAML::Key << "base_distance" << YAML::Value << shortest(robot.geometry.base_distance);
  out << YAML::EndMap;
  out << YAML::Key << "links" << YAML::Value << YAML::BeginMap;
  emit_link(out, "proximal_1", robot.links[0]);
  emit_link(out, "distal_2", robot.links[1]);
  emit_link(out, "proximal_3", robot.links[2]);
  emit_link(out, "distal_4", robot.links[3]);
  out << YAML::EndMap;
  out << YAML::Key << "rotor_inertia" << YAML::Value << shortest(robot.rotor_inertia);
  out << YAML::Key << "peak_torque" << YAML::Value << shortest(robot.peak_torque);
  out << YAML::Key << "working_modes" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const WorkingMode mode : robot.working_modes) out << std::string(to_string(mode));
  out << YAML::EndSeq;
  const auto& lim = robot.interference;
  out << YAML::Key << "interference" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "link_width" << YAML::Value << shortest(lim.link_width);
  out << YAML::Key << "min_proximal_gap" << YAML::Value << shortest(lim.min_proximal_gap);
  out << YAML::Key << "distal_angle_min_deg" << YAML::Value
      << shortest(lim.distal_angle_min / kDeg);
  out << YAML::Key << "distal_angle_max_deg" << YAML::Value
      << shortest(lim.distal_angle_max / kDeg);
  out << YAML::Key << "restricted_angle_min_deg" << YAML::Value
      << shortest(lim.restricted_angle_min / kDeg);
  out << YAML::Key << "restricted_angle_max_deg" << YAML::Value
      << shortest(lim.restricted_angle_max / kDeg);
  out << YAML::EndMap;
  out << YAML::Key << "constraints" << YAML::Value << YAML::BeginMap;
  emit_constraints(out, "planning", robot.planning);
  emit_constraints(out, "robot", robot.robot);
  emit_constraints(out, "restricted", robot.restricted);
  out << YAML::EndMap;
  if (robot.friction.any()) {
    const MotorFriction& friction = robot.friction;
    out << YAML::Key << "friction" << YAML::Value << YAML::BeginMap;
    for (const auto& [key, values] :
         {std::pair{"viscous", friction.viscous}, std::pair{"coulomb", friction.coulomb}}) {
      out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << shortest(values[0])
          << shortest(values[1]) << YAML::EndSeq;
    }
    out << YAML::Key << "coulomb_velocity" << YAML::Value << shortest(friction.coulomb_velocity);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void save_robot(const RobotModel& robot, const std::filesystem::path& path) {
  robot.validate();
  std::ofstream file(path);
  if (!file) throw ModelError(path.string() + ": cannot write robot description");
  file << robot_to_yaml(robot);
  if (!file) throw ModelError(path.string() + ": write failed");
}

}  // namespace fivebar::model
