#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/logger.h>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::plannerd {

struct PlannerOptions {
  std::vector<std::string> robots{"dextar",
                                  "rp5ah"};  ///< models plannerd can plan for (robot_id = name)
  unsigned workers = 2;                      ///< planning threads
  std::size_t queue = 16;                    ///< requests waiting beyond the busy workers
  wire::RequestDefaults defaults;
  std::size_t versions_kept = 4;  ///< environment versions kept per robot
  /// How long a worker that finished a job polls the queue before it sleeps [us]: a request that
  /// comes meanwhile (a client's next one) starts without the wake-up of a sleeping thread.
  double idle_spin_us = 400.0;
  /// Memory of the replies kept for repeated requests [bytes] (dds::ServerOptions::cache_bytes).
  std::size_t reply_cache_bytes = std::size_t{64} << 20;
  static constexpr double kMaxIdleSpinUs = 10000.0;
  /// Throws dds::UsageError for zero workers or queue, or an idle spin outside [0, kMaxIdleSpinUs]
  /// us.
  void validate() const;
};

/// fivebar-plannerd: keeps a TrajectoryPlanner per robot and environment version (on the map envd
/// publishes, with its obstacle set; the content hash of the local description must match), and
/// serves fivebar/plan_request with a worker pool and a bounded queue. Of several planners, the
/// one named by the request's planner_id answers, or for an untargeted request the live planner
/// with the lowest instance id (idl/README.md). A request with start_from_current starts at the
/// robot's latest joint state on fivebar/joint_state_monitor (published by fivebar-execd).
class PlannerService {
 public:
  PlannerService(const dds::Participant& participant, PlannerOptions options,
                 std::string instance_id, std::shared_ptr<spdlog::logger> logger);
  ~PlannerService();
  PlannerService(const PlannerService&) = delete;
  PlannerService& operator=(const PlannerService&) = delete;

  /// Requests are taken on the thread that delivers them (validated there, rejected or answered
  /// busy at once, queued for the workers otherwise); this sends, for up to timeout, the immediate
  /// answers that had to wait until a new requester's reply reader was matched.
  void serve(dds_duration_t timeout);
  /// From now on this planner takes requests: targeted at it, or untargeted when it has the lowest
  /// live id. Until then they wait in its reader (a client sending while plannerd settles is
  /// answered once it is ready, not after a retry).
  void set_ready();
  /// True once some environment's planner has been built.
  bool has_environment() const;
  /// Why a map envd published was not adopted (an older version than the one held, or a version
  /// given to another map), empty while every robot plans on envd's latest map.
  std::string environment_problem() const;
  double load() const;                ///< busy workers / workers
  std::uint32_t queue_depth() const;  ///< requests waiting
  void stop();

 private:
  struct Environment {
    std::uint64_t version = 0;
    std::string content_hash;
    std::shared_ptr<const model::RobotModel> robot;
    std::shared_ptr<const trajectory::TrajectoryPlanner> planner;
  };
  struct PendingMap {
    std::uint64_t version = 0;
    std::string content_hash;
    double resolution = 0.0;
    std::vector<kinematics::CellState> states;  ///< library layout, index i1 * n + i3
  };
  /// An admitted request waiting for a worker.
  struct Job {
    dds::Sample<fivebar_PlanResponse> response;  ///< key and planner id set
    Environment environment;
    trajectory::Admission admission;
    std::chrono::steady_clock::time_point received;
    double validation_time = 0.0;  ///< [s]
  };

  bool claims(const fivebar_PlanRequest& request);
  /// On the delivering thread: validates, then queues the job or answers (rejected, busy) at once.
  void accept(dds::Sample<fivebar_PlanRequest>&& request);
  void work();
  /// Polls (yielding) for up to idle_spin_us until a job is queued or the service stops.
  void poll_queue();
  /// The request mapped by wire and admitted by its environment's planner (once); false with the
  /// response's status and message set.
  bool check_request(const fivebar_PlanRequest& request, fivebar_PlanResponse& response,
                     Job& job) const;
  void plan(Job& job) const;
  /// What the log says of a response that is not PLAN_OK, empty for PLAN_OK.
  static std::string describe_refusal(const fivebar_PlanResponse& response);
  std::optional<Environment> environment_for(const fivebar_PlanRequest& request,
                                             std::string& problem) const;
  /// The robot's measured joints from its executor's latest joint state, if one is alive.
  std::optional<kinematics::Joints> current_position(const std::string& robot_id) const;
  void watch_environment();
  void try_build(const std::string& robot_id);
  /// Whether a map of this version and hash replaces what the robot's planner holds: a planner
  /// never trades its map for an older version, nor for another map under a version it has.
  struct Adoption {
    enum class Verdict { Adopt, AlreadyHeld, Refuse } verdict = Verdict::Adopt;
    std::string reason;  ///< of a refusal
  };
  Adoption adoption_of(const std::string& robot_id, std::uint64_t version,
                       const std::string& content_hash) const;

  PlannerOptions options_;
  std::string instance_id_;
  std::shared_ptr<spdlog::logger> logger_;
  std::map<std::string, std::shared_ptr<const model::RobotModel>> models_;
  dds::Server<fivebar_PlanRequest, fivebar_PlanResponse> server_;
  contract::ServiceMonitor monitor_;
  dds::Topic<fivebar_JointSpaceMap> map_topic_;
  dds::Topic<fivebar_ObstacleSet> obstacle_topic_;
  dds::Reader<fivebar_JointSpaceMap> map_reader_;
  dds::Reader<fivebar_ObstacleSet> obstacle_reader_;
  dds::Topic<fivebar_JointState> joint_topic_;
  mutable dds::Reader<fivebar_JointState>
      joint_reader_;  ///< read by the workers (reads are thread-safe)

  std::atomic<bool> stop_{false};
  std::string claim_owner_;  ///< lowest live planner, refreshed every kClaimRefresh (delivering
                             ///< thread only)
  std::chrono::steady_clock::time_point claim_checked_{};

  mutable std::mutex environment_mutex_;
  std::map<std::string, std::deque<Environment>> environments_;  ///< newest last
  std::map<std::string, PendingMap> pending_maps_;               ///< touched by the watcher only
  std::map<std::string, std::map<std::uint64_t, workspace::ObstacleSet>> obstacle_sets_;
  std::map<std::string, std::string>
      environment_problems_;  ///< per robot; guarded by environment_mutex_

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_ready_;
  std::deque<Job> queue_;
  /// queue_.size(), for poll_queue() to read without the lock.
  std::atomic<std::size_t> queued_{0};
  unsigned polling_ = 0;  ///< workers in poll_queue(): jobs they take need no wake-up
  unsigned busy_ = 0;

  std::thread watcher_;
  std::vector<std::thread> workers_;
};

}  // namespace fivebar::plannerd
