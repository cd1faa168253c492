#include "fivebar/execution/execution_loop.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace fivebar::execution {
namespace {

bool power_of_two(std::size_t n) {
  return n >= 2 && (n & (n - 1)) == 0;
}

std::size_t ring_size_for(std::size_t count) {
  std::size_t size = 2;
  while (size < count) size *= 2;
  return size;
}

}  // namespace

void LoopOptions::validate() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("loop options: ") + what);
  };
  realtime.validate();
  require(trajectory_slots >= 1 && trajectory_slots <= 64, "trajectory_slots must be in [1, 64]");
  require(power_of_two(command_capacity), "command_capacity must be a power of two >= 2");
  require(power_of_two(report_capacity), "report_capacity must be a power of two >= 2");
  require(statistics_window >= 1, "statistics_window must be >= 1");
  require(quantile_refresh >= 1, "quantile_refresh must be >= 1");
  require(std::isfinite(shutdown_stop_time) && shutdown_stop_time >= 0.0,
          "shutdown_stop_time must be >= 0");
}

ExecutionLoop::ExecutionLoop(Executor& executor, const LoopOptions& options)
    : executor_(executor),
      options_((options.validate(), options)),
      slots_(options.trajectory_slots),
      commands_(options.command_capacity),
      executes_(options.command_capacity),
      released_(ring_size_for(options.trajectory_slots)),
      acks_(options.command_capacity),
      reports_(options.report_capacity),
      statistics_(executor.period(), options.statistics_window),
      last_feed_(monotonic_ns()) {
  free_slots_.reserve(slots_.size());
  for (std::size_t i = slots_.size(); i > 0; --i) free_slots_.push_back(static_cast<int>(i - 1));
}

std::optional<int> ExecutionLoop::acquire_slot() {
  int index = -1;
  while (released_.try_pop(index)) release_slot(index);
  if (free_slots_.empty()) return std::nullopt;
  index = free_slots_.back();
  free_slots_.pop_back();
  return index;
}

void ExecutionLoop::release_slot(int index) {
  slot(index) = control::PreparedTrajectory{};  // frees the trajectory, here and not in the loop
  free_slots_.push_back(index);
}

void ExecutionLoop::push_ack(const Ack& ack) noexcept {
  if (!acks_.try_push(ack)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void ExecutionLoop::cycle(const Wakeup& wakeup) {
  executor_.feed_watchdog(
      static_cast<double>(wakeup.woke - last_feed_.load(std::memory_order_acquire)) * 1e-9);
  Command command;
  while (commands_.try_pop(command)) push_ack(executor_.apply(command, nullptr));
  while (executes_.try_pop(command)) {
    const bool has_slot =
        command.slot >= 0 && static_cast<std::size_t>(command.slot) < slots_.size();
    push_ack(executor_.apply(command,
                             has_slot ? &slots_[static_cast<std::size_t>(command.slot)] : nullptr));
    if (has_slot) static_cast<void>(released_.try_push(command.slot));
  }
  executor_.cycle(report_);
  report_.stamp = static_cast<double>(wakeup.woke) * 1e-9;
  report_.timing = statistics_.timing();
  if (!reports_.try_push(report_)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

template <class Done>
void ExecutionLoop::run_until(PeriodicTimer& timer, Done done, std::int64_t deadline) {
  while (!done() && monotonic_ns() < deadline) {
    const Wakeup wakeup = timer.wait();
    cycle(wakeup);
    const std::int64_t compute = monotonic_ns() - wakeup.woke;
    statistics_.add(wakeup, compute, timer.finish());
    if (statistics_.timing().cycles % options_.quantile_refresh == 0) {
      statistics_.refresh_quantiles();
    }
  }
}

void ExecutionLoop::run(const std::function<void(const RealtimeReport&)>& started) {
  const RealtimeReport granted = enter_realtime(options_.realtime);
  if (started) started(granted);
  PeriodicTimer timer(static_cast<std::int64_t>(std::llround(executor_.period() * 1e9)));
  timer.start();
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  run_until(
      timer, [this] { return stop_.load(std::memory_order_acquire); }, kNever);
  // Bring a running execution to rest, then cut the drives and report it once more.
  const std::int64_t rest_deadline =
      monotonic_ns() + static_cast<std::int64_t>(options_.shutdown_stop_time * 1e9);
  run_until(
      timer, [this] { return executor_.shutdown(false); }, rest_deadline);
  executor_.shutdown(true);
  bool reported = false;
  run_until(
      timer, [&] { return std::exchange(reported, true); }, kNever);
  statistics_.refresh_quantiles();
}

}  // namespace fivebar::execution
