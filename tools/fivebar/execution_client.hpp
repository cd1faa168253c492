// The CLI's side of fivebar-execd: where the robot is, commands and their acks, the end of an
// execution. Used by `fivebar execute`, `stop`, `hold`, `reset`, `estop` and `plan --from-current`.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::cli {

/// Where a robot is, as fivebar-execd publishes it.
struct RobotPosition {
  std::string robot_id;
  kinematics::Joints q = kinematics::Joints::Zero();           ///< measured, unwrapped [rad]
  kinematics::Joints plan_start = kinematics::Joints::Zero();  ///< q in the planner's range [rad]
  fivebar_ExecutionState state = fivebar_STATE_IDLE;
};

/// The latest sample of each robot on topic `name` (only robot_id's unless it is empty) within
/// `wait` [s]: once one robot is heard, 150 ms longer for the others when robot_id is empty.
template <class T>
std::map<std::string, T> latest_by_robot(const dds::Participant& participant, const char* name,
                                         const dds::Qos& qos, const std::string& robot_id,
                                         double wait) {
  using Clock = std::chrono::steady_clock;
  dds::Topic<T> topic(participant, name);
  dds::Reader<T> reader(participant, topic, qos);
  dds::SampleBuffer<T> buffer(16);
  std::map<std::string, T> seen;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(wait));
  auto settled = Clock::time_point::max();
  while (Clock::now() < std::min(deadline, settled)) {
    if (!reader.wait_for_data(DDS_MSECS(20))) continue;
    while (reader.take(buffer).count > 0) {
      for (std::size_t i = 0; i < buffer.size(); ++i) {
        if (!buffer.valid(i)) continue;
        const std::string id{dds::view(buffer[i].robot_id)};
        if (!robot_id.empty() && id != robot_id) continue;
        seen[id] = buffer[i];
        if (settled == Clock::time_point::max()) {
          settled = Clock::now() + std::chrono::milliseconds(robot_id.empty() ? 150 : 0);
        }
      }
    }
  }
  return seen;
}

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

/// The client id of a person's execution commands: USER@HOST (at most 64 characters), the same
/// in every process of theirs on this host, so that the holder of a robot's control is the
/// person, not one process (`--client-id` names another).
std::string person_client_id();

/// How an execution ended, as its status says.
struct ExecutionEnd {
  fivebar_ExecutionResult result = fivebar_RESULT_NONE;  ///< NONE: no end seen in time
  std::string message;
  double duration = 0.0;                                      ///< [s]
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
