#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/dds/request_writers.hpp"
#include "fivebar/drives/drive.hpp"
#include "fivebar/execution/control_ownership.hpp"
#include "fivebar/execution/execution_loop.hpp"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/sim/plant.hpp"

namespace fivebar::execd {

struct ExecdOptions {
  std::string drive = "sim";  ///< "sim", or "playback:FILE" (a run log of the robot)
  sim::PlantOptions plant;    ///< the simulated drive; its encoders are the playback's
  std::optional<kinematics::Joints> initial;  ///< simulated start [rad]; default: default_home()
  execution::ExecutorOptions executor;        ///< controller, supervisor
  execution::LoopOptions loop;                ///< real-time settings and queue sizes
  std::uint32_t monitor_decimation = 10;      ///< fivebar/joint_state_monitor gets every n-th cycle
  double status_period = 0.1;                 ///< execution status at least this often [s]
  double preempt_timeout = 5.0;  ///< a preempted execution must come to rest within [s]
  double claim_window = 1.0;     ///< at start, look this long for another executor of the robot [s]

  /// Throws dds::UsageError or model::ModelError naming the bad option.
  void validate() const;
};

/// fivebar-execd: one robot's executor (libs/execution) on a real-time thread, wired to the mesh.
/// Threads besides the loop: `commands` takes fivebar/execution_command and hands stop / hold /
/// reset / estop to the loop at once; `worker` checks and prepares trajectories (preempting when
/// asked) and answers every command on fivebar/execution_ack; `publisher` writes every cycle to
/// fivebar/joint_state, every n-th to fivebar/joint_state_monitor, and fivebar/execution_status
/// on every change and each status period. A repeated execution needs its commanding client: once
/// the writer of its command is lost (liveliness lease ended, or gone), the commands thread tells
/// the loop, which ends the loop at the end of the pass under way. Control ownership (issue 19):
/// the commands thread admits execute, stop, hold and reset only from the holder (or anyone on a
/// free robot), answers take and release, and frees the robot once the writer of the holder's
/// latest take is lost (the same liveliness); the publisher releases a control held for a run at
/// its end and publishes every change in the status.
class ExecutionService {
 public:
  /// Runs `robot` (robot_id: its name).
  ExecutionService(const dds::Participant& participant, model::RobotModel robot,
                   ExecdOptions options, std::shared_ptr<spdlog::logger> logger);
  ~ExecutionService();
  ExecutionService(const ExecutionService&) = delete;
  ExecutionService& operator=(const ExecutionService&) = delete;

  /// Starts the loop and the service threads; returns once the loop runs (its real-time setup
  /// logged).
  void start();
  /// Brings a running execution to rest, cuts the drives, publishes the last state, joins.
  void stop();

  const std::string& robot_id() const noexcept { return robot_id_; }
  /// Heartbeat state: BUSY while executing, FAULT in FAULT, DEGRADED in ESTOP, READY otherwise,
  /// and what is wrong (or, in HOLDING, that the drives are on).
  std::pair<fivebar_ServiceState, std::string> service_state() const;
  /// Loop body time over the period (median of the window).
  double load() const;

 private:
  /// What the service threads know of the loop: its latest cycle.
  struct Latest {
    bool known = false;
    kinematics::Joints q = kinematics::Joints::Zero();
    control::SupervisorState state = control::SupervisorState::Idle;
    std::uint64_t sequence = 0;
    execution::CommandKey active;
    bool active_repeats = false;  ///< the running execution is in loop mode
    std::string message;          ///< of the last execution that did not succeed
    double load = 0.0;
  };
  /// How an ack answers: its reason, and whether it is a refusal by control.
  struct Answer {
    bool accepted = false;
    std::string reason;
    bool refused_by_control = false;
  };
  struct Job {
    dds::Sample<fivebar_ExecutionCommand> command;
    std::optional<Answer> answer;  ///< set: answer with this and do nothing else
  };

  bool for_this_robot(const fivebar_ExecutionCommand& command) const;
  void accept(dds::Sample<fivebar_ExecutionCommand>&& command);
  /// Decides a command on control (under control_mutex_); nullopt: control lets it through.
  std::optional<Answer> decide_control(const fivebar_ExecutionCommand& command);
  /// Frees the robot once the writer of its holder's lease is lost.
  void release_a_lost_holder();
  /// change(control_) under control_mutex_; a change it made is logged and cues the publisher.
  template <class Change>
  decltype(auto) change_control(Change&& change);
  /// Releases a control held for the run `key` (ended, or refused) when it was its last.
  void run_over(const execution::CommandKey& key);
  /// The holder and its last change into a status.
  void control_into(fivebar_ExecutionStatus& status) const;
  void read_commands();
  /// Asks the loop to end the running loop once its client is lost, once per execution (`asked`).
  void end_loop_of_a_lost_client(execution::CommandKey& asked);
  void work();
  void execute(const fivebar_ExecutionCommand& command);
  /// Stops the running execution for `key`; false when it did not come to rest in time.
  bool preempt(const execution::CommandKey& key);
  void answer_acks();
  void reply(const execution::CommandKey& key, const Answer& answer);
  void publish();
  Latest latest() const;

  ExecdOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  model::RobotModel robot_;
  std::string robot_id_;
  kinematics::FiveBar five_bar_;
  std::unique_ptr<drives::Drive> drive_;
  execution::Executor executor_;
  execution::ExecutionLoop loop_;

  dds::Server<fivebar_ExecutionCommand, fivebar_ExecutionAck> server_;
  dds::RequestWriters command_writers_;  ///< who sent each command, and whether it is still alive
  dds::Topic<fivebar_ExecutionStatus> status_topic_;
  dds::Topic<fivebar_JointState> joint_topic_;
  dds::Topic<fivebar_JointState> monitor_topic_;
  dds::Writer<fivebar_ExecutionStatus> status_writer_;
  dds::Writer<fivebar_JointState> joint_writer_;
  dds::Writer<fivebar_JointState> monitor_writer_;

  mutable std::mutex latest_mutex_;
  Latest latest_;
  std::condition_variable position_known_;  ///< latest_.known became true

  mutable std::mutex control_mutex_;  ///< control_, lease_ and lease_writer_ between threads
  execution::ControlOwnership control_;
  execution::CommandKey lease_;                    ///< the holder's lease lease_writer_ is of
  dds_instance_handle_t lease_writer_ = 0;         ///< the writer of lease_, once known
  std::atomic<std::uint64_t> control_changes_{0};  ///< control_.changes(): the publisher's cue

  std::mutex jobs_mutex_;
  std::condition_variable jobs_ready_;
  std::deque<Job> jobs_;

  std::atomic<bool> stopping_{false};       ///< commands and worker threads end
  std::atomic<bool> loop_finished_{false};  ///< the loop returned: the publisher drains and ends
  bool started_ = false;
  std::thread loop_thread_;
  std::thread commands_thread_;
  std::thread worker_thread_;
  std::thread publisher_thread_;
};

}  // namespace fivebar::execd
