// The executor without threads: which command runs, how it ends, what each refusal says, and
// that the drives are off whenever the supervisor says so. Deterministic: one cycle per period.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../control/control_support.hpp"
#include "fivebar/drives/playback_drive.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/execution/executor.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace {

using namespace fivebar::execution;
using fivebar::control::SupervisorState;
using fivebar::drives::PlaybackDrive;
using fivebar::drives::RecordedRun;
using fivebar::drives::SimulatedDrive;
using fivebar::sim::PlantOptions;

const Joints kAway = kHome + Joints(0.5, 0.5);

struct Rig {
  fivebar::model::RobotModel robot = fivebar::model::dextar();
  ExecutorOptions options;
  std::unique_ptr<SimulatedDrive> simulated;
  std::unique_ptr<PlaybackDrive> playback;
  std::unique_ptr<Executor> executor;
  CycleReport report;
  bool feed = true;  ///< feed the watchdog every cycle, as the service's command thread does

  /// On the simulated plant, at home.
  explicit Rig(ExecutorOptions o = {}, const PlantOptions& plant = {})
      : options(o), simulated(std::make_unique<SimulatedDrive>(robot, plant, default_home(robot))) {
    start(*simulated);
  }
  /// On the playback of `run`, with the default plant's encoders.
  explicit Rig(const RecordedRun& run)
      : playback(
            std::make_unique<PlaybackDrive>(run, fivebar::drives::encoders_of(PlantOptions{}))) {
    start(*playback);
  }
  void start(fivebar::drives::Drive& drive) {
    executor = std::make_unique<Executor>(robot, options, drive);
    cycle();  // the position is known from here
  }
  const fivebar::sim::Plant& plant() const { return simulated->plant(); }
  void cycle(int n = 1) {
    for (int i = 0; i < n; ++i) {
      if (feed) executor->feed_watchdog(0.0);
      executor->cycle(report);
    }
  }
  /// Cycles (at least once) until pred(report) or max cycles; the cycles run.
  template <class Pred>
  int cycle_until(Pred pred, int max) {
    int n = 0;
    do {
      cycle();
      ++n;
    } while (!pred(report) && n < max);
    return n;
  }
  Trajectory move(const Joints& from, const Joints& to, double acceleration = 150.0) const {
    return straight(from, to, acceleration, executor->supervisor().controller().model());
  }
  /// Prepares from the robot's position and executes; the ack.
  Ack execute(const Trajectory& t, std::uint64_t id, bool loop = false) {
    PreparedTrajectory prepared;
    const auto check = executor->prepare(t, report.step.q, loop, prepared);
    EXPECT_TRUE(check.ok()) << check.message();
    return executor->apply({CommandKind::Execute, CommandKey::make("test", id), false, false, -1},
                           &prepared);
  }
  Ack command(CommandKind kind, std::uint64_t id) {
    return executor->apply({kind, CommandKey::make("test", id)}, nullptr);
  }
  /// Reset is accepted and the next cycle is Idle, drives off.
  void expect_reset_to_idle(std::uint64_t id) {
    EXPECT_TRUE(command(CommandKind::Reset, id).accepted);
    cycle();
    EXPECT_EQ(report.step.state, SupervisorState::Idle);
    EXPECT_FALSE(plant().enabled());
  }
};

