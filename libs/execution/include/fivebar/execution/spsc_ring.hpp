#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <stdexcept>

namespace fivebar::execution {

/// Bounded lock-free queue between exactly one producer thread and one consumer thread. The
/// slots are allocated once by the constructor; push and pop copy by assignment, never allocate
/// and never block (wait-free), so a real-time thread can be either end.
template <class T>
class SpscRing {
 public:
  /// Throws std::invalid_argument unless capacity is a power of two >= 2.
  explicit SpscRing(std::size_t capacity) : mask_(capacity - 1), slots_(new T[capacity]) {
    if (capacity < 2 || (capacity & mask_) != 0) {
      throw std::invalid_argument("ring capacity must be a power of two >= 2");
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer: false (value dropped) when full.
  bool try_push(const T& value) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ > mask_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ > mask_) return false;
    }
    slots_[tail & mask_] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: false when empty.
  bool try_pop(T& out) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    out = slots_[head & mask_];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Elements waiting (exact only when both ends are quiet).
  std::size_t size() const noexcept {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }
  std::size_t capacity() const noexcept { return mask_ + 1; }

 private:
  static constexpr std::size_t kLine = 64;  ///< keeps the two ends on separate cache lines

  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  alignas(kLine) std::atomic<std::size_t> head_{0};  ///< next to pop, written by the consumer
  std::size_t tail_cache_ = 0;                       ///< consumer's copy of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  ///< next to push, written by the producer
  std::size_t head_cache_ = 0;                       ///< producer's copy of head_
};

}  // namespace fivebar::execution
