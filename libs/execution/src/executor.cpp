#include "fivebar/execution/executor.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::execution {
namespace {

using control::SupervisorState;

std::string describe(const CommandKey& key) {
  return "command " + std::to_string(key.id) + " of " + std::string(key.client_id());
}

}  // namespace

CommandKey CommandKey::make(std::string_view client, std::uint64_t id) noexcept {
  CommandKey key;
  const std::size_t n = std::min(client.size(), kClientIdSize - 1);
  std::memcpy(key.client.data(), client.data(), n);
  key.client[n] = '\0';
  key.id = id;
  return key;
}

std::string_view CommandKey::client_id() const noexcept {
  return {client.data(), strnlen(client.data(), client.size())};
}

std::string_view to_string(CommandKind kind) {
  switch (kind) {
    case CommandKind::Execute:
      return "execute";
    case CommandKind::Stop:
      return "stop";
    case CommandKind::Hold:
      return "hold";
    case CommandKind::Reset:
      return "reset";
    case CommandKind::Estop:
      return "estop";
    case CommandKind::EndLoop:
      return "end-loop";
  }
  return "unknown";
}

std::string_view to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::None:
      return "none";
    case Outcome::Succeeded:
      return "succeeded";
    case Outcome::Rejected:
      return "rejected";
    case Outcome::Aborted:
      return "aborted";
    case Outcome::Fault:
      return "fault";
  }
  return "unknown";
}

std::string Verdict::message() const {
  const std::string state_name(control::to_string(state));
  switch (cause) {
    case Cause::None:
      return "";
    case Cause::Check:
      return check.message();
    case Cause::Busy:
      return "busy: " + describe(by) +
             " is executing (send the new one with preempt to replace it)";
    case Cause::NotExecuting:
      return "nothing is executing (state " + state_name + ")";
    case Cause::NeedsReset:
      return "the executor is in " + state_name + ": send reset first";
    case Cause::StillMoving:
      return "an execution is running: stop it first";
    case Cause::Completed:
      return repetitions > 0 ? "completed after " + std::to_string(repetitions) + " repetitions"
                             : "completed";
    case Cause::Stopped:
      return "stopped by " + describe(by);
    case Cause::ClientLost:
      return "loop ended: commanding client " + std::string(by.client_id()) +
             " lost (liveliness), at the end of pass " + std::to_string(repetitions + 1);
    case Cause::Preempted:
      return "preempted by " + describe(by);
    case Cause::Watchdog:
      return std::string(control::to_string(control::StopCause::Watchdog)) + ": brought to rest";
    case Cause::Estop:
      return "emergency stop by " + describe(by) + ": drives off";
    case Cause::Fault:
      return "fault: " + std::string(control::to_string(fault)) + ": drives off";
    case Cause::DriveFault:
      return "drive fault: " + std::string(drive.message()) + ": drives off";
    case Cause::Shutdown:
      return "fivebar-execd is stopping: drives off";
    case Cause::NoBuffer:
      return "no free trajectory buffer or command queue slot: retry later";
    case Cause::InvalidCommand:
      return "the command cannot be carried out: execute without a trajectory";
  }
  return "unknown cause";
}

void ExecutorOptions::validate() const {
  controller.validate();
  supervisor.validate();
}

Joints default_home(const model::RobotModel& robot) {
  const kinematics::FiveBar five_bar(robot);
  const auto mode = model::WorkingMode::MinusPlus;
  const auto q = five_bar.inverse(Vec2(0.0, 0.330), mode);
  if (!q || !robot.allows(mode) ||
      five_bar.interference(*q).state == kinematics::CellState::Blocked) {
    throw model::ModelError(
        "robot " + robot.name +
        ": the tool cannot start at (0, 0.330) m in -+; give the initial joints");
  }
  return *q;
}

Executor::Executor(const model::RobotModel& robot, const ExecutorOptions& options,
                   drives::Drive& drive)
    : drive_((options.validate(), drive)),
      supervisor_(dynamics::DynamicModel(robot), options.controller, options.supervisor,
                  drive.encoders()) {}

