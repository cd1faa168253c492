#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "fivebar/execution/executor.hpp"
#include "fivebar/execution/loop_statistics.hpp"
#include "fivebar/execution/realtime.hpp"
#include "fivebar/execution/spsc_ring.hpp"

namespace fivebar::execution {

/// Sizes and timing of an ExecutionLoop.
struct LoopOptions {
  RealtimeOptions realtime;
  std::size_t trajectory_slots = 4;    ///< trajectories prepared or in flight at once
  std::size_t command_capacity = 64;   ///< per command queue, a power of two
  std::size_t report_capacity = 4096;  ///< cycle reports waiting to be published, a power of two
  std::size_t statistics_window = 10'000;  ///< cycles of the lateness quantile window
  std::size_t quantile_refresh = 100;      ///< cycles between two quantile refreshes
  double shutdown_stop_time = 1.0;  ///< on stop: time a running execution gets to come to rest [s]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// The threaded shell around an Executor: run() is the real-time loop (absolute deadlines at the
/// executor's period, SCHED_FIFO and locked memory when permitted); the other threads talk to it
/// through wait-free single-producer single-consumer queues only, so the loop never locks,
/// blocks or allocates:
///   - one "command" thread submits stop / hold / reset / estop (submit_command);
///   - one "execute" thread prepares trajectories into the preallocated buffers (acquire_slot,
///     slot, submit_execute) and gets them back to free them off the loop;
///   - one thread takes the acks (take_ack), one takes the cycle reports (take_report);
///   - any thread may feed the watchdog and ask the loop to stop.
class ExecutionLoop {
 public:
  /// Throws std::invalid_argument on bad options.
  ExecutionLoop(Executor& executor, const LoopOptions& options);

  /// Runs the loop on the calling thread until request_stop(); `started` (optional) gets what
  /// the system granted, on this thread, before the first cycle. On stop a running execution is
  /// brought to rest (at most shutdown_stop_time), then the drives go off for good.
  void run(const std::function<void(const RealtimeReport&)>& started = {});
  /// Any thread.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Any thread: the command source is alive (the executor's watchdog is fed from it).
  void feed_watchdog() noexcept { last_feed_.store(monotonic_ns(), std::memory_order_release); }

  /// Command thread: false when the queue is full.
  bool submit_command(const Command& command) noexcept { return commands_.try_push(command); }

  /// Execute thread: a free trajectory buffer (buffers the loop is done with are freed first).
  std::optional<int> acquire_slot();
  /// Execute thread: the buffer of an acquired slot.
  control::PreparedTrajectory& slot(int index) { return slots_[static_cast<std::size_t>(index)]; }
  /// Execute thread: hands an execute (its slot filled) or an internal stop to the loop; false
  /// when the queue is full (the slot stays the caller's).
  bool submit_execute(const Command& command) noexcept { return executes_.try_push(command); }
  /// Execute thread: gives back a slot that will not be submitted.
  void release_slot(int index);

  /// Ack thread.
  bool take_ack(Ack& ack) noexcept { return acks_.try_pop(ack); }
  /// Report thread: the reports of every cycle, in order.
  bool take_report(CycleReport& report) noexcept { return reports_.try_pop(report); }
  /// Reports and acks lost because their queues were full.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  const Executor& executor() const { return executor_; }
  /// The loop's timing, quantiles over the window; read it once run() has returned.
  const LoopTiming& timing() const noexcept { return statistics_.timing(); }

 private:
  /// One cycle body at wake-up `wakeup`.
  void cycle(const Wakeup& wakeup);
  /// Runs cycles until done() holds or deadline [ns] passes.
  template <class Done>
  void run_until(PeriodicTimer& timer, Done done, std::int64_t deadline);
  void push_ack(const Ack& ack) noexcept;

  Executor& executor_;
  LoopOptions options_;
  std::vector<control::PreparedTrajectory> slots_;
  std::vector<int> free_slots_;  ///< execute thread only
  SpscRing<Command> commands_;
  SpscRing<Command> executes_;
  SpscRing<int> released_;
  SpscRing<Ack> acks_;
  SpscRing<CycleReport> reports_;
  LoopStatistics statistics_;
  CycleReport report_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> last_feed_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace fivebar::execution
