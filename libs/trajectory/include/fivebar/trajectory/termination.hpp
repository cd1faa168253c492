#pragma once

#include <atomic>
#include <chrono>

namespace fivebar::trajectory {

/// When a planning method stops (OMPL's PlannerTerminationCondition): at a deadline, or as soon as
/// the owner of `cancel` sets it. Handed down from the caller to every method, never recomputed.
/// Cheap to copy; thread-safe to ask.
class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  explicit Termination(Clock::time_point deadline, const std::atomic<bool>* cancel = nullptr)
      : deadline_(deadline), cancel_(cancel) {}
  /// `seconds` from now [s].
  static Termination after(double seconds) {
    return Termination(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(seconds)));
  }

  /// True once the method must stop.
  bool reached() const {
    return Clock::now() > deadline_ ||
           (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed));
  }
  Clock::time_point deadline() const { return deadline_; }
  /// Until the deadline, 0 once past it [s].
  double remaining() const {
    const double left = std::chrono::duration<double>(deadline_ - Clock::now()).count();
    return left > 0.0 ? left : 0.0;
  }

 private:
  Clock::time_point deadline_;
  const std::atomic<bool>* cancel_;
};

}  // namespace fivebar::trajectory
