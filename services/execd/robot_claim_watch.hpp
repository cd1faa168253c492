#pragma once

#include <chrono>
#include <vector>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/execution/robot_claim.hpp"

namespace fivebar::execd {

/// The other executors of the domain as their heartbeats show them, judged by
/// execution::claim_robot for this executor (`self`, whose own heartbeat says STARTING until its
/// claim is settled). Executors that are stopping are leaving their robot and do not count.
class RobotClaimWatch {
 public:
  RobotClaimWatch(const dds::Participant& participant, execution::ExecutorSeen self);

  /// The claim at start: waits until `window` has passed since construction (time for the
  /// executors already on the domain to be discovered); then, while there is one to yield to,
  /// up to kAliveProof more for a newer heartbeat of it (refused) or its end (settled again).
  execution::RobotClaim settle(std::chrono::duration<double> window);
  /// Three heartbeat periods (0.5 s) of a live executor, beyond its liveliness lease (1 s).
  static constexpr std::chrono::milliseconds kAliveProof{1500};
  /// The claim now, this executor serving: another serving the same robot is a network split
  /// healed (both started while they could not see each other).
  execution::RobotClaim check();

 private:
  std::vector<execution::ExecutorSeen> executors();

  execution::ExecutorSeen self_;
  std::chrono::steady_clock::time_point since_;
  contract::ServiceMonitor monitor_;
};

}  // namespace fivebar::execd
