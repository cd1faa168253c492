#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/kinematics/link_geometry.hpp"

namespace fivebar::workspace {

using kinematics::Vec2;

/// Bad obstacle data: the message names the obstacle (and the file and line when loaded).
class ObstacleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A disc in the base plane.
struct Circle {
  Vec2 centre = Vec2::Zero();  ///< [m]
  double radius = 0.0;         ///< [m], > 0
  void validate() const;       ///< throws ObstacleError
};

/// A rectangle of full side lengths `size`, turned by `angle` about its centre.
struct Box {
  Vec2 centre = Vec2::Zero();  ///< [m]
  Vec2 size = Vec2::Zero();    ///< full width along its own x, height along its own y [m], > 0
  double angle = 0.0;          ///< rotation from the base x axis, counter-clockwise [rad]
  void validate() const;       ///< throws ObstacleError
  /// Corners in counter-clockwise order [m].
  std::vector<Vec2> corners() const;
};

/// A convex polygon; vertices in either winding, at least three, no three collinear in a row.
struct ConvexPolygon {
  std::vector<Vec2> vertices;  ///< [m]
  void validate() const;       ///< throws ObstacleError (degenerate, non-convex, non-finite)
};

using Shape = std::variant<Circle, Box, ConvexPolygon>;

/// One named obstacle.
struct Obstacle {
  std::string name;
  Shape shape;
  void validate() const;  ///< throws ObstacleError naming the obstacle
};

/// The obstacles of a cell and what must clear them.
struct ObstacleSet {
  std::vector<Obstacle> obstacles;
  double tool_radius = 0.0;       ///< the tool is a disc of this radius about C that must clear [m]
  bool links_must_clear = false;  ///< the four link capsules (link width) must clear them too

  void validate() const;  ///< throws ObstacleError (also beyond kMaxObstacles)
  bool empty() const { return obstacles.empty(); }

  /// Most obstacles of a set: the bound of the wire's sequences (idl/fivebar/limits.idl
  /// MAX_OBSTACLES).
  static constexpr std::size_t kMaxObstacles = 256;
  /// Empty when `count` obstacles keep within kMaxObstacles; otherwise the count and the cap.
  static std::string count_problem(std::size_t count);
};

/// Parses the obstacle YAML format (see deploy/obstacles/move4.yaml); `source` names the text in
/// errors. Throws ObstacleError with source:line: field: what.
ObstacleSet obstacles_from_yaml(const std::string& yaml_text, const std::string& source);
/// Reads an obstacle file; throws ObstacleError.
ObstacleSet load_obstacles(const std::filesystem::path& path);

/// FCL collision geometry of an obstacle set, built once; queries are const and thread-safe.
class ObstacleField {
 public:
  /// Validates the set (throws ObstacleError) and builds the FCL shapes.
  explicit ObstacleField(ObstacleSet set);
  ~ObstacleField();
  ObstacleField(ObstacleField&&) noexcept;
  ObstacleField& operator=(ObstacleField&&) noexcept;

  const ObstacleSet& set() const { return set_; }

  /// Index of the first obstacle that the tool disc about `tool` touches, if any.
  std::optional<std::size_t> tool_hit(const Vec2& tool) const;
  /// Index of the first obstacle that one of the capsules touches, if any.
  std::optional<std::size_t> capsule_hit(const kinematics::Capsule& capsule) const;
  /// Index of the first obstacle that this pose hits: tool disc, then links when they must clear.
  std::optional<std::size_t> pose_hit(const kinematics::Pose& pose, double link_width) const;
  /// FCL distance from the tool disc about `tool` to obstacle `index` [m]; when they touch, some
  /// value <= 0 (FCL gives no penetration depth here).
  double tool_distance(const Vec2& tool, std::size_t index) const;

 private:
  struct Geometry;
  ObstacleSet set_;
  std::vector<Geometry> geometry_;
};

}  // namespace fivebar::workspace
