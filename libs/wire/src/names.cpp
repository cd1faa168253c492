#include "fivebar/wire/names.hpp"

#include <array>
#include <cstddef>

namespace fivebar::wire {
namespace {

/// names[value] in IDL order, `unknown` out of range.
template <std::size_t N>
std::string_view name_of(int value, const std::array<std::string_view, N>& names,
                         std::string_view unknown) noexcept {
  return value >= 0 && static_cast<std::size_t>(value) < N ? names[static_cast<std::size_t>(value)]
                                                           : unknown;
}

constexpr std::array<std::string_view, 6> kServiceStates{"STARTING", "READY",    "BUSY",
                                                         "DEGRADED", "STOPPING", "FAULT"};
constexpr std::array<std::string_view, 3> kLoggerStates{"IDLE", "RECORDING", "FAULT"};
constexpr std::array<std::string_view, 3> kLoggerActions{"start", "stop", "split"};
constexpr std::array<std::string_view, 2> kObstacleActions{"replace", "clear"};
constexpr std::array<std::string_view, 3> kObstacleShapes{"circle", "box", "polygon"};

}  // namespace

std::string_view service_state_name(fivebar_ServiceState state) noexcept {
  return name_of(state, kServiceStates, "UNKNOWN");
}
std::string_view logger_state_name(fivebar_LoggerState state) noexcept {
  return name_of(state, kLoggerStates, "UNKNOWN");
}
std::string_view logger_action_name(fivebar_LoggerAction action) noexcept {
  return name_of(action, kLoggerActions, "unknown");
}
std::string_view obstacle_action_name(fivebar_ObstacleAction action) noexcept {
  return name_of(action, kObstacleActions, "unknown");
}
std::string_view obstacle_shape_name(fivebar_ObstacleShape shape) noexcept {
  return name_of(shape, kObstacleShapes, "unknown");
}

}  // namespace fivebar::wire
