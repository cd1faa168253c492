#include "fivebar/wire/hash.hpp"

#include <cstdio>
#include <variant>

namespace fivebar::wire {

namespace {

void append_number(std::string& text, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g ", value);
  text += buffer;
}

void append_point(std::string& text, const kinematics::Vec2& point) {
  append_number(text, point.x());
  append_number(text, point.y());
}

}  // namespace

std::uint64_t fnv1a64(std::string_view data, std::uint64_t state) noexcept {
  for (const char c : data) {
    state ^= static_cast<unsigned char>(c);
    state *= 0x100000001b3ULL;
  }
  return state;
}

std::string hex_digest(std::uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

std::string canonical_obstacles(const workspace::ObstacleSet& obstacles) {
  std::string text = "tool_radius ";
  append_number(text, obstacles.tool_radius);
  text += obstacles.links_must_clear ? "links\n" : "tool\n";
  for (const workspace::Obstacle& obstacle : obstacles.obstacles) {
    text += obstacle.name + "\n";
    if (const auto* circle = std::get_if<workspace::Circle>(&obstacle.shape)) {
      text += "circle ";
      append_point(text, circle->centre);
      append_number(text, circle->radius);
    } else if (const auto* box = std::get_if<workspace::Box>(&obstacle.shape)) {
      text += "box ";
      append_point(text, box->centre);
      append_point(text, box->size);
      append_number(text, box->angle);
    } else {
      text += "polygon ";
      for (const auto& vertex : std::get<workspace::ConvexPolygon>(obstacle.shape).vertices) {
        append_point(text, vertex);
      }
    }
    text += "\n";
  }
  return text;
}

std::string description_hash(const model::RobotModel& robot) {
  return hex_digest(fnv1a64(model::robot_to_yaml(robot)));
}

std::string environment_hash(const model::RobotModel& robot,
                             const workspace::ObstacleSet& obstacles, int cells_per_turn) {
  std::uint64_t state = fnv1a64(model::robot_to_yaml(robot));
  state = fnv1a64(canonical_obstacles(obstacles), state);
  state = fnv1a64("cells_per_turn " + std::to_string(cells_per_turn), state);
  return hex_digest(state);
}

}  // namespace fivebar::wire
