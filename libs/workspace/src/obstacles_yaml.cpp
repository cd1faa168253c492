// YAML form of an obstacle set: SI lengths, box angles in degrees (angle_deg).
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <vector>

#include "fivebar/workspace/obstacles.hpp"
#include "fivebar/yaml/duplicate_keys.hpp"

namespace fivebar::workspace {
namespace {

/// Counts the entries of the root's `obstacles` list as the parser reads it and stops the reading
/// (ObstacleError) at the first entry beyond ObstacleSet::kMaxObstacles, before any node is built.
class ObstacleCounter : public YAML::EventHandler {
 public:
  explicit ObstacleCounter(const std::string& source) : source_(source) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { begin_node(mark, {}); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { begin_node(mark, {}); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    begin_node(mark, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    const bool obstacles = begin_node(mark, {});
    levels_.push_back({false, 0, obstacles});
  }
  void OnSequenceEnd() override { levels_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    begin_node(mark, {});
    levels_.push_back({true, 0, false});
  }
  void OnMapEnd() override { levels_.pop_back(); }

 private:
  struct Level {
    bool map = false;
    std::size_t nodes = 0;   ///< keys and values of a map, entries of a list
    bool obstacles = false;  ///< the list of the root's `obstacles` key
  };

  /// Counts a node in its parent; true when it is the value of the root's `obstacles` key.
  bool begin_node(const YAML::Mark& mark, const std::string& scalar) {
    if (levels_.empty()) return false;
    Level& parent = levels_.back();
    const std::size_t index = parent.nodes++;
    if (parent.obstacles && index == ObstacleSet::kMaxObstacles) {
      throw ObstacleError(source_ + ":" + std::to_string(mark.line + 1) + ": obstacles[" +
                          std::to_string(index) + "]: at least " +
                          ObstacleSet::count_problem(index + 1));
    }
    if (levels_.size() != 1 || !parent.map) return false;
    if (index % 2 == 0) root_key_ = scalar;
    return index % 2 == 1 && root_key_ == "obstacles";
  }

  const std::string& source_;
  std::vector<Level> levels_;
  std::string root_key_;  ///< the key of the root's value being read
};

/// Reads one YAML document with file:line: field: what errors and no unknown keys.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field,
                         const std::string& what) const {
    throw ObstacleError(source_ + ":" + std::to_string(at.Mark().line + 1) + ": " + field + ": " +
                        what);
  }

  void only_keys(const YAML::Node& map, const std::string& field,
                 const std::set<std::string>& keys) const {
    if (!map.IsMap()) fail(map, field, "must be a mapping");
    for (const auto& entry : map) {
      const std::string key = entry.first.Scalar();
      if (!keys.contains(key)) fail(entry.first, field + "." + key, "unknown field");
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key,
                      const std::string& field) const {
    const YAML::Node child = map[key];
    if (!child) fail(map, field + "." + key, "missing field");
    return child;
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(node, field, "must be a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, field, "'" + node.Scalar() + "' is not a number");
    }
    if (!std::isfinite(value)) fail(node, field, "must be a finite number, not " + node.Scalar());
    return value;
  }

  Vec2 point(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() != 2) fail(node, field, "must be a pair [x, y]");
    return {number(node[0], field + "[0]"), number(node[1], field + "[1]")};
  }

  /// Runs a shape's validate() and reports its error at the shape's line.
  template <typename ShapeT>
  ShapeT checked(ShapeT shape, const YAML::Node& at, const std::string& field) const {
    try {
      shape.validate();
    } catch (const ObstacleError& error) {
      fail(at, field, error.what());
    }
    return shape;
  }

