#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "fivebar/model/robot_model.hpp"
#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::wire {

inline constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;

/// FNV-1a 64 of data, continuing from `state`: stable across builds and hosts (std::hash is not).
std::uint64_t fnv1a64(std::string_view data, std::uint64_t state = kFnvOffset) noexcept;
/// 16 lower-case hex digits.
std::string hex_digest(std::uint64_t value);

/// Canonical text of an obstacle set (every number with 17 significant digits).
std::string canonical_obstacles(const workspace::ObstacleSet& obstacles);
/// Hash of the robot's description (its YAML text).
std::string description_hash(const model::RobotModel& robot);
/// Hash of what a joint-space map depends on: description, obstacles, cells per turn.
std::string environment_hash(const model::RobotModel& robot,
                             const workspace::ObstacleSet& obstacles, int cells_per_turn);

}  // namespace fivebar::wire
