#pragma once

#include <string_view>

#include "fivebar/environment.h"
#include "fivebar/status.h"

namespace fivebar::wire {

// The one name of each value of the contract's enums that has no library counterpart (the others
// are beside their conversions: execution.hpp, plan.hpp). A state, as monitors show it, is in
// capitals; any other value in lower case, as the CLI takes it. Out of range: "UNKNOWN" for a
// state, "unknown" otherwise.

/// "STARTING", "READY", "BUSY", "DEGRADED", "STOPPING", "FAULT".
std::string_view service_state_name(fivebar_ServiceState state) noexcept;
/// "IDLE", "RECORDING", "FAULT".
std::string_view logger_state_name(fivebar_LoggerState state) noexcept;
/// "start", "stop", "split".
std::string_view logger_action_name(fivebar_LoggerAction action) noexcept;
/// "replace", "clear".
std::string_view obstacle_action_name(fivebar_ObstacleAction action) noexcept;
/// "circle", "box", "polygon".
std::string_view obstacle_shape_name(fivebar_ObstacleShape shape) noexcept;

}  // namespace fivebar::wire