TEST(Executor, StartsAtHomeIdleWithTheDrivesOff) {
  Rig rig;
  EXPECT_LT((rig.report.step.q - kHome).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Idle);
  EXPECT_FALSE(rig.plant().enabled());
  EXPECT_EQ(rig.report.sequence, 0u);
  rig.cycle();
  EXPECT_EQ(rig.report.sequence, 1u);
  EXPECT_NEAR(rig.report.time, rig.executor->period(), 1e-12);
  EXPECT_LT((default_home(rig.robot) - kHome).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Executor, RunsATrajectoryToItsEndAndReportsSuccess) {
  Rig rig;
  const Trajectory t = rig.move(kHome, kAway);
  const std::uint64_t changes = rig.report.changes;
  const Ack ack = rig.execute(t, 7);
  EXPECT_TRUE(ack.accepted);
  EXPECT_EQ(ack.key, CommandKey::make("test", 7));
  rig.cycle();
  EXPECT_TRUE(rig.report.active);
  EXPECT_EQ(rig.report.current.key.id, 7u);
  EXPECT_EQ(rig.report.current.duration, t.duration());
  EXPECT_GT(rig.report.changes, changes);
  const int cycles = rig.cycle_until([](const CycleReport& r) { return !r.active; }, 5000) + 1;
  EXPECT_NEAR(cycles * rig.executor->period(), t.duration(), 3e-3);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Holding);
  const ExecutionRecord& last = rig.report.last;
  EXPECT_EQ(last.key.id, 7u);
  EXPECT_EQ(last.outcome, Outcome::Succeeded);
  EXPECT_EQ(last.verdict.cause, Cause::Completed);
  EXPECT_EQ(last.progress, 1.0);
  EXPECT_NEAR(last.elapsed, t.duration(), 2e-3);
  EXPECT_GT(last.max_error.maxCoeff(), 0.0);
  EXPECT_LT(last.max_error.maxCoeff(), 0.01 * kDeg);
  EXPECT_LT((rig.plant().position() - kAway).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Executor, RefusesASecondExecutionWhileBusyNamingTheRunningOne) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(10);
  PreparedTrajectory other;
  ASSERT_TRUE(rig.executor->prepare(rig.move(kHome, kAway), kHome, false, other).ok());
  const Ack busy = rig.executor->apply(
      {CommandKind::Execute, CommandKey::make("other", 2), false, false, -1}, &other);
  EXPECT_FALSE(busy.accepted);
  EXPECT_EQ(busy.verdict.cause, Cause::Busy);
  EXPECT_EQ(busy.verdict.by.id, 1u);
  EXPECT_NE(busy.verdict.message().find("command 1 of test"), std::string::npos)
      << busy.verdict.message();
  EXPECT_FALSE(other.trajectory.points.empty());  // still the caller's
  EXPECT_TRUE(rig.report.active);
  const Ack no_trajectory =
      rig.executor->apply({CommandKind::Execute, CommandKey::make("x", 3)}, nullptr);
  EXPECT_EQ(no_trajectory.verdict.cause, Cause::InvalidCommand);
}

TEST(Executor, StopBringsItToRestAndTheEndSaysWhoStoppedIt) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(100);
  EXPECT_TRUE(rig.command(CommandKind::Stop, 2).accepted);
  rig.cycle_until([](const CycleReport& r) { return !r.active; }, 2000);
  EXPECT_EQ(rig.report.last.outcome, Outcome::Aborted);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Stopped);
  EXPECT_EQ(rig.report.last.verdict.by.id, 2u);
  EXPECT_LT(rig.report.last.progress, 1.0);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Holding);
  rig.cycle(300);
  EXPECT_LT(rig.plant().velocity().norm(), 0.02);
  // Nothing runs any more: stop is refused, hold accepted (already holding), reset to Idle.
  const Ack stop = rig.command(CommandKind::Stop, 3);
  EXPECT_FALSE(stop.accepted);
  EXPECT_EQ(stop.verdict.cause, Cause::NotExecuting);
  EXPECT_NE(stop.verdict.message().find("HOLDING"), std::string::npos);
  EXPECT_TRUE(rig.command(CommandKind::Hold, 4).accepted);
  rig.expect_reset_to_idle(5);
  EXPECT_TRUE(rig.command(CommandKind::Reset, 6).accepted);  // idempotent
}

TEST(Executor, PreemptingStopIsReportedAsAPreemption) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(50);
  EXPECT_TRUE(
      rig.executor->apply({CommandKind::Stop, CommandKey::make("next", 9), true, true}, nullptr)
          .internal);
  rig.cycle_until([](const CycleReport& r) { return !r.active; }, 2000);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Preempted);
  EXPECT_EQ(rig.report.last.verdict.message(), "preempted by command 9 of next");
  // From where it came to rest, the next one starts.
  EXPECT_TRUE(rig.execute(rig.move(rig.report.step.q, kHome), 9).accepted);
}

TEST(Executor, HoldFromIdleKeepsThePositionWithTheDrivesOn) {
  Rig rig;
  EXPECT_TRUE(rig.command(CommandKind::Hold, 1).accepted);
  rig.cycle(50);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Holding);
  EXPECT_TRUE(rig.plant().enabled());
  EXPECT_LT((rig.report.step.q - kHome).cwiseAbs().maxCoeff(), 1e-4);
  rig.expect_reset_to_idle(2);
}