  Shape shape(const YAML::Node& entry, const std::string& field) const {
    if (const YAML::Node node = entry["circle"]) {
      only_keys(node, field + ".circle", {"centre", "radius"});
      Circle circle{point(required(node, "centre", field + ".circle"), field + ".circle.centre"),
                    number(required(node, "radius", field + ".circle"), field + ".circle.radius")};
      return checked(circle, node, field + ".circle");
    }
    if (const YAML::Node node = entry["box"]) {
      only_keys(node, field + ".box", {"centre", "size", "angle_deg"});
      Box box;
      box.centre = point(required(node, "centre", field + ".box"), field + ".box.centre");
      box.size = point(required(node, "size", field + ".box"), field + ".box.size");
      if (node["angle_deg"]) {
        box.angle = number(node["angle_deg"], field + ".box.angle_deg") * std::numbers::pi / 180.0;
      }
      return checked(box, node, field + ".box");
    }
    if (const YAML::Node node = entry["polygon"]) {
      if (!node.IsSequence()) fail(node, field + ".polygon", "must be a list of [x, y] vertices");
      ConvexPolygon polygon;
      for (std::size_t i = 0; i < node.size(); ++i) {
        polygon.vertices.push_back(point(node[i], field + ".polygon[" + std::to_string(i) + "]"));
      }
      return checked(polygon, node, field + ".polygon");
    }
    fail(entry, field, "needs one shape: circle, box or polygon");
  }

  ObstacleSet read(const std::string& text) const {
    YAML::Node root;
    try {
      std::istringstream stream(text);
      YAML::Parser parser(stream);
      ObstacleCounter counter(source_);
      parser.HandleNextDocument(counter);
      root = YAML::Load(text);
    } catch (const YAML::Exception& error) {
      throw ObstacleError(source_ + ":" + std::to_string(error.mark.line + 1) +
                          ": not valid YAML: " + error.msg);
    }
    if (const auto duplicate = yaml::find_duplicate_key(root)) {
      throw ObstacleError(duplicate->describe(source_));
    }
    if (!root.IsMap()) throw ObstacleError(source_ + ": document must be a mapping");
    only_keys(root, "document", {"tool_radius", "links_must_clear", "obstacles"});
    ObstacleSet set;
    if (root["tool_radius"]) set.tool_radius = number(root["tool_radius"], "tool_radius");
    if (set.tool_radius < 0.0) fail(root["tool_radius"], "tool_radius", "must not be negative");
    if (const YAML::Node flag = root["links_must_clear"]) {
      try {
        set.links_must_clear = flag.as<bool>();
      } catch (const YAML::Exception&) {
        fail(flag, "links_must_clear", "must be true or false");
      }
    }
    const YAML::Node list = required(root, "obstacles", "document");
    if (!list.IsSequence()) fail(list, "obstacles", "must be a list");
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node entry = list[i];
      const std::string field = "obstacles[" + std::to_string(i) + "]";
      only_keys(entry, field, {"name", "circle", "box", "polygon"});
      const int shapes =
          (entry["circle"] ? 1 : 0) + (entry["box"] ? 1 : 0) + (entry["polygon"] ? 1 : 0);
      if (shapes != 1) fail(entry, field, "needs exactly one shape: circle, box or polygon");
      Obstacle obstacle;
      obstacle.name = entry["name"] ? entry["name"].Scalar() : "obstacle " + std::to_string(i);
      if (!names.insert(obstacle.name).second) {
        fail(entry, field + ".name", "'" + obstacle.name + "' is used twice");
      }
      obstacle.shape = shape(entry, field);
      set.obstacles.push_back(std::move(obstacle));
    }
    return set;
  }

 private:
  std::string source_;
};

}  // namespace

ObstacleSet obstacles_from_yaml(const std::string& yaml_text, const std::string& source) {
  return Reader(source).read(yaml_text);
}

ObstacleSet load_obstacles(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw ObstacleError(path.string() + ": cannot open the obstacle file");
  std::stringstream text;
  text << file.rdbuf();
  return obstacles_from_yaml(text.str(), path.string());
}

}  // namespace fivebar::workspace
