#include "execd/robot_claim_watch.hpp"

#include <algorithm>
#include <thread>
#include <utility>

namespace fivebar::execd {

RobotClaimWatch::RobotClaimWatch(const dds::Participant& participant, execution::ExecutorSeen self)
    : self_(std::move(self)), since_(std::chrono::steady_clock::now()), monitor_(participant) {}

std::vector<execution::ExecutorSeen> RobotClaimWatch::executors() {
  std::vector<execution::ExecutorSeen> seen;
  for (const contract::ServiceView& view : monitor_.alive()) {
    if (view.service_name != "fivebar-execd" || view.state == fivebar_SERVICE_STOPPING) continue;
    seen.push_back({view.instance_id, view.host, view.pid, view.robot_id,
                    view.state == fivebar_SERVICE_STARTING, view.heartbeat_count});
  }
  return seen;
}

execution::RobotClaim RobotClaimWatch::settle(std::chrono::duration<double> window) {
  std::this_thread::sleep_until(
      since_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(window));
  execution::RobotClaim claim = execution::claim_robot(self_, executors());
  auto proof_end = std::chrono::steady_clock::now() + kAliveProof;
  while (!claim.ok() && std::chrono::steady_clock::now() < proof_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto seen = executors();
    const bool alive = std::any_of(seen.begin(), seen.end(), [&](const auto& executor) {
      return execution::proven_alive(*claim.holder, executor);
    });
    if (alive) break;
    execution::RobotClaim now = execution::claim_robot(self_, seen);
    if (now.ok() || !now.holder->same_process(*claim.holder)) {
      proof_end = std::chrono::steady_clock::now() + kAliveProof;  // another rival: prove it
      claim = std::move(now);
    }
  }
  self_.starting = false;
  return claim;
}

execution::RobotClaim RobotClaimWatch::check() {
  return execution::claim_robot(self_, executors());
}

}  // namespace fivebar::execd
