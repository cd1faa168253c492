#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "fivebar/control/supervisor.hpp"
#include "fivebar/drives/drive.hpp"
#include "fivebar/execution/loop_statistics.hpp"

namespace fivebar::execution {

using kinematics::Joints;
using Vec2 = Eigen::Vector2d;

/// Size of a client id with its NUL (the wire bound string<64>).
inline constexpr std::size_t kClientIdSize = 65;

/// The key of a command (ExecutionCommand's client_id and command_id), fixed-size for the loop.
struct CommandKey {
  std::array<char, kClientIdSize> client{};  ///< NUL-terminated
  std::uint64_t id = 0;

  /// The first 64 characters of client, and id.
  static CommandKey make(std::string_view client, std::uint64_t id) noexcept;
  std::string_view client_id() const noexcept;
  bool operator==(const CommandKey&) const = default;
};

/// EndLoop is the service's own (never on the wire): the loop of execution `key` ends at the end
/// of its pass, its commanding client being gone.
enum class CommandKind { Execute, Stop, Hold, Reset, Estop, EndLoop };
/// "execute", "stop", "hold", "reset", "estop", "end-loop".
std::string_view to_string(CommandKind kind);

/// How an execution ended (or a command was answered).
enum class Outcome { None, Succeeded, Rejected, Aborted, Fault };
/// "none", "succeeded", "rejected", "aborted", "fault".
std::string_view to_string(Outcome outcome);

/// Why a command was refused or an execution ended; Verdict::message() words it, off the loop.
enum class Cause {
  None,
  Check,           ///< the trajectory check refused it (Verdict::check)
  Busy,            ///< an execution is running and the command does not preempt it
  NotExecuting,    ///< stop while nothing executes
  NeedsReset,      ///< refused in FAULT or ESTOP (Verdict::state)
  StillMoving,     ///< reset while executing
  Completed,       ///< the trajectory ran to its end
  Stopped,         ///< brought to rest by a stop or hold command (Verdict::by)
  ClientLost,      ///< loop mode ended at the end of a pass: its client is gone (Verdict::by)
  Preempted,       ///< brought to rest for a preempting execute (Verdict::by)
  Watchdog,        ///< brought to rest: the watchdog was not fed in time
  Estop,           ///< emergency stop (Verdict::by)
  Fault,           ///< the supervisor cut the drives (Verdict::fault)
  DriveFault,      ///< a drive call failed; drives cut (Verdict::drive)
  Shutdown,        ///< the service stopped
  NoBuffer,        ///< no free trajectory buffer or command queue slot
  InvalidCommand,  ///< the command cannot be carried out as sent (e.g. no trajectory)
};

/// A cause with its details. Plain data: copied through the loop's queues.
struct Verdict {
  Cause cause = Cause::None;
  control::CheckResult check{};                                     ///< Check
  control::Fault fault = control::Fault::None;                      ///< Fault
  control::SupervisorState state = control::SupervisorState::Idle;  ///< NeedsReset, NotExecuting
  CommandKey by{};               ///< Stopped, Preempted, Estop; ClientLost: the execution itself
  std::int64_t repetitions = 0;  ///< loop mode: passes done
  drives::DriveStatus drive{};   ///< DriveFault

  /// One sentence for a person (allocates: not for the loop).
  std::string message() const;
};

/// A command for the loop thread.
struct Command {
  CommandKind kind = CommandKind::Stop;
  CommandKey key;
  bool preempt = false;   ///< Stop: brings the execution to rest for the execute `key`
  bool internal = false;  ///< sent by the service itself: its ack goes to no client
  int slot = -1;          ///< Execute: the trajectory buffer prepared for it
};

/// The loop's answer to a command.
struct Ack {
  CommandKind kind = CommandKind::Stop;
  CommandKey key;
  bool accepted = false;
  bool internal = false;
  Verdict verdict;  ///< why it was refused
};

/// An execution: the one running, or the last one that ended.
struct ExecutionRecord {
  CommandKey key;
  Outcome outcome = Outcome::None;  ///< None while it runs
  Verdict verdict;                  ///< how it ended
  double started = 0.0;             ///< drive time of its start [s]
  double elapsed = 0.0;             ///< time since its start, or its length once ended [s]
  double duration = 0.0;            ///< of its trajectory, one pass [s]
  double progress = 0.0;            ///< along the trajectory, in [0, 1]
  Vec2 max_error = Vec2::Zero();    ///< largest |q_d - q| while it ran [rad]
  bool repeat = false;              ///< loop mode
};

/// Everything one cycle tells the service threads.
struct CycleReport {
  std::uint64_t sequence = 0;  ///< cycle number, from 0
  double stamp = 0.0;          ///< CLOCK_MONOTONIC at the cycle's wake-up [s] (set by the loop)
  double time = 0.0;           ///< drive time at the encoder reading [s]
  control::StepOutput step;    ///< what the supervisor did
  bool active = false;         ///< an execution runs: `current`
  ExecutionRecord current;
  ExecutionRecord last;       ///< the last execution that ended
  std::uint64_t changes = 0;  ///< +1 when the state, the running or the last execution changes
  LoopTiming timing;          ///< of the loop (set by the loop)
};

/// What the executor is made of besides the robot and its drives.
struct ExecutorOptions {
  control::ControllerOptions controller;
  control::SupervisorConfig supervisor;  ///< its period is the loop period

