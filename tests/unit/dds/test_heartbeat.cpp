#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "dds_test_support.hpp"
#include "fivebar/contract/heartbeat.hpp"

namespace fivebar::dds {
namespace {

constexpr dds_duration_t kWait = DDS_SECS(5);

contract::ServiceIdentity planner() {
  return {"fivebar-plannerd", "", "0.1.0", "abc123", ""};
}

TEST(DdsHeartbeat, MonitorSeesTheServiceItsStateAndItsCleanStop) {
  Participant client_side(test::domain(30));
  contract::ServiceMonitor monitor(client_side);
  std::optional<Participant> service_side;
  service_side.emplace(test::domain(30));
  std::optional<contract::Heartbeat> heartbeat;
  heartbeat.emplace(*service_side, planner(), std::chrono::milliseconds(50));
  ASSERT_TRUE(monitor.wait_for("fivebar-plannerd", kWait));
  heartbeat->set_state(fivebar_SERVICE_READY);
  heartbeat->set_load(0.25, 3);
  ASSERT_TRUE(detail::wait_until(
      [&] {
        const auto views = monitor.alive();
        return views.size() == 1 && views[0].state == fivebar_SERVICE_READY &&
               views[0].load == 0.25;
      },
      kWait));
  const auto views = monitor.alive();
  EXPECT_EQ(views[0].version, "0.1.0");
  EXPECT_EQ(views[0].git_commit, "abc123");
  EXPECT_EQ(views[0].instance_id, heartbeat->instance_id());
  EXPECT_GE(views[0].heartbeat_count, 2u);
  heartbeat.reset();  // clean stop: disposed
  EXPECT_TRUE(monitor.wait_gone("fivebar-plannerd", kWait));
}

TEST(DdsHeartbeat, LateMonitorGetsTheStatusAtOnceAndLosesItWithTheParticipant) {
  std::optional<Participant> service_side;
  service_side.emplace(test::domain(31));
  // Long period: the late monitor must get the status from durability, not from a new heartbeat.
  contract::Heartbeat heartbeat(*service_side, planner(), std::chrono::seconds(60));
  Participant client_side(test::domain(31));
  contract::ServiceMonitor monitor(client_side);
  ASSERT_TRUE(monitor.wait_for("fivebar-plannerd", kWait));
  EXPECT_EQ(heartbeat.count(), 1u);
  // The participant goes without the heartbeat's clean stop (as when the process dies).
  service_side->reset();
  EXPECT_TRUE(monitor.wait_gone("fivebar-plannerd", kWait));
}

TEST(DdsHeartbeat, KilledServiceIsNoticedThroughItsLivelinessLease) {
  // The service runs in a child forked before this process touches DDS; SIGKILL gives it no
  // chance to say goodbye, so only the 1 s lease can tell the monitor.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Participant participant(test::domain(33));
    contract::Heartbeat heartbeat(participant, planner(), std::chrono::seconds(60));
    for (int i = 0; i < 300; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    _exit(0);  // not reached in a passing run: killed first
  }
  Participant client_side(test::domain(33));
  contract::ServiceMonitor monitor(client_side);
  const bool seen = monitor.wait_for("fivebar-plannerd", DDS_SECS(20));
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  ASSERT_TRUE(seen);
  const auto killed_at = std::chrono::steady_clock::now();
  EXPECT_TRUE(monitor.wait_gone("fivebar-plannerd", DDS_SECS(5)));  // generous; the lease is 1 s
  std::cout << "lease expiry noticed after "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count()
            << " s\n";
}

TEST(DdsHeartbeat, BadIdentityIsRejected) {
  Participant participant(test::domain(32));
  EXPECT_THROW(contract::Heartbeat(participant, {"", "", "", "", ""}), UsageError);
  EXPECT_THROW(contract::Heartbeat(participant, {"x", "", std::string(33, 'v'), "", ""}),
               UsageError);
  EXPECT_THROW(contract::Heartbeat(participant, planner(), std::chrono::milliseconds(0)),
               UsageError);
  EXPECT_EQ(participant.child_count(), 0u);
}

}  // namespace
}  // namespace fivebar::dds
