#include "fivebar/execution_client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <pwd.h>
#include <unistd.h>

#include "fivebar/cli_support.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/mesh_client/requests.hpp"
#include "fivebar/mesh_support.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// Now plus `seconds`.
Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

RobotPosition read_robot_position(const dds::Participant& participant, const std::string& robot_id,
                                  double wait) {
  const auto seen =
      latest_by_robot<fivebar_JointState>(participant, fivebar_topic_names_JOINT_STATE_MONITOR,
                                          dds::reader_qos(dds::Profile::Telemetry), robot_id, wait);
  if (seen.empty()) {
    throw CommandFailed(
        "no joint state" + (robot_id.empty() ? std::string() : " of robot " + robot_id) +
        " from fivebar-execd within " + std::to_string(wait) + " s (is it running?)");
  }
  if (seen.size() > 1) {
    std::string names;
    for (const auto& [id, state] : seen) names += (names.empty() ? "" : ", ") + id;
    throw UsageError("several robots publish their joint state (" + names + "): give --robot");
  }
  const auto& [id, state] = *seen.begin();
  RobotPosition position;
  position.robot_id = id;
  position.q = {state.position[0], state.position[1]};
  position.plan_start = wire::start_in_search_range(position.q);
  position.state = state.state;
  return position;
}

std::string person_client_id() {
  const passwd* user = getpwuid(geteuid());
  std::string id =
      (user != nullptr ? std::string(user->pw_name) : "uid" + std::to_string(geteuid())) + "@" +
      contract::host_name();
  id.resize(std::min<std::size_t>(id.size(), 64));
  return id;
}

ExecutionClient::ExecutionClient(const dds::Participant& participant, std::string client_id)
    : client_(participant,
              {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}},
              std::move(client_id)),
      status_topic_(participant, fivebar_topic_names_EXECUTION_STATUS),
      status_reader_(participant, status_topic_,
                     dds::reader_qos(dds::Profile::State).keep_last(64)) {}

AckReply ExecutionClient::send(fivebar_ExecutionCommand& command, double wait) {
  dds::Sample<fivebar_ExecutionAck> ack;
  const dds::CallResult result =
      mesh_client::send_execution_command(client_, command, ack, seconds(wait));
  if (!result.ok())
    throw CommandFailed(std::string(wire::command_kind_name(command.kind)) + ": " + result.message);
  return {ack->accepted,           std::string(dds::view(ack->reason)),
          ack->command_id,         std::string(dds::view(ack->robot_id)),
          ack->refused_by_control, ack->control};
}

ExecutionEnd ExecutionClient::wait_for_end(std::uint64_t command_id, const std::string& robot_id,
                                           double timeout, const std::atomic<bool>* interrupt) {
  auto deadline = after(timeout);
  bool stop_sent = false;
  bool heard = false;
  while (Clock::now() < deadline) {
    if (interrupt != nullptr && interrupt->load() && !stop_sent) {
      stop_sent = true;
      dds::Sample<fivebar_ExecutionCommand> stop;
      static_cast<void>(dds::set_string(stop->robot_id, robot_id));
      stop->kind = fivebar_COMMAND_STOP;
      try {
        static_cast<void>(send(*stop, 2.0));
      } catch (const CommandFailed&) {
      }
      deadline = std::min(deadline, after(5.0));
    }
    if (!status_reader_.wait_for_data(DDS_MSECS(100))) {
      if (heard && status_reader_.liveliness().alive == 0) {
        return {fivebar_RESULT_ABORTED,
                "fivebar-execd is gone (its status writer is no longer alive)",
                0.0,
                {}};
      }
      continue;
    }
    while (status_reader_.take(buffer_).count > 0) {
      for (std::size_t i = 0; i < buffer_.size(); ++i) {
        if (!buffer_.valid(i)) continue;
        const fivebar_ExecutionStatus& status = buffer_[i];
        if (dds::view(status.robot_id) != robot_id) continue;
        heard = true;
        if (status.last_command_id == command_id &&
            dds::view(status.last_client_id) == client_id() &&
            status.last_result != fivebar_RESULT_NONE) {
          return {status.last_result,
                  std::string(dds::view(status.message)),
                  status.elapsed,
                  {status.max_tracking_error[0], status.max_tracking_error[1]}};
        }
      }
    }
  }
  return {};
}

bool ExecutionClient::hold_control(const std::string& robot_id, const std::atomic<bool>& interrupt,
                                   std::string& change) {
  bool held_seen = false;  // statuses from before the take may still be queued
  while (!interrupt.load()) {
    if (!status_reader_.wait_for_data(DDS_MSECS(100))) {
      if (held_seen && status_reader_.liveliness().alive == 0) {
        change = "fivebar-execd is gone (its status writer is no longer alive)";
        return false;
      }
      continue;
    }
    while (status_reader_.take(buffer_).count > 0) {
      for (std::size_t i = 0; i < buffer_.size(); ++i) {
        if (!buffer_.valid(i) || dds::view(buffer_[i].robot_id) != robot_id) continue;
        const bool held = dds::view(buffer_[i].control.client_id) == client_id();
        if (held_seen && !held) {
          change = std::string(dds::view(buffer_[i].control_change));
          return false;
        }
        held_seen = held_seen || held;
      }
    }
  }
  return true;
}

}  // namespace fivebar::cli