  /// Throws std::invalid_argument / model::ModelError naming the bad field.
  void validate() const;
};

/// The tool at (0, 0.330) m in the -+ working mode (DexTAR's and the RP-5AH's usual start).
/// Throws model::ModelError when the robot cannot be there.
Joints default_home(const model::RobotModel& robot);

/// One robot's executor without threads or DDS: the robot's drives (drives::Drive, e.g. the
/// simulated plant), the supervisor (controller on the nominal model), and the bookkeeping of
/// which command runs and how the last one ended. Deterministic with a simulated or recorded
/// drive: its time advances one period per cycle(). A failed drive call in the cycle cuts the
/// drives (ESTOP) and ends the running execution as a fault with the drive's message (with none
/// running, an execution without a command key records it).
///
/// Threads: prepare() reads only what never changes after construction, so any thread may call
/// it while the loop runs; everything else belongs to the loop thread and neither allocates nor
/// blocks.
class Executor {
 public:
  /// Drives `drive`, which must outlive the executor. Throws on bad options or encoders.
  Executor(const model::RobotModel& robot, const ExecutorOptions& options, drives::Drive& drive);

  /// Supervisor::prepare against `current`, the robot's position.
  control::CheckResult prepare(trajectory::Trajectory candidate, const Joints& current, bool loop,
                               control::PreparedTrajectory& out) const;

  /// Carries out a command now. Execute swaps `trajectory` (prepared) in when it starts; the
  /// previous trajectory comes back in it, to be freed off the loop.
  Ack apply(const Command& command, control::PreparedTrajectory* trajectory);
  /// The watchdog was last fed `age` [s] ago (on the service's clock).
  void feed_watchdog(double age);
  /// One period: encoders read, supervisor step, torque written to the drives for the period.
  /// Fills `report` except its stamp and timing.
  void cycle(CycleReport& report);
  /// The service stops. Not `immediately`: brings a running execution to rest, true once nothing
  /// runs and the robot is at rest (supervisor rest_velocity). `immediately`: drives off for good
  /// (a running execution aborted); true.
  bool shutdown(bool immediately);

  bool executing() const { return supervisor_.state() == control::SupervisorState::Executing; }
  const control::Supervisor& supervisor() const { return supervisor_; }
  double period() const { return supervisor_.config().period; }

 private:
  /// Largest mean joint speed over the last 20 cycles (infinite before) [rad/s].
  double rest_speed() const;
  /// Ends the running execution with outcome and verdict.
  void end_active(Outcome outcome, const Verdict& verdict);
  Ack answer(const Command& command, bool accepted, const Verdict& verdict = {}) const;
  Ack execute(const Command& command, control::PreparedTrajectory* trajectory);
  /// Drives on or off as the step says; the status of the call, if one was needed.
  drives::DriveStatus switch_drives(bool on);
  /// A drive call failed: drives cut, the execution (running or not) ends with `status`.
  void drive_fault(const drives::DriveStatus& status);

  drives::Drive& drive_;
  drives::DriveState reading_;  ///< the last good encoder reading
  control::Supervisor supervisor_;
  std::uint64_t sequence_ = 0;
  std::uint64_t changes_ = 0;
  control::SupervisorState last_state_ = control::SupervisorState::Idle;
  std::array<Joints, 21> recent_q_{};  ///< measured q of the last cycles, by sequence number
  bool active_ = false;
  ExecutionRecord current_;
  ExecutionRecord last_;
  Verdict stop_verdict_;  ///< why the running execution is being brought to rest
  bool shut_down_ = false;
};

}  // namespace fivebar::execution