control::CheckResult Executor::prepare(trajectory::Trajectory candidate, const Joints& current,
                                       bool loop, control::PreparedTrajectory& out) const {
  return supervisor_.prepare(std::move(candidate), current, loop, out);
}

Ack Executor::answer(const Command& command, bool accepted, const Verdict& verdict) const {
  return {command.kind, command.key, accepted, command.internal, verdict};
}

Ack Executor::execute(const Command& command, control::PreparedTrajectory* trajectory) {
  const SupervisorState state = supervisor_.state();
  if (trajectory == nullptr || trajectory->trajectory.points.size() < 2) {
    return answer(command, false, {.cause = Cause::InvalidCommand});
  }
  if (state == SupervisorState::Fault || state == SupervisorState::Estop) {
    return answer(command, false, {.cause = Cause::NeedsReset, .state = state});
  }
  if (state == SupervisorState::Executing) {
    return answer(command, false, {.cause = Cause::Busy, .by = current_.key});
  }
  const double duration = trajectory->trajectory.duration();
  const bool repeat = trajectory->loop;
  const control::CheckResult check = supervisor_.execute(*trajectory, drive_.time());
  if (!check.ok()) return answer(command, false, {.cause = Cause::Check, .check = check});
  active_ = true;
  current_ = ExecutionRecord{};
  current_.key = command.key;
  current_.started = drive_.time();
  current_.duration = duration;
  current_.repeat = repeat;
  stop_verdict_ = {};
  ++changes_;
  return answer(command, true);
}

Ack Executor::apply(const Command& command, control::PreparedTrajectory* trajectory) {
  const SupervisorState state = supervisor_.state();
  const bool halted = state == SupervisorState::Fault || state == SupervisorState::Estop;
  switch (command.kind) {
    case CommandKind::Execute:
      return execute(command, trajectory);
    case CommandKind::EndLoop:
      if (active_ && current_.key == command.key && supervisor_.end_loop()) {
        stop_verdict_ = {.cause = Cause::ClientLost, .by = command.key};
        return answer(command, true);
      }
      return answer(command, false, {.cause = Cause::NotExecuting, .state = state});
    case CommandKind::Stop:
    case CommandKind::Hold:
      if (state == SupervisorState::Executing) {
        supervisor_.stop();
        if (stop_verdict_.cause == Cause::None || stop_verdict_.cause == Cause::ClientLost) {
          stop_verdict_ = {.cause = command.preempt ? Cause::Preempted : Cause::Stopped,
                           .by = command.key};
        }
        return answer(command, true);
      }
      if (command.kind == CommandKind::Stop) {
        return answer(command, false, {.cause = Cause::NotExecuting, .state = state});
      }
      if (halted) return answer(command, false, {.cause = Cause::NeedsReset, .state = state});
      if (state == SupervisorState::Holding || supervisor_.hold()) {
        ++changes_;
        return answer(command, true);
      }
      return answer(command, false,
                    {.cause = Cause::Check, .check = {control::Violation::NoPosition}});
    case CommandKind::Reset:
      if (state == SupervisorState::Executing) {
        return answer(command, false, {.cause = Cause::StillMoving});
      }
      if (state != SupervisorState::Idle) {
        supervisor_.reset();
        ++changes_;
      }
      return answer(command, true);
    case CommandKind::Estop:
      supervisor_.estop();
      static_cast<void>(drive_.disable());  // off already, if it fails
      if (active_) end_active(Outcome::Aborted, {.cause = Cause::Estop, .by = command.key});
      ++changes_;
      return answer(command, true);
  }
  return answer(command, false, {.cause = Cause::InvalidCommand});
}

double Executor::rest_speed() const {
  if (sequence_ < recent_q_.size()) return std::numeric_limits<double>::infinity();
  const Joints& now = recent_q_[(sequence_ - 1) % recent_q_.size()];
  const Joints& oldest = recent_q_[sequence_ % recent_q_.size()];
  return (now - oldest).cwiseAbs().maxCoeff() /
         (static_cast<double>(recent_q_.size() - 1) * period());
}

