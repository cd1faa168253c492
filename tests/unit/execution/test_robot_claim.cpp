// One executor per robot on a domain (issue 20): whom a starting or serving fivebar-execd yields
// to.
#include <gtest/gtest.h>

#include "fivebar/execution/robot_claim.hpp"

namespace {

using namespace fivebar::execution;

ExecutorSeen executor(const std::string& instance_id, const std::string& robot_id, bool starting) {
  return {instance_id, "lab", 100, robot_id, starting};
}

TEST(RobotClaim, AStartingExecutorAloneOrBesideOtherRobotsMayServe) {
  const ExecutorSeen self = executor("pc3-execd", "dextar", true);
  EXPECT_TRUE(claim_robot(self, {}).ok());
  EXPECT_TRUE(claim_robot(self, {self, executor("pc2-execd", "rp5ah", false)}).ok());
}

TEST(RobotClaim, AStartingExecutorRefusesARobotServedByAnotherNamingIt) {
  const ExecutorSeen self = executor("pc3-execd", "dextar", true);
  const RobotClaim claim = claim_robot(self, {self, executor("pc2-execd", "dextar", false)});
  ASSERT_FALSE(claim.ok());
  EXPECT_EQ(claim.holder->instance_id, "pc2-execd");
  EXPECT_EQ(claim.message,
            "robot dextar is already served by fivebar-execd instance pc2-execd (host lab, pid "
            "100): refusing to be a second executor of one robot; stop that one, or give this "
            "one another --robot");
}

TEST(RobotClaim, OfTwoStartingAtOnceTheSmallerInstanceGoesOnAndTheOtherRefuses) {
  const ExecutorSeen first = executor("pc2-execd", "dextar", true);
  const ExecutorSeen second = executor("pc3-execd", "dextar", true);
  EXPECT_TRUE(claim_robot(first, {first, second}).ok());
  const RobotClaim refused = claim_robot(second, {first, second});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message.find("is being claimed by fivebar-execd instance pc2-execd"),
            std::string::npos)
      << refused.message;
}

TEST(RobotClaim, TheSameInstanceIdOnAnotherPidIsAnotherExecutor) {
  const ExecutorSeen self = executor("execd", "dextar", true);
  ExecutorSeen twin = self;
  twin.pid = 101;
  twin.starting = false;
  EXPECT_FALSE(claim_robot(self, {self, twin}).ok());
}

TEST(RobotClaim, AServingExecutorIgnoresOneStartingAndIsToldOfAnotherServing) {
  const ExecutorSeen self = executor("pc3-execd", "dextar", false);
  EXPECT_TRUE(claim_robot(self, {self, executor("pc1-execd", "dextar", true)}).ok());
  const RobotClaim shared = claim_robot(self, {self, executor("pc2-execd", "dextar", false)});
  ASSERT_FALSE(shared.ok());
  EXPECT_NE(shared.message.find("is also served by fivebar-execd instance pc2-execd"),
            std::string::npos)
      << shared.message;
}

TEST(RobotClaim, ARivalIsProvenAliveOnlyByALaterHeartbeatOfTheSameProcess) {
  ExecutorSeen first = executor("pc2-execd", "dextar", false);
  first.heartbeats = 7;
  ExecutorSeen later = first;
  EXPECT_FALSE(proven_alive(first, later));  // a killed one's last heartbeat, seen again
  later.heartbeats = 8;
  EXPECT_TRUE(proven_alive(first, later));
  later.pid = 101;  // a restart under the same instance id is another process
  EXPECT_FALSE(proven_alive(first, later));
}

}  // namespace
