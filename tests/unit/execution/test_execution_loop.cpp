// The loop on its own thread, driven from this one through the queues only: commands, prepared
// trajectories, acks and one report per cycle; and the loop thread never allocates once running
// (a replaced operator new counts the allocations made on it).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "../control/control_support.hpp"
#include "allocation_counter.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/execution/execution_loop.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace {

using namespace fivebar::execution;
using fivebar::control::SupervisorState;

/// A loop on a thread of its own (plain scheduling, memory not locked: a test), stopped and joined
/// on destruction; this thread plays the service's threads.
struct Running {
  fivebar::model::RobotModel robot = fivebar::model::dextar();
  fivebar::drives::SimulatedDrive drive{robot, {}, default_home(robot)};
  Executor executor{robot, ExecutorOptions{}, drive};
  ExecutionLoop loop{executor, [] {
                       LoopOptions options;
                       options.realtime = {0, false};
                       options.shutdown_stop_time = 30.0;  // at rest however slowly the test runs
                       return options;
                     }()};
  std::thread thread{[this] {
    loop.run([](const RealtimeReport&) { fivebar::test::count_allocations_of_this_thread(); });
  }};
  CycleReport report;
  std::uint64_t reports = 0;
  std::uint64_t gaps = 0;
  std::vector<Ack> acks;

  ~Running() { stop(); }
  void stop() {
    loop.request_stop();
    if (thread.joinable()) thread.join();
    drain();
  }
  void drain() {
    loop.feed_watchdog();
    CycleReport next;
    while (loop.take_report(next)) {
      if (reports > 0 && next.sequence != report.sequence + 1) ++gaps;
      report = next;
      ++reports;
    }
    Ack ack;
    while (loop.take_ack(ack)) acks.push_back(ack);
  }
  /// Drains every millisecond until pred() holds, at most `seconds` of wall time.
  template <class Pred>
  bool wait(Pred pred, double seconds = 10.0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      drain();
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  Trajectory move(const Joints& from, const Joints& to) const {
    return straight(from, to, 150.0, executor.supervisor().controller().model());
  }
  /// Prepares `t` (against `current`, default where the robot is) into a slot and hands it to
  /// the loop.
  void execute(const Trajectory& t, std::uint64_t id,
               std::optional<Joints> current = std::nullopt) {
    const auto slot = loop.acquire_slot();
    ASSERT_TRUE(slot.has_value());
    ASSERT_TRUE(executor.prepare(t, current.value_or(report.step.q), false, loop.slot(*slot)).ok());
    ASSERT_TRUE(loop.submit_execute(
        {CommandKind::Execute, CommandKey::make("test", id), false, false, *slot}));
  }
};

TEST(ExecutionLoop, RunsWhatOtherThreadsSendAndReportsEveryCycle) {
  Running r;
  ASSERT_TRUE(r.wait([&] { return r.reports > 0; }));
  const Joints away = r.report.step.q + Joints(0.2, 0.2);
  r.execute(r.move(r.report.step.q, away), 1);
  ASSERT_TRUE(r.wait([&] { return !r.acks.empty(); }));
  EXPECT_TRUE(r.acks.front().accepted);
  ASSERT_TRUE(r.wait([&] { return r.report.last.key.id == 1; }));
  EXPECT_EQ(r.report.last.outcome, Outcome::Succeeded);
  EXPECT_EQ(r.report.step.state, SupervisorState::Holding);
  // An internal stop is flagged so; a command from the command thread is answered.
  EXPECT_TRUE(
      r.loop.submit_execute({CommandKind::Stop, CommandKey::make("svc", 2), true, true, -1}));
  EXPECT_TRUE(r.loop.submit_command({CommandKind::Reset, CommandKey::make("test", 3)}));
  ASSERT_TRUE(r.wait([&] { return r.acks.size() == 3; }));
  const auto ack_of = [&](std::uint64_t id) {
    return *std::find_if(r.acks.begin(), r.acks.end(),
                         [&](const Ack& a) { return a.key.id == id; });
  };
  EXPECT_TRUE(ack_of(2).internal);
  EXPECT_FALSE(ack_of(2).accepted);  // nothing was executing
  EXPECT_FALSE(ack_of(3).internal);
  EXPECT_TRUE(ack_of(3).accepted);
  ASSERT_TRUE(r.wait([&] { return r.report.step.state == SupervisorState::Idle; }));
  r.stop();
  EXPECT_EQ(r.gaps, 0u);
  EXPECT_EQ(r.loop.dropped(), 0u);
  EXPECT_EQ(r.report.step.state, SupervisorState::Estop);  // drives off for good
  EXPECT_EQ(r.loop.timing().cycles, r.reports);
  EXPECT_GT(r.loop.timing().lateness_p99, 0.0);
  // Every slot came back: all four can be taken again.
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.loop.acquire_slot().has_value()) << i;
  EXPECT_FALSE(r.loop.acquire_slot().has_value());
}

TEST(ExecutionLoop, StopBringsARunningExecutionToRestBeforeTheDrivesGoOff) {
  Running r;
  ASSERT_TRUE(r.wait([&] { return r.reports > 0; }));
  r.execute(r.move(r.report.step.q, r.report.step.q + Joints(0.5, 0.5)), 1);
  ASSERT_TRUE(r.wait([&] { return r.report.active && r.report.current.progress > 0.2; }));
  r.stop();
  EXPECT_EQ(r.report.last.outcome, Outcome::Aborted);
  EXPECT_EQ(r.report.last.verdict.cause, Cause::Shutdown);
  EXPECT_LT(r.drive.plant().velocity().cwiseAbs().maxCoeff(),
            r.executor.supervisor().config().rest_velocity);
  EXPECT_FALSE(r.drive.plant().enabled());
}

TEST(ExecutionLoop, TheLoopThreadDoesNotAllocate) {
  Running r;
  ASSERT_TRUE(r.wait([&] { return r.reports > 0; }));
  const Joints home = r.report.step.q;
  const Joints away = home + Joints(0.3, 0.3);
  Trajectory t = r.move(home, away);
  append(t, r.move(away, home));
  r.execute(t, 1);  // runs to its end, then holds
  ASSERT_TRUE(r.wait([&] { return r.report.last.key.id == 1; }));
  const Trajectory out = r.move(home, away);
  r.execute(r.move(away, home), 2, away);  // refused by the loop: it does not start at the robot
  r.execute(out, 3);
  ASSERT_TRUE(r.wait([&] { return r.report.active && r.report.current.key.id == 3; }));
  for (const CommandKind kind :
       {CommandKind::Stop, CommandKind::Estop, CommandKind::Reset, CommandKind::Hold}) {
    EXPECT_TRUE(r.loop.submit_command({kind, CommandKey::make("test", 10)}));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    r.drain();
  }
  r.stop();
  EXPECT_EQ(r.acks.size(), 7u);
  EXPECT_EQ(fivebar::test::counted_allocations(), 0);
}

TEST(LoopOptions, RefuseBadSizes) {
  for (const auto& change : std::vector<std::function<void(LoopOptions&)>>{
           [](LoopOptions& o) { o.command_capacity = 3; },
           [](LoopOptions& o) { o.report_capacity = 0; },
           [](LoopOptions& o) { o.trajectory_slots = 0; },
           [](LoopOptions& o) { o.realtime.priority = 120; },
           [](LoopOptions& o) { o.shutdown_stop_time = -1.0; }}) {
    LoopOptions options;
    change(options);
    EXPECT_THROW(options.validate(), std::invalid_argument);
  }
}

}  // namespace
