#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/logger.h>

#include "bridge/panel_actions.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/foxglove/server.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::bridge {

struct BridgeOptions {
  std::string bind = "127.0.0.1";  ///< address the WebSocket server listens on
  int port = 8765;                 ///< TCP port, 0: any free one (logged)
  double client_queue_kb = 4096;   ///< per client: bytes waiting to be sent [KiB], then drops
  /// Robots drawn in fivebar/bridge/robot_2d (built-in names or YAML files); a joint state is drawn
  /// with the robot whose name is its robot_id.
  std::vector<std::string> robots = {"dextar", "rp5ah"};
  /// The control panel's files, served over HTTP on the same port (empty: no page).
  std::string web_dir;
  /// No actions: the services (plan, execute, stop...) are not offered, the page shows none.
  bool read_only = false;
  /// Throws dds::UsageError for a port outside [0, 65535], a queue outside [1 KiB, 1 GiB], an empty
  /// bind address, no robot or a web directory without an index.html.
  void validate() const;
};

/// The channels derived by the bridge (JSON, with a JSON schema each); see services/README.md.
namespace derived {
inline constexpr const char* kRobot2d = "fivebar/bridge/robot_2d";
inline constexpr const char* kTrackingError = "fivebar/bridge/tracking_error";
inline constexpr const char* kServiceHealth = "fivebar/bridge/service_health";
inline constexpr const char* kStatus = "fivebar/bridge/status";
inline constexpr const char* kExecution = "fivebar/bridge/execution";
inline constexpr const char* kEnvironment = "fivebar/bridge/environment";
inline constexpr const char* kJointMap = "fivebar/bridge/joint_map";
}  // namespace derived

/// fivebar-bridge: every topic of the contract as a Foxglove channel (the CDR bytes off the wire,
/// stamped with the DDS source timestamp), and the derived JSON channels; the control panel's
/// page over HTTP and its actions as services (unless read-only).
class BridgeService {
 public:
  /// Throws dds::UsageError for bad options or robots, foxglove::ListenError when the port cannot
  /// be listened on.
  BridgeService(const dds::Participant& participant, BridgeOptions options,
                std::shared_ptr<spdlog::logger> logger);
  ~BridgeService();
  BridgeService(const BridgeService&) = delete;
  BridgeService& operator=(const BridgeService&) = delete;

  /// Forwards what arrives for at most max_wait, then the once-a-second channels when due.
  void serve(std::chrono::milliseconds max_wait);
  /// Closes the clients' connections.
  void stop();
  /// The port listened on.
  std::uint16_t port() const noexcept { return server_->port(); }
  /// "N clients, M messages dropped" for the heartbeat.
  std::string summary() const;

 private:
  struct Stream {
    const dds::TopicEntry* entry;
    std::uint32_t channel_id;
    dds::UntypedTopic topic;
    dds::SerializedReader reader;
  };
  struct Health {
    fivebar_ServiceStatus status{};
    std::chrono::steady_clock::time_point received;
  };

  std::vector<foxglove::Channel> channels() const;
  void drain(Stream& stream);
  void derive_from_joint_state(dds::SerializedView bytes, std::uint64_t timestamp_ns);
  void keep_health(dds::SerializedView bytes);
  void derive_from_execution_status(dds::SerializedView bytes, std::uint64_t timestamp_ns);
  void keep_obstacles(dds::SerializedView bytes);
  void keep_joint_map(dds::SerializedView bytes);
  void publish_json(std::uint32_t channel_id, std::uint64_t timestamp_ns, const std::string& text);
  void publish_periodic();

  BridgeOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  Robots robots_;
  std::vector<std::unique_ptr<Stream>> streams_;
  dds::WaitSet waitset_;
  std::unique_ptr<foxglove::Server> server_;
  std::unique_ptr<PanelActions> actions_;  ///< null when read-only
  dds::Sample<fivebar_JointState> joint_state_;
  dds::Sample<fivebar_ServiceStatus> service_status_;
  dds::Sample<fivebar_ExecutionStatus> execution_status_;
  dds::Sample<fivebar_ObstacleSet> obstacle_set_;
  dds::Sample<fivebar_JointSpaceMap> joint_space_map_;
  std::map<std::string, std::string> obstacles_;   ///< robot_id -> its environment JSON
  std::map<std::string, std::string> joint_maps_;  ///< robot_id -> its joint map JSON
  unsigned periodic_count_ = 0;                    ///< once-a-second rounds so far
  std::map<std::pair<std::string, std::string>, Health> health_;  ///< by (service, instance)
  std::map<std::uint64_t, std::uint64_t> reported_drops_;         ///< client id -> drops logged
  std::chrono::steady_clock::time_point next_periodic_{};
};

}  // namespace fivebar::bridge
