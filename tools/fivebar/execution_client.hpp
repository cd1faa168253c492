// The CLI's side of fivebar-execd: where the robot is, commands and their acks, the end of an
// execution. Used by `fivebar execute`, `stop`, `hold`, `reset`, `estop` and `plan --from-current`.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "fivebar/dds/request_reply.hpp"
#include "fivebar/dds/types.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::cli {

/// Where a robot is, as fivebar-execd publishes it.
struct RobotPosition {
  std::string robot_id;
  kinematics::Joints q = kinematics::Joints::Zero();           ///< measured, unwrapped [rad]
  kinematics::Joints plan_start = kinematics::Joints::Zero();  ///< q in the planner's range [rad]
  fivebar_ExecutionState state = fivebar_STATE_IDLE;
};

/// The latest joint state of robot_id (empty: the only robot publishing one) within `wait` [s];
/// CommandFailed when none comes, UsageError when robot_id is empty and several robots publish.
RobotPosition read_robot_position(const dds::Participant& participant, const std::string& robot_id,
                                  double wait);

/// An execd's answer to a command.
struct AckReply {
  bool accepted = false;
  std::string reason;
  std::uint64_t command_id = 0;
  std::string robot_id;
  bool refused_by_control = false;  ///< another client holds the robot's control
  fivebar_ControlHolder control{};  ///< the holder once the command was decided
};

/// This machine's host name ("host" when it has none).
std::string host_name();
/// The client id of a person's execution commands: USER@HOST (at most 64 characters), the same
/// in every process of theirs on this host, so that the holder of a robot's control is the
/// person, not one process (`--client-id` names another).
std::string person_client_id();

/// How an execution ended, as its status says.
struct ExecutionEnd {
  fivebar_ExecutionResult result = fivebar_RESULT_NONE;  ///< NONE: no end seen in time
  std::string message;
  double duration = 0.0;  ///< [s]
  kinematics::Joints max_error = kinematics::Joints::Zero();  ///< [rad]
};

/// Commands to the robots' executors and their execution status.
class ExecutionClient {
 public:
  ExecutionClient(const dds::Participant& participant, std::string client_id);

  /// Sends `command` (its client_id, command_id and host are set here) and waits for its ack;
  /// CommandFailed when no fivebar-execd answers within `wait` [s].
  AckReply send(fivebar_ExecutionCommand& command, double wait);
  /// Waits up to `timeout` [s] for the end of execution command_id on robot_id. When `interrupt`
  /// becomes true, sends STOP once and keeps waiting (up to 5 s more).
  ExecutionEnd wait_for_end(std::uint64_t command_id, const std::string& robot_id, double timeout,
                            const std::atomic<bool>* interrupt = nullptr);
  /// Waits while this client holds the control of robot_id: true once `interrupt` becomes true,
  /// false once a status shows it no longer does (`change` then says why).
  bool hold_control(const std::string& robot_id, const std::atomic<bool>& interrupt,
                    std::string& change);
  const std::string& client_id() const { return client_.client_id(); }

 private:
  dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck> client_;
  dds::Topic<fivebar_ExecutionStatus> status_topic_;
  dds::Reader<fivebar_ExecutionStatus> status_reader_;
  dds::SampleBuffer<fivebar_ExecutionStatus> buffer_{64};
};

}  // namespace fivebar::cli
