#include "fivebar/execution/robot_claim.hpp"

#include <tuple>

namespace fivebar::execution {
namespace {

/// The order that settles two executors starting at once: the smaller goes on.
auto rank(const ExecutorSeen& executor) {
  return std::tie(executor.instance_id, executor.host, executor.pid);
}

bool yields_to(const ExecutorSeen& self, const ExecutorSeen& other) {
  if (other.robot_id != self.robot_id || other.same_process(self)) return false;
  return !other.starting || (self.starting && rank(other) < rank(self));
}

}  // namespace

RobotClaim claim_robot(const ExecutorSeen& self, const std::vector<ExecutorSeen>& seen) {
  for (const ExecutorSeen& other : seen) {
    if (!yields_to(self, other)) continue;
    const std::string holder = "fivebar-execd instance " + other.instance_id + " (host " +
                               other.host + ", pid " + std::to_string(other.pid) + ")";
    if (!self.starting) {
      return {other, "robot " + self.robot_id + " is also served by " + holder +
                         ": two executors of one robot (a network split healed?); stop one"};
    }
    return {other, "robot " + self.robot_id + " is " +
                       (other.starting ? "being claimed" : "already served") + " by " + holder +
                       ": refusing to be a second executor of one robot; stop that one, or give "
                       "this one another --robot"};
  }
  return {};
}

}  // namespace fivebar::execution
