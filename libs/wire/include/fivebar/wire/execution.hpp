#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "fivebar/execution.h"
#include "fivebar/execution/control_ownership.hpp"
#include "fivebar/execution/executor.hpp"
#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::wire {

/// "IDLE", "EXECUTING", "HOLDING", "FAULT", "ESTOP"; "UNKNOWN" out of range.
std::string_view state_name(fivebar_ExecutionState state) noexcept;
fivebar_ExecutionState state_to_wire(control::SupervisorState state) noexcept;

/// "none", "succeeded", "rejected", "aborted", "fault"; "unknown" out of range.
std::string_view result_name(fivebar_ExecutionResult result) noexcept;
fivebar_ExecutionResult result_to_wire(execution::Outcome outcome) noexcept;

/// The executor's command kind of the wire value; nullopt for the control commands (take,
/// release: the service's) and out of range.
std::optional<execution::CommandKind> command_kind_from_wire(fivebar_CommandKind kind) noexcept;
/// "execute", "stop", "hold", "reset", "estop", "take-control", "release-control"; "unknown" out
/// of range.
std::string_view command_kind_name(fivebar_CommandKind kind) noexcept;

/// The holder of a robot's control on the wire (its lease and runs stay in execd).
void control_to_wire(const execution::ControlHolder& holder, fivebar_ControlHolder& out);

/// Writes trajectory points into a wire sequence (grown with dds_realloc).
void points_to_wire(std::span<const trajectory::TrajectoryPoint> points,
                    dds_sequence_fivebar_TrajectoryPoint& sequence);
/// The points of a wire sequence as library trajectory points.
std::vector<trajectory::TrajectoryPoint> points_from_wire(
    const dds_sequence_fivebar_TrajectoryPoint& sequence);

/// The loop timing on the wire.
void timing_to_wire(const execution::LoopTiming& timing, fivebar_LoopTiming& out) noexcept;

/// The joint state of a cycle, except robot_id and working_mode (the caller's). No allocation.
void joint_state_to_wire(const execution::CycleReport& report, fivebar_JointState& out) noexcept;

/// The execution status of a cycle, except robot_id: the running execution's progress, times and
/// errors, or the last one's when none runs; the last one's result and, when it did not succeed,
/// its reason.
void status_to_wire(const execution::CycleReport& report, fivebar_ExecutionStatus& out);

}  // namespace fivebar::wire
