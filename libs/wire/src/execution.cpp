#include "fivebar/wire/execution.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"

namespace fivebar::wire {
namespace {

using control::SupervisorState;

void copy2(const Eigen::Vector2d& value, double (&out)[2]) noexcept {
  out[0] = value[0];
  out[1] = value[1];
}

/// A client id into a wire field of the same bound.
void copy_client(const execution::CommandKey& key,
                 char (&field)[execution::kClientIdSize]) noexcept {
  std::memcpy(field, key.client.data(), execution::kClientIdSize);
  field[execution::kClientIdSize - 1] = '\0';
}

}  // namespace

std::string_view state_name(fivebar_ExecutionState state) noexcept {
  switch (state) {
    case fivebar_STATE_IDLE:
      return "IDLE";
    case fivebar_STATE_EXECUTING:
      return "EXECUTING";
    case fivebar_STATE_HOLDING:
      return "HOLDING";
    case fivebar_STATE_FAULT:
      return "FAULT";
    case fivebar_STATE_ESTOP:
      return "ESTOP";
  }
  return "UNKNOWN";
}

fivebar_ExecutionState state_to_wire(SupervisorState state) noexcept {
  switch (state) {
    case SupervisorState::Idle:
      return fivebar_STATE_IDLE;
    case SupervisorState::Executing:
      return fivebar_STATE_EXECUTING;
    case SupervisorState::Holding:
      return fivebar_STATE_HOLDING;
    case SupervisorState::Fault:
      return fivebar_STATE_FAULT;
    case SupervisorState::Estop:
      return fivebar_STATE_ESTOP;
  }
  return fivebar_STATE_FAULT;
}

std::string_view result_name(fivebar_ExecutionResult result) noexcept {
  switch (result) {
    case fivebar_RESULT_NONE:
      return "none";
    case fivebar_RESULT_SUCCEEDED:
      return "succeeded";
    case fivebar_RESULT_REJECTED:
      return "rejected";
    case fivebar_RESULT_ABORTED:
      return "aborted";
    case fivebar_RESULT_FAULT:
      return "fault";
  }
  return "unknown";
}

fivebar_ExecutionResult result_to_wire(execution::Outcome outcome) noexcept {
  switch (outcome) {
    case execution::Outcome::None:
      return fivebar_RESULT_NONE;
    case execution::Outcome::Succeeded:
      return fivebar_RESULT_SUCCEEDED;
    case execution::Outcome::Rejected:
      return fivebar_RESULT_REJECTED;
    case execution::Outcome::Aborted:
      return fivebar_RESULT_ABORTED;
    case execution::Outcome::Fault:
      return fivebar_RESULT_FAULT;
  }
  return fivebar_RESULT_NONE;
}

std::optional<execution::CommandKind> command_kind_from_wire(fivebar_CommandKind kind) noexcept {
  switch (kind) {
    case fivebar_COMMAND_EXECUTE:
      return execution::CommandKind::Execute;
    case fivebar_COMMAND_STOP:
      return execution::CommandKind::Stop;
    case fivebar_COMMAND_HOLD:
      return execution::CommandKind::Hold;
    case fivebar_COMMAND_RESET:
      return execution::CommandKind::Reset;
    case fivebar_COMMAND_ESTOP:
      return execution::CommandKind::Estop;
    case fivebar_COMMAND_TAKE_CONTROL:
    case fivebar_COMMAND_RELEASE_CONTROL:
      break;  // the service's, never the executor's
  }
  return std::nullopt;
}

std::string_view command_kind_name(fivebar_CommandKind kind) noexcept {
  if (kind == fivebar_COMMAND_TAKE_CONTROL) return "take-control";
  if (kind == fivebar_COMMAND_RELEASE_CONTROL) return "release-control";
  const auto known = command_kind_from_wire(kind);
  return known ? execution::to_string(*known) : "unknown";
}

void control_to_wire(const execution::ControlHolder& holder, fivebar_ControlHolder& out) {
  static_cast<void>(dds::set_string(out.client_id, holder.client_id));
  static_cast<void>(dds::set_string(out.host, holder.host));
  out.since = holder.since_seconds();
  out.for_run = holder.for_run;
}

void points_to_wire(std::span<const trajectory::TrajectoryPoint> points,
                    dds_sequence_fivebar_TrajectoryPoint& sequence) {
  dds::resize(sequence, static_cast<std::uint32_t>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    fivebar_TrajectoryPoint& out = sequence._buffer[i];
    out.time_from_start = points[i].time;
    copy2(points[i].position, out.position);
    copy2(points[i].velocity, out.velocity);
    copy2(points[i].acceleration, out.acceleration);
    copy2(points[i].effort, out.effort);
  }
}

std::vector<trajectory::TrajectoryPoint> points_from_wire(
    const dds_sequence_fivebar_TrajectoryPoint& sequence) {
  std::vector<trajectory::TrajectoryPoint> points(sequence._length);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const fivebar_TrajectoryPoint& in = sequence._buffer[i];
    points[i].time = in.time_from_start;
    points[i].position = {in.position[0], in.position[1]};
    points[i].velocity = {in.velocity[0], in.velocity[1]};
    points[i].acceleration = {in.acceleration[0], in.acceleration[1]};
    points[i].effort = {in.effort[0], in.effort[1]};
  }
  return points;
}

void timing_to_wire(const execution::LoopTiming& timing, fivebar_LoopTiming& out) noexcept {
  out.period = timing.period;
  out.lateness_last = timing.lateness_last;
  out.lateness_mean = timing.lateness_mean;
  out.lateness_p99 = timing.lateness_p99;
  out.lateness_max = timing.lateness_max;
  out.compute_max = timing.compute_max;
  out.cycles = timing.cycles;
  out.overruns = timing.overruns;
}

void joint_state_to_wire(const execution::CycleReport& report, fivebar_JointState& out) noexcept {
  const control::StepOutput& step = report.step;
  out.sequence_number = report.sequence;
  out.stamp = report.stamp;
  copy2(step.q, out.position);
  copy2(step.qd, out.velocity);
  copy2(step.torque, out.effort);
  copy2(step.desired.position, out.desired_position);
  copy2(step.desired.velocity, out.desired_velocity);
  copy2(step.error, out.position_error);
  out.state = state_to_wire(step.state);
}

void status_to_wire(const execution::CycleReport& report, fivebar_ExecutionStatus& out) {
  out.state = state_to_wire(report.step.state);
  const execution::ExecutionRecord& shown = report.active ? report.current : report.last;
  copy_client(report.active ? report.current.key : execution::CommandKey{}, out.active_client_id);
  out.active_command_id = report.active ? report.current.key.id : 0;
  out.progress = shown.progress;
  out.elapsed = shown.elapsed;
  out.duration = shown.duration;
  copy2(report.step.error, out.tracking_error);
  copy2(shown.max_error, out.max_tracking_error);
  copy_client(report.last.key, out.last_client_id);
  out.last_command_id = report.last.key.id;
  out.last_result = result_to_wire(report.last.outcome);
  const bool explained = report.last.outcome == execution::Outcome::Aborted ||
                         report.last.outcome == execution::Outcome::Fault;
  const std::string message = explained ? report.last.verdict.message() : std::string();
  static_cast<void>(dds::set_string(out.message, message.substr(0, sizeof out.message - 1)));
  timing_to_wire(report.timing, out.timing);
}

}  // namespace fivebar::wire
