#pragma once

// Service heartbeat on fivebar/service_status (durable, 1 s liveliness lease) and the monitor
// clients use to list the live services.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/topic.hpp"

namespace fivebar::contract {

/// Who a service is, as its heartbeat says.
struct ServiceIdentity {
  std::string service_name;  ///< e.g. fivebar-plannerd
  std::string instance_id;   ///< empty: host-pid
  std::string version;
  std::string git_commit;
  std::string robot_id;  ///< robot served, empty when all or none
  /// Throws dds::UsageError for an empty name or a field over its bound in status.idl.
  void validate() const;
};

/// The host name in a heartbeat ("host" when it has none).
std::string host_name();
/// "host-pid", at most 64 characters.
std::string default_instance_id();

/// Publishes the service's status now and every period from a thread of its own; on destruction
/// publishes SERVICE_STOPPING and disposes the instance, so monitors drop it at once. A killed
/// service is noticed through the writer's liveliness lease instead (kLivelinessLease).
class Heartbeat {
 public:
  Heartbeat(const dds::Participant& participant, ServiceIdentity identity,
            std::chrono::milliseconds period = std::chrono::milliseconds(500));
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;
  ~Heartbeat();

  /// New state (and message for DEGRADED/FAULT), published now; messages beyond 255 characters are
  /// cut.
  void set_state(fivebar_ServiceState state, std::string_view message = {});
  /// Load in [0, 1] and queue depth, published with the next heartbeat.
  void set_load(double load, std::uint32_t queue_depth);
  /// Heartbeats published so far.
  std::uint64_t count() const;
  const std::string& instance_id() const noexcept { return identity_.instance_id; }

 private:
  void run();
  void publish_locked();

  ServiceIdentity identity_;
  std::chrono::milliseconds period_;
  std::chrono::steady_clock::time_point started_;
  dds::Topic<fivebar_ServiceStatus> topic_;
  dds::Writer<fivebar_ServiceStatus> writer_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  fivebar_ServiceStatus status_{};
  bool stop_ = false;
  std::thread thread_;
};

/// Latest status of one live service instance.
struct ServiceView {
  std::string service_name;
  std::string instance_id;
  fivebar_ServiceState state = fivebar_SERVICE_STARTING;
  std::string version;
  std::string git_commit;
  std::string host;
  double load = 0.0;
  std::uint64_t heartbeat_count = 0;
  std::string message;   ///< what is wrong when DEGRADED or FAULT
  std::string robot_id;  ///< robot served, empty when all or none
  std::uint32_t pid = 0;
};

/// Lists the services alive now: their heartbeat instance is alive (not disposed, lease holding).
class ServiceMonitor {
 public:
  explicit ServiceMonitor(const dds::Participant& participant);
  std::vector<ServiceView> alive();
  /// True when service_name has a live instance now.
  bool has(std::string_view service_name);
  /// Waits until service_name has a live instance; false on timeout.
  bool wait_for(std::string_view service_name, dds_duration_t timeout);
  /// Waits until no live instance of service_name is left; false on timeout.
  bool wait_gone(std::string_view service_name, dds_duration_t timeout);
  /// Waits until each of service_names has a live instance in state READY; false on timeout.
  bool wait_ready(std::span<const std::string_view> service_names, dds_duration_t timeout);

 private:
  dds::Topic<fivebar_ServiceStatus> topic_;
  dds::Reader<fivebar_ServiceStatus> reader_;
  dds::SampleBuffer<fivebar_ServiceStatus> buffer_{256};
};

}  // namespace fivebar::contract