TEST(Executor, EstopCutsTheDrivesAtOnceAndNeedsAReset) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(100);
  EXPECT_TRUE(rig.plant().enabled());
  EXPECT_TRUE(rig.command(CommandKind::Estop, 2).accepted);
  EXPECT_FALSE(rig.plant().enabled());
  rig.cycle();
  EXPECT_FALSE(rig.report.active);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Estop);
  EXPECT_EQ(rig.report.step.torque, Vec2::Zero());
  EXPECT_EQ(rig.plant().applied_torque(), Vec2::Zero());
  EXPECT_EQ(rig.report.last.outcome, Outcome::Aborted);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Estop);
  for (const CommandKind kind : {CommandKind::Hold, CommandKind::Execute}) {
    PreparedTrajectory prepared;
    ASSERT_TRUE(
        rig.executor
            ->prepare(rig.move(rig.report.step.q, kHome, 50.0), rig.report.step.q, false, prepared)
            .ok());
    const Ack refused = rig.executor->apply({kind, CommandKey::make("test", 3)}, &prepared);
    EXPECT_FALSE(refused.accepted);
    EXPECT_EQ(refused.verdict.cause, Cause::NeedsReset);
    EXPECT_EQ(refused.verdict.message(), "the executor is in ESTOP: send reset first");
  }
  rig.expect_reset_to_idle(4);
}

TEST(Executor, WeakDrivesFaultWithTheDrivesOffUntilReset) {
  PlantOptions plant;
  plant.torque_limit = 2.0;  // the drives saturate far below what the move needs
  Rig rig({}, plant);
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle_until([](const CycleReport& r) { return !r.active; }, 3000);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Fault);
  EXPECT_EQ(rig.report.last.outcome, Outcome::Fault);
  EXPECT_EQ(rig.report.last.verdict.fault, fivebar::control::Fault::TrackingError);
  EXPECT_GT(rig.report.last.max_error.maxCoeff(), rig.options.supervisor.max_tracking_error);
  rig.cycle(10);
  EXPECT_FALSE(rig.plant().enabled());
  EXPECT_EQ(rig.report.step.torque, Vec2::Zero());
  EXPECT_FALSE(rig.command(CommandKind::Hold, 2).accepted);
  rig.expect_reset_to_idle(3);
}

/// Runs `t` as command 1 until it ends; the position measured at every cycle from the rig's
/// first, as a recorded run.
RecordedRun run_and_record(Rig& rig, const Trajectory& t) {
  RecordedRun run{"dextar", "executor test", {{rig.report.time, rig.report.step.q}}};
  EXPECT_TRUE(rig.execute(t, 1).accepted);
  do {
    rig.cycle();
    run.samples.push_back({rig.report.time, rig.report.step.q});
  } while (rig.report.active && run.samples.size() < 5000);
  return run;
}

TEST(Executor, OnThePlaybackOfItsOwnRunItMeasuresAndEndsTheSame) {
  Rig simulated;
  const Trajectory t = simulated.move(kHome, kAway);
  const RecordedRun run = run_and_record(simulated, t);
  ASSERT_EQ(simulated.report.last.outcome, Outcome::Succeeded);
  Rig replay(run);
  EXPECT_EQ(replay.report.step.q, run.samples[0].position);
  ASSERT_TRUE(replay.execute(t, 1).accepted);
  for (std::size_t k = 1; k < run.samples.size(); ++k) {
    replay.cycle();
    ASSERT_EQ(replay.report.step.q, run.samples[k].position) << "sample " << k;
    ASSERT_EQ(replay.report.time, run.samples[k].time) << "sample " << k;
  }
  EXPECT_EQ(replay.report.last.outcome, Outcome::Succeeded);
  EXPECT_EQ(replay.report.last.max_error, simulated.report.last.max_error);
  EXPECT_EQ(replay.report.step.torque, simulated.report.step.torque);
}

TEST(Executor, ADriveFaultMidMotionCutsTheDrivesAndEndsTheRunWithTheDrivesMessage) {
  Rig simulated;
  const Trajectory t = simulated.move(kHome, kAway);
  RecordedRun run = run_and_record(simulated, t);
  run.samples.resize(run.samples.size() / 2);  // the recording ends mid-motion
  Rig replay(run);
  ASSERT_TRUE(replay.execute(t, 1).accepted);
  replay.cycle_until([](const CycleReport& r) { return !r.active; }, 5000);
  EXPECT_EQ(replay.report.step.state, SupervisorState::Estop);
  EXPECT_EQ(replay.report.step.torque, Vec2::Zero());
  EXPECT_FALSE(replay.playback->enabled());
  const ExecutionRecord& last = replay.report.last;
  EXPECT_EQ(last.key.id, 1u);
  EXPECT_EQ(last.outcome, Outcome::Fault);
  EXPECT_EQ(last.verdict.cause, Cause::DriveFault);
  EXPECT_GT(last.progress, 0.3);
  EXPECT_LT(last.progress, 0.7);
  char ended[96];
  std::snprintf(ended, sizeof ended, "the recorded run ended after %zu samples (%.3f s)",
                run.samples.size(), run.samples.back().time);
  EXPECT_EQ(last.verdict.message(),
            "drive fault: playback: " + std::string(ended) + ": drives off");
  EXPECT_FALSE(replay.command(CommandKind::Hold, 2).accepted);
  // Reset, the drive fails again at once: cut again, recorded without a command.
  EXPECT_TRUE(replay.command(CommandKind::Reset, 3).accepted);
  replay.cycle();
  EXPECT_EQ(replay.report.step.state, SupervisorState::Estop);
  EXPECT_EQ(replay.report.last.key, CommandKey{});
  EXPECT_EQ(replay.report.last.outcome, Outcome::Fault);
  EXPECT_EQ(replay.report.last.verdict.drive.message(), "playback: " + std::string(ended));
}

