#pragma once

// One executor per robot on a domain (issue 20, idl/README.md "One executor per robot"): the rule
// fivebar-execd applies at start to the other executors it sees in the heartbeats
// (fivebar/service_status), without DDS. An executor serving the robot (any state past
// STARTING) keeps it; of two starting at once, the one with the smaller (instance_id, host, pid)
// goes on and the other refuses.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fivebar::execution {

/// An executor as its heartbeat shows it.
struct ExecutorSeen {
  std::string instance_id;
  std::string host;
  std::uint32_t pid = 0;
  std::string robot_id;
  bool starting = false;         ///< still in its own claim window (SERVICE_STARTING)
  std::uint64_t heartbeats = 0;  ///< its heartbeat count when seen

  bool same_process(const ExecutorSeen& other) const noexcept {
    return instance_id == other.instance_id && host == other.host && pid == other.pid;
  }
};

/// May this executor serve its robot: yes, or no with the executor it yields to and why.
struct RobotClaim {
  std::optional<ExecutorSeen> holder;  ///< set: the robot is another executor's
  std::string message;                 ///< why not, naming the holder; empty when ok

  bool ok() const noexcept { return !holder.has_value(); }
};

/// True when `now` is a later heartbeat of the executor seen as `before`.
inline bool proven_alive(const ExecutorSeen& before, const ExecutorSeen& now) noexcept {
  return now.same_process(before) && now.heartbeats > before.heartbeats;
}

/// The rule above, for `self` (its robot_id the robot it would serve) among `seen` (self may be
/// in it; executors of other robots are ignored).
RobotClaim claim_robot(const ExecutorSeen& self, const std::vector<ExecutorSeen>& seen);

}  // namespace fivebar::execution
