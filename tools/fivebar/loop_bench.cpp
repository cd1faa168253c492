#include "fivebar/loop_bench.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>

#include "fivebar/cli_support.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/execution/execution_loop.hpp"
#include "fivebar/trajectory/straight_line.hpp"

namespace fivebar::cli {
namespace {

using execution::LoopTiming;

/// The home position to 0.5 rad away on both joints and back, smoothed straight lines.
trajectory::Trajectory out_and_back(const model::RobotModel& robot,
                                    const kinematics::Joints& home) {
  const dynamics::DynamicModel model(robot);
  const trajectory::JointLimits limits{robot.robot.max_velocity, 150.0, robot.robot.max_jerk};
  const kinematics::Joints away = home + kinematics::Joints(0.5, 0.5);
  trajectory::Trajectory move;
  for (const auto& [from, to] : {std::pair{home, away}, std::pair{away, home}}) {
    const trajectory::StraightLine line(from, to, limits,
                                        trajectory::StraightLine::Shape::Smoothed);
    const trajectory::SampleResult sampled =
        trajectory::sample(line, trajectory::Method::StraightLineSmooth, 1e-3, model);
    if (!sampled.ok)
      throw CommandFailed("bench loop: the test move cannot be sampled: " + sampled.message);
    const double shift = move.duration();
    for (std::size_t i = move.points.empty() ? 0 : 1; i < sampled.trajectory.points.size(); ++i) {
      trajectory::TrajectoryPoint point = sampled.trajectory.points[i];
      point.time += shift;
      move.points.push_back(point);
    }
  }
  return move;
}

void print_row(const char* name, const LoopTiming& t) {
  std::printf("%-28s %8llu %9.1f %9.1f %9.1f %9llu %9.1f %9.1f\n", name,
              static_cast<unsigned long long>(t.cycles), t.lateness_p50 * 1e6, t.lateness_p99 * 1e6,
              t.lateness_max * 1e6, static_cast<unsigned long long>(t.overruns),
              t.compute_p50 * 1e6, t.compute_max * 1e6);
}

}  // namespace

void run_loop_bench(double seconds) {
  if (!(std::isfinite(seconds) && seconds >= 1.0 && seconds <= 3600.0)) {
    throw UsageError("--seconds must be in [1, 3600]");
  }
  const model::RobotModel robot = model::dextar();
  execution::ExecutorOptions options;
  options.supervisor.watchdog_timeout = 0.0;  // no command thread here
  drives::SimulatedDrive drive(robot, {}, execution::default_home(robot));
  execution::Executor executor(robot, options, drive);
  execution::LoopOptions loop_options;
  const auto window = static_cast<std::size_t>(seconds / executor.period()) + 16;
  loop_options.statistics_window = window;
  execution::ExecutionLoop loop(executor, loop_options);

  std::atomic<bool> stop_bare{false};
  execution::RealtimeReport execd_granted;
  execution::RealtimeReport bare_granted;
  execution::LoopStatistics bare(executor.period(), window);
  std::thread execd_thread(
      [&] { loop.run([&](const execution::RealtimeReport& r) { execd_granted = r; }); });
  std::thread bare_thread([&] {
    bare_granted = execution::enter_realtime(loop_options.realtime);
    execution::PeriodicTimer timer(
        static_cast<std::int64_t>(std::llround(executor.period() * 1e9)));
    timer.start();
    while (!stop_bare.load(std::memory_order_relaxed)) {
      const execution::Wakeup wakeup = timer.wait();
      bare.add(wakeup, execution::monotonic_ns() - wakeup.woke, timer.finish());
    }
    bare.refresh_quantiles();
  });

  // Start the looping move once the loop knows where the robot is, then drain the reports.
  execution::CycleReport report;
  execution::Ack ack;
  bool submitted = false;
  bool accepted = false;
  std::int64_t repetitions = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    while (loop.take_report(report)) repetitions = report.current.verdict.repetitions;
    while (loop.take_ack(ack)) accepted = ack.accepted;
    if (!submitted && report.sequence > 0) {
      const int slot = *loop.acquire_slot();
      const auto check = executor.prepare(out_and_back(robot, report.step.q), report.step.q, true,
                                          loop.slot(slot));
      if (!check.ok())
        throw CommandFailed("bench loop: the test move is refused: " + check.message());
      submitted =
          loop.submit_execute({execution::CommandKind::Execute,
                               execution::CommandKey::make("bench", 1), false, false, slot});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  loop.request_stop();
  stop_bare = true;
  execd_thread.join();
  bare_thread.join();

  std::printf("fivebar bench loop: %.0f s at %.0f Hz, both loops at once on %u CPUs\n", seconds,
              1.0 / executor.period(), std::thread::hardware_concurrency());
  std::printf("  bare loop:  %s\n  execd loop: %s\n", bare_granted.describe().c_str(),
              execd_granted.describe().c_str());
  std::printf(
      "  execd body: supervisor + computed torque + simulated plant, looping a 0.5 rad move: %s, "
      "%lld passes\n\n",
      accepted ? "executing" : "NOT EXECUTING", static_cast<long long>(repetitions));
  std::printf("%-28s %8s %9s %9s %9s %9s %9s %9s\n", "loop [us]", "cycles", "late p50", "late p99",
              "late max", "overruns", "body p50", "body max");
  print_row("bare clock_nanosleep", bare.timing());
  print_row("execd body (control + sim)", loop.timing());
  const double ratio = loop.timing().lateness_p99 / std::max(bare.timing().lateness_p99, 1e-9);
  std::printf("\nlateness p99 execd / bare: %.2f (target <= 1.5)\n", ratio);
}

}  // namespace fivebar::cli