TEST(Executor, AStarvedWatchdogBringsTheExecutionToRest) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(20);
  rig.feed = false;
  rig.executor->feed_watchdog(1.0);  // the command thread has been silent for a second
  rig.cycle_until([](const CycleReport& r) { return !r.active; }, 2000);
  EXPECT_EQ(rig.report.last.outcome, Outcome::Aborted);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Watchdog);
  EXPECT_EQ(rig.report.step.state, SupervisorState::Holding);
}

TEST(Executor, ShutdownBringsTheRobotToRestThenCutsTheDrives) {
  Rig rig;
  ASSERT_TRUE(rig.execute(rig.move(kHome, kAway), 1).accepted);
  rig.cycle(100);
  EXPECT_FALSE(rig.executor->shutdown(false));
  const int cycles =
      rig.cycle_until([&](const CycleReport&) { return rig.executor->shutdown(false); }, 2000);
  EXPECT_LT(cycles, 2000);
  EXPECT_LT(rig.plant().velocity().cwiseAbs().maxCoeff(), rig.options.supervisor.rest_velocity);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Shutdown);
  EXPECT_TRUE(rig.executor->shutdown(true));
  rig.cycle();
  EXPECT_EQ(rig.report.step.state, SupervisorState::Estop);
  EXPECT_FALSE(rig.plant().enabled());
  // The drives stay off for good, even held after a reset.
  EXPECT_TRUE(rig.command(CommandKind::Reset, 3).accepted);
  EXPECT_TRUE(rig.command(CommandKind::Hold, 4).accepted);
  rig.cycle(5);
  EXPECT_FALSE(rig.plant().enabled());
}

TEST(Executor, LoopModeRepeatsAndCountsThePasses) {
  Rig rig;
  Trajectory t = rig.move(kHome, kAway);
  append(t, rig.move(kAway, kHome));
  ASSERT_TRUE(rig.execute(t, 1, true).accepted);
  rig.cycle(static_cast<int>(2.5 * t.duration() / rig.executor->period()));
  EXPECT_TRUE(rig.report.active);
  EXPECT_TRUE(rig.report.current.repeat);
  EXPECT_EQ(rig.report.current.verdict.repetitions, 2);
  EXPECT_TRUE(rig.command(CommandKind::Stop, 2).accepted);
  rig.cycle_until([](const CycleReport& r) { return !r.active; }, 2000);
  EXPECT_EQ(rig.report.last.verdict.repetitions, 2);
  EXPECT_EQ(rig.report.last.verdict.cause, Cause::Stopped);
}

TEST(Executor, EveryCauseHasAMessage) {
  for (int c = static_cast<int>(Cause::Check); c <= static_cast<int>(Cause::InvalidCommand); ++c) {
    Verdict verdict{.cause = static_cast<Cause>(c)};
    verdict.check.reason = fivebar::control::Violation::Torque;
    EXPECT_FALSE(verdict.message().empty()) << c;
  }
  EXPECT_EQ(Verdict{}.message(), "");
  EXPECT_EQ(to_string(Outcome::Succeeded), "succeeded");
  EXPECT_EQ(to_string(CommandKind::Estop), "estop");
}

TEST(Executor, RefusesBadOptionsAndUnreachableStarts) {
  const auto robot = fivebar::model::dextar();
  PlantOptions bad;
  bad.mass_scale = -1.0;
  EXPECT_THROW(SimulatedDrive(robot, bad, kHome), fivebar::model::ModelError);
  EXPECT_THROW(SimulatedDrive(robot, {}, Joints(std::nan(""), 0.0)), fivebar::model::ModelError);
  SimulatedDrive drive(robot, {}, kHome);
  ExecutorOptions far;
  far.supervisor.period = -1.0;
  EXPECT_THROW(Executor(robot, far, drive), std::invalid_argument);
  EXPECT_EQ(CommandKey::make(std::string(100, 'x'), 1).client_id().size(), kClientIdSize - 1);
}

}  // namespace