void Executor::feed_watchdog(double age) {
  supervisor_.heartbeat(drive_.time() - age);
}

void Executor::end_active(Outcome outcome, const Verdict& verdict) {
  current_.outcome = outcome;
  current_.verdict = verdict;
  if (outcome == Outcome::Succeeded) current_.progress = 1.0;
  last_ = current_;
  active_ = false;
  stop_verdict_ = {};
  ++changes_;
}

drives::DriveStatus Executor::switch_drives(bool on) {
  if (on == drive_.enabled()) return {};
  return on ? drive_.enable() : drive_.disable();
}

void Executor::drive_fault(const drives::DriveStatus& status) {
  if (shut_down_ || supervisor_.state() == SupervisorState::Estop) return;
  supervisor_.estop();
  static_cast<void>(drive_.disable());  // off already, if it fails
  if (!active_) {
    current_ = ExecutionRecord{};
    current_.started = reading_.time;
  }
  end_active(Outcome::Fault, {.cause = Cause::DriveFault, .drive = status});
}

void Executor::cycle(CycleReport& report) {
  // A failed read leaves the last reading: the supervisor, cut first, steps on it drives off.
  const drives::DriveStatus read = drive_.read(reading_);
  if (!read.ok()) drive_fault(read);
  const control::StepOutput out = supervisor_.step(reading_.time, reading_.counts);
  drives::DriveStatus written = switch_drives(out.drives_enabled && !shut_down_);
  if (written.ok()) written = drive_.write({out.torque, period()});

  if (active_) {
    current_.elapsed = reading_.time - current_.started;
    current_.max_error = out.max_error;
    current_.verdict.repetitions = out.repetitions;
    if (out.stopping == control::StopCause::Watchdog && stop_verdict_.cause == Cause::None) {
      stop_verdict_.cause = Cause::Watchdog;
    }
    switch (out.state) {
      case SupervisorState::Executing:
        current_.progress = out.progress;
        break;
      case SupervisorState::Holding:
        if (stop_verdict_.cause == Cause::None) {
          end_active(Outcome::Succeeded,
                     {.cause = Cause::Completed, .repetitions = out.repetitions});
        } else {
          Verdict verdict = stop_verdict_;
          verdict.repetitions = out.repetitions;
          end_active(Outcome::Aborted, verdict);
        }
        break;
      case SupervisorState::Fault:
        end_active(Outcome::Fault, {.cause = Cause::Fault, .fault = out.fault});
        break;
      case SupervisorState::Idle:
      case SupervisorState::Estop:
        end_active(Outcome::Aborted, {.cause = Cause::Estop});
        break;
    }
  }
  if (!written.ok()) drive_fault(written);
  recent_q_[sequence_ % recent_q_.size()] = out.q;
  if (out.state != last_state_) {
    last_state_ = out.state;
    ++changes_;
  }
  report.sequence = sequence_++;
  report.time = reading_.time;
  report.step = out;
  report.active = active_;
  report.current = current_;
  report.last = last_;
  report.changes = changes_;
}

bool Executor::shutdown(bool immediately) {
  if (!immediately) {
    if (!executing()) {
      // Holding: until the robot is at rest, so that it does not coast on once the drives are off.
      return supervisor_.state() != SupervisorState::Holding ||
             rest_speed() <= supervisor_.config().rest_velocity;
    }
    supervisor_.stop();
    if (stop_verdict_.cause == Cause::None) stop_verdict_.cause = Cause::Shutdown;
    return false;
  }
  supervisor_.estop();
  static_cast<void>(drive_.disable());  // off already, if it fails
  if (active_) end_active(Outcome::Aborted, {.cause = Cause::Shutdown});
  shut_down_ = true;
  ++changes_;
  return true;
}

}  // namespace fivebar::execution
