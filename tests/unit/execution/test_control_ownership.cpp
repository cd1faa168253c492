// Control ownership of one robot (issue 19): who may command it, and when control ends.
#include <gtest/gtest.h>

#include "fivebar/execution/control_ownership.hpp"

namespace {

using namespace fivebar::execution;

const WallClock::time_point kMorning =
    WallClock::from_time_t(1'797'700'000);  // 2026-12-19 17:06:40 UTC

CommandKey key(std::string_view client, std::uint64_t id) {
  return CommandKey::make(client, id);
}

TEST(ControlOwnership, AFreeRobotTakesCommandsFromAnyClient) {
  const ControlOwnership control("dextar");
  EXPECT_TRUE(control.may_command("alice").ok());
  EXPECT_TRUE(control.may_command("bob").ok());
  EXPECT_FALSE(control.holder().held());
  EXPECT_EQ(control.holder().since_seconds(), 0.0);
  EXPECT_EQ(control.changes(), 0u);
  EXPECT_NO_THROW(control.validate());
}

TEST(ControlOwnership, ATakenRobotRefusesAnotherClientNamingTheHolderItsHostAndSince) {
  ControlOwnership control("dextar");
  ASSERT_TRUE(control.take(key("alice", 1), "pc1", kMorning).ok());
  EXPECT_TRUE(control.may_command("alice").ok());
  const ControlDecision bob = control.may_command("bob");
  EXPECT_FALSE(bob.ok());
  EXPECT_EQ(
      bob.refusal,
      "dextar is controlled by alice on pc1 since 2026-12-19 17:06:40 UTC, not by bob: its holder "
      "releases it (fivebar control release), or loses it once its client ends");
  EXPECT_FALSE(control.take(key("bob", 2), "pc2", kMorning).ok());
  EXPECT_FALSE(control.release("bob").ok());
  EXPECT_EQ(control.holder().client_id, "alice");
  EXPECT_EQ(control.holder().host, "pc1");
  EXPECT_EQ(control.holder().since_seconds(), 1'797'700'000.0);
  EXPECT_EQ(control.changes(), 1u);
  EXPECT_EQ(control.last_change(), "taken by alice on pc1");
  EXPECT_NO_THROW(control.validate());
}

TEST(ControlOwnership, TheHolderReleasesAndTakingAgainKeepsSinceAndMovesTheLease) {
  ControlOwnership control("dextar");
  ASSERT_TRUE(control.take(key("alice", 1), "pc1", kMorning).ok());
  ASSERT_TRUE(control.take(key("alice", 7), "pc1", kMorning + std::chrono::hours(1)).ok());
  EXPECT_EQ(control.holder().lease, key("alice", 7));
  EXPECT_EQ(control.holder().since, kMorning);
  EXPECT_EQ(control.changes(), 1u);  // the same holder: no change
  ASSERT_TRUE(control.release("alice").ok());
  EXPECT_FALSE(control.holder().held());
  EXPECT_EQ(control.last_change(), "released by alice");
  EXPECT_TRUE(control.release("bob").ok());  // nothing to release
  EXPECT_EQ(control.changes(), 2u);
}

TEST(ControlOwnership, AnExecuteOnAFreeRobotHoldsItForItsRunOnly) {
  ControlOwnership control("dextar");
  control.executing(key("alice", 3), "pc1", false, kMorning);
  EXPECT_TRUE(control.holder().for_run);
  EXPECT_EQ(control.last_change(), "taken by alice on pc1 for the run of command 3");
  EXPECT_NE(control.may_command("bob").refusal.find("since 2026-12-19 17:06:40 UTC (for its run)"),
            std::string::npos);
  control.run_over(key("bob", 3));  // another's: nothing changes
  EXPECT_TRUE(control.holder().held());
  control.run_over(key("alice", 3));
  EXPECT_FALSE(control.holder().held());
  EXPECT_EQ(control.last_change(), "released: the run of command 3 of alice is over");
}

TEST(ControlOwnership, APreemptingExecuteOfTheHolderKeepsControlUntilItsOwnRunIsOver) {
  ControlOwnership control("dextar");
  control.executing(key("alice", 3), "pc1", false, kMorning);
  control.executing(key("alice", 4), "pc1", false, kMorning);  // preempts 3
  control.run_over(key("alice", 3));
  EXPECT_TRUE(control.holder().held());
  EXPECT_EQ(control.holder().lease, key("alice", 4));
  control.run_over(key("alice", 4));
  EXPECT_FALSE(control.holder().held());
  EXPECT_NO_THROW(control.validate());
}

TEST(ControlOwnership, AnExplicitTakeOutlivesTheRunsOfItsHolder) {
  ControlOwnership control("dextar");
  ASSERT_TRUE(control.take(key("alice", 1), "pc1", kMorning).ok());
  control.executing(key("alice", 2), "pc1", false, kMorning);
  control.run_over(key("alice", 2));
  EXPECT_TRUE(control.holder().held());
  EXPECT_FALSE(control.holder().for_run);
  EXPECT_EQ(control.holder().lease, key("alice", 1));
  // A control held for a run becomes one held until released by a take or keep_control.
  ControlOwnership kept("dextar");
  kept.executing(key("bob", 5), "pc2", false, kMorning);
  kept.executing(key("bob", 6), "pc2", true, kMorning);
  EXPECT_FALSE(kept.holder().for_run);
  EXPECT_TRUE(kept.holder().runs.empty());
  kept.run_over(key("bob", 5));
  EXPECT_TRUE(kept.holder().held());
  EXPECT_EQ(kept.changes(), 2u);
}

TEST(ControlOwnership, AnotherClientsExecuteChangesNothing) {
  ControlOwnership control("dextar");
  ASSERT_TRUE(control.take(key("alice", 1), "pc1", kMorning).ok());
  control.executing(key("bob", 2), "pc2", true, kMorning);
  EXPECT_EQ(control.holder().client_id, "alice");
  EXPECT_EQ(control.changes(), 1u);
}

TEST(ControlOwnership, ALostLeaseFreesTheRobot) {
  ControlOwnership control("dextar");
  control.lease_lost();  // free: nothing to say
  EXPECT_EQ(control.changes(), 0u);
  ASSERT_TRUE(control.take(key("alice", 1), "pc1", kMorning).ok());
  control.lease_lost();
  EXPECT_FALSE(control.holder().held());
  EXPECT_EQ(control.last_change(), "alice lost (liveliness): control released");
  EXPECT_TRUE(control.take(key("bob", 2), "", kMorning).ok());
  EXPECT_EQ(control.last_change(), "taken by bob");
}

TEST(ControlOwnership, RunsAreBoundedAndALongHostIsCutToTheWireBound) {
  ControlOwnership control("dextar");
  for (std::uint64_t id = 1; id <= 3 * ControlOwnership::kMaxRuns; ++id) {
    control.executing(key("alice", id), std::string(100, 'h'), false, kMorning);
  }
  EXPECT_EQ(control.holder().runs.size(), ControlOwnership::kMaxRuns);
  EXPECT_EQ(control.holder().host.size(), 64u);
  EXPECT_NO_THROW(control.validate());
}

TEST(ControlOwnership, UtcTextIsTheWallClockInUtc) {
  EXPECT_EQ(utc_text(WallClock::from_time_t(0)), "1970-01-01 00:00:00 UTC");
}

}  // namespace
