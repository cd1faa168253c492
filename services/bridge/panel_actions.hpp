#pragma once

// The actions of the control panel (web/) through fivebar-bridge: Foxglove service calls in JSON
// turned into the contract's requests, as any client of plannerd and execd makes them
// (dds::Client over fivebar/plan_request and fivebar/execution_command), answered with what the
// planner or executor said. Plans are kept by the bridge (the last kKeptPlans) and executed by id.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/foxglove/protocol.hpp"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/mesh_client/requests.hpp"
#include "fivebar/trajectory/trajectory.hpp"

namespace fivebar::bridge {

/// Robots drawn and planned for, by robot_id.
using Robots = std::map<std::string, kinematics::FiveBar, std::less<>>;

/// Runs jobs one after another on a thread of its own (a DDS client makes one call at a time).
class JobQueue {
 public:
  JobQueue();
  ~JobQueue();
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;
  void push(std::function<void()> job);

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

/// The services: fivebar/plan, fivebar/execute, fivebar/stop, fivebar/hold, fivebar/reset,
/// fivebar/estop (ids 1-6; schemas in services/README.md).
std::vector<foxglove::Service> panel_services();

class PanelActions {
 public:
  /// Sends a JSON answer (ok) or a failure message (not ok) to the client that called.
  using Answer = std::function<void(std::uint64_t client_id, const foxglove::ServiceCall& call,
                                    bool ok, std::string text)>;
  /// Plans kept for fivebar/execute, the newest ones.
  static constexpr std::size_t kKeptPlans = 16;

  /// Throws dds::Error when the request writers cannot be made (a secured identity without the
  /// right to command).
  PanelActions(const dds::Participant& participant, const Robots& robots, Answer answer);

  /// Takes a call on the server thread; answered later from a worker.
  void call(std::uint64_t client_id, foxglove::ServiceCall call);
  /// Where a robot is now [rad] (fivebar/joint_state_monitor), the start of its plans.
  void observe(const std::string& robot_id, const kinematics::Joints& position);

 private:
  struct KeptPlan {
    std::string robot_id;
    std::uint64_t request_id = 0;
    std::vector<trajectory::TrajectoryPoint> points;
  };

  nlohmann::json plan(const nlohmann::json& request);
  nlohmann::json execute(const nlohmann::json& request);
  nlohmann::json command(fivebar_CommandKind kind, const nlohmann::json& request);
  nlohmann::json send_command(fivebar_ExecutionCommand& command);
  /// The robot a request names, or the only one whose position is known; throws otherwise.
  std::string robot_of(const nlohmann::json& request);

  const Robots& robots_;
  Answer answer_;
  dds::Client<fivebar_PlanRequest, fivebar_PlanResponse> planner_;
  mesh_client::ExecutionClient executor_;
  std::mutex mutex_;  ///< guards positions_, plans_
  std::map<std::string, kinematics::Joints> positions_;
  std::map<std::uint64_t, KeptPlan> plans_;  ///< by plan id (the request id)
  JobQueue planning_;                        ///< plans may take seconds
  JobQueue commanding_;                      ///< E-stop never waits behind a plan
};

}  // namespace fivebar::bridge
