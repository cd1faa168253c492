#include "fivebar/mesh_client/requests.hpp"

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/dds/sample.hpp"

namespace fivebar::mesh_client {

void fill_plan_request(const PlanAsk& ask, fivebar_PlanRequest& request) {
  dds::assign_string(request.robot_id, ask.robot_id, "robot_id");
  dds::assign_string(request.planner_id, ask.planner_id, "planner_id");
  request.start_position[0] = ask.start[0];
  request.start_position[1] = ask.start[1];
  request.goal = {ask.goal.x(), ask.goal.y()};
  if (!ask.path.empty()) {
    dds::resize(request.cartesian_path, static_cast<std::uint32_t>(ask.path.size()));
    for (std::size_t i = 0; i < ask.path.size(); ++i) {
      request.cartesian_path._buffer[i] = {ask.path[i].x(), ask.path[i].y()};
    }
    request.goal = request.cartesian_path._buffer[ask.path.size() - 1];
  }
  request.goal_mode = ask.goal_mode;
  request.method = ask.method;
  request.search = ask.search;
  request.timeout = ask.timeout;
  request.environment_version = ask.environment_version;
  request.limits = ask.limits;
}

dds::CallOptions plan_call_options(double timeout, dds_duration_t match_timeout) {
  const double attempt = (timeout > 0.0 ? timeout : 10.0) + 5.0;  // [s]
  return {.attempt_timeout = static_cast<dds_duration_t>(attempt * 1e9),
          .attempts = 2,
          .match_timeout = match_timeout};
}

dds::CallResult send_execution_command(ExecutionClient& client, fivebar_ExecutionCommand& command,
                                       dds::Sample<fivebar_ExecutionAck>& ack,
                                       dds_duration_t match_timeout) {
  static const std::string host = contract::host_name();
  static_cast<void>(dds::set_string(command.host, host.substr(0, sizeof command.host - 1)));
  return client.call(
      command, ack,
      {.attempt_timeout = DDS_SECS(8), .attempts = 2, .match_timeout = match_timeout});
}

}  // namespace fivebar::mesh_client
