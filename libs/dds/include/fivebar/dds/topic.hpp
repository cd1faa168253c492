#pragma once

#include <dds/dds.h>

#include <array>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/dds/qos.hpp"
#include "fivebar/dds/sample.hpp"

namespace fivebar::dds {

/// A topic of type T in a participant.
template <Message T>
class Topic : public Entity {
 public:
  Topic(const Participant& participant, std::string name)
      : Entity(create(participant.handle(), name.c_str()),
               "create topic '" + name + "' of type " + std::string(TypeSupport<T>::name)),
        name_(std::move(name)) {}
  const std::string& name() const noexcept { return name_; }

 private:
  /// With the type's own sertype when it has one (plan_response_type.hpp), else Cyclone's.
  static dds_entity_t create(dds_entity_t participant, const char* name) {
    if constexpr (requires { TypeSupport<T>::create_topic(participant, name); }) {
      return TypeSupport<T>::create_topic(participant, name);
    } else {
      return dds_create_topic(participant, TypeSupport<T>::descriptor, name, nullptr, nullptr);
    }
  }
  std::string name_;
};

/// Where a writer can live: a publisher (partitions) or a participant (default partition).
template <class P>
concept PublisherLike = std::same_as<P, Publisher> || std::same_as<P, Participant>;
/// Where a reader can live: a subscriber (partitions) or a participant (default partition).
template <class S>
concept SubscriberLike = std::same_as<S, Subscriber> || std::same_as<S, Participant>;

/// Liveliness of the writers a reader is matched with.
struct LivelinessStatus {
  std::uint32_t alive = 0;      ///< writers alive now
  std::uint32_t not_alive = 0;  ///< matched writers whose lease expired
};

/// Matches of a writer or reader: `total` grows with every match gained, `current` drops with every
/// match lost, so any change of the pair means discovery changed something (cheap to poll).
struct MatchCounts {
  std::uint32_t current = 0;  ///< matched now
  std::uint32_t total = 0;    ///< matched ever
  bool operator==(const MatchCounts&) const = default;
};

namespace detail {
/// One status of an entity, through its dds_get_*_status function; throws with what as context.
template <class Status>
Status get_status(dds_return_t (*get)(dds_entity_t, Status*), dds_entity_t entity,
                  const char* what) {
  Status value{};
  check(get(entity, &value), what);
  return value;
}

/// Polls done() every millisecond until it holds or timeout passes; setup paths only.
template <class Done>
bool wait_until(Done done, dds_duration_t timeout) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}
}  // namespace detail

/// When a writer's call goes out. Our participants turn Cyclone's write batching on (Participant),
/// so that calls queued with `with_next` leave in one datagram with the next call that sends `now`
/// (or Writer::flush): e.g. a request and the unregistration of its instance, one sendmsg and one
/// wake-up of the reader instead of two. Flush soon: left queued, a reliable writer's next
/// heartbeat would bring the sample out by retransmission, milliseconds later.
enum class Send { Now, WithNext };

/// A typed writer. write/dispose/unregister return a Retcode and never throw (cyclic paths).
template <Message T>
class Writer : public Entity {
 public:
  template <PublisherLike P>
  Writer(const P& publisher, const Topic<T>& topic, const Qos& qos)
      : Entity(dds_create_writer(publisher.handle(), topic.handle(), qos.get(), nullptr),
               "create writer on '" + topic.name() + "'"),
        topic_name_(topic.name()) {}

  [[nodiscard]] Retcode write(const T& sample, Send send = Send::Now) noexcept {
    return status(sent(dds_write(handle(), &sample), send));
  }
  /// write, throwing the typed Error naming the topic (setup and service paths).
  void write_or_throw(const T& sample, Send send = Send::Now) {
    check(sent(dds_write(handle(), &sample), send), "write to '" + topic_name_ + "'");
  }
  /// Disposes the instance of sample's key (readers see it NOT_ALIVE_DISPOSED).
  [[nodiscard]] Retcode dispose(const T& sample, Send send = Send::Now) noexcept {
    return status(sent(dds_dispose(handle(), &sample), send));
  }
  /// Forgets the instance of sample's key (frees its resources here and, without other writers, at
  /// readers).
  [[nodiscard]] Retcode unregister(const T& sample, Send send = Send::Now) noexcept {
    return status(sent(dds_unregister_instance(handle(), &sample), send));
  }
  /// Sends what was queued with Send::WithNext (by any thread).
  void flush() noexcept { dds_write_flush(handle()); }

  /// Readers matched.
  MatchCounts match_counts() const {
    const auto matched_status = detail::get_status(dds_get_publication_matched_status, handle(),
                                                   "publication matched status");
    return {matched_status.current_count, matched_status.total_count};
  }
  /// Readers matched now.
  std::uint32_t matched() const { return match_counts().current; }
  /// Waits until at least count readers are matched; false on timeout.
  bool wait_for_readers(std::uint32_t count, dds_duration_t timeout) const {
    return detail::wait_until([&] { return matched() >= count; }, timeout);
  }
  const std::string& topic_name() const noexcept { return topic_name_; }

 private:
  dds_return_t sent(dds_return_t code, Send send) noexcept {
    if (send == Send::Now) flush();
    return code;
  }
  std::string topic_name_;
};

/// Samples and their infos preallocated once, filled by Reader::take/read without allocation once
/// the samples' sequences have grown to the sizes seen (Cyclone reuses their buffers).
template <Message T>
class SampleBuffer {
 public:
  explicit SampleBuffer(std::size_t capacity)
      : samples_(capacity), infos_(capacity), pointers_(capacity) {
    if (capacity == 0) throw UsageError("a sample buffer needs a capacity of at least 1");
    for (std::size_t i = 0; i < capacity; ++i) pointers_[i] = samples_[i].get();
  }
  std::size_t capacity() const noexcept { return samples_.size(); }
  /// Samples (valid or not) of the last take or read.
  std::size_t size() const noexcept { return size_; }
  /// False for an instance-state change (dispose, no writers) that carries no data.
  bool valid(std::size_t i) const noexcept { return infos_[i].valid_data; }
  T& operator[](std::size_t i) noexcept { return *samples_[i]; }
  const T& operator[](std::size_t i) const noexcept { return *samples_[i]; }
  Sample<T>& sample(std::size_t i) noexcept { return samples_[i]; }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }

  // For Reader.
  void** pointers() noexcept { return pointers_.data(); }
  dds_sample_info_t* infos() noexcept { return infos_.data(); }
  void set_size(std::size_t size) noexcept { size_ = size; }

 private:
  std::vector<Sample<T>> samples_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<void*> pointers_;
  std::size_t size_ = 0;
};

/// Up to N samples loaned from the reader's cache (no copy into user memory); returned on
/// destruction.
template <Message T, std::size_t N>
class Loan {
 public:
  Loan(dds_entity_t reader, bool take) noexcept : reader_(reader) {
    pointers_[0] = nullptr;
    const dds_return_t n = take ? dds_take(reader, pointers_.data(), infos_.data(), N, N)
                                : dds_read(reader, pointers_.data(), infos_.data(), N, N);
    if (n > 0) {
      size_ = static_cast<std::size_t>(n);
    } else {
      code_ = status(n);
    }
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  ~Loan() {
    if (size_ > 0)
      static_cast<void>(dds_return_loan(reader_, pointers_.data(), static_cast<int32_t>(size_)));
  }
  Retcode code() const noexcept { return code_; }
  std::size_t size() const noexcept { return size_; }
  bool valid(std::size_t i) const noexcept { return infos_[i].valid_data; }
  const T& operator[](std::size_t i) const noexcept { return *static_cast<const T*>(pointers_[i]); }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }

 private:
  dds_entity_t reader_;
  std::array<void*, N> pointers_{};
  std::array<dds_sample_info_t, N> infos_{};
  std::size_t size_ = 0;
  Retcode code_ = Retcode::Ok;
};

/// Result of a take or read: samples in the buffer, or why none.
struct ReadResult {
  Retcode code = Retcode::Ok;
  std::size_t count = 0;  ///< samples (valid or not) now in the buffer
};

/// A typed reader with a data condition and a waitset of its own.
template <Message T>
class Reader : public Entity {
 public:
  template <SubscriberLike S>
  Reader(const S& subscriber, const Topic<T>& topic, const Qos& qos)
      : Entity(dds_create_reader(subscriber.handle(), topic.handle(), qos.get(), nullptr),
               "create reader on '" + topic.name() + "'"),
        topic_name_(topic.name()),
        data_(handle()),
        waitset_(handle()) {
    waitset_.attach(data_, 0);
  }

  /// Takes (removes) up to the buffer's capacity of samples. Never throws.
  ReadResult take(SampleBuffer<T>& buffer) noexcept { return fill(buffer, true); }
  /// Reads (keeps, marks read) up to the buffer's capacity of samples. Never throws.
  ReadResult read(SampleBuffer<T>& buffer) noexcept { return fill(buffer, false); }
  /// Takes up to N samples as a loan, returned when the Loan goes.
  template <std::size_t N = 16>
  Loan<T, N> take_loan() noexcept {
    return Loan<T, N>(handle(), true);
  }
  /// Reads up to N samples as a loan.
  template <std::size_t N = 16>
  Loan<T, N> read_loan() noexcept {
    return Loan<T, N>(handle(), false);
  }

  /// Blocks until the reader holds samples or timeout passes; true when it holds some.
  bool wait_for_data(dds_duration_t timeout) noexcept {
    dds_attach_t triggered = 0;
    return waitset_.wait(std::span(&triggered, 1), timeout) > 0;
  }
  /// Wakes wait_for_data from another thread (e.g. on shutdown); it then returns false.
  void wake() noexcept { static_cast<void>(dds_waitset_set_trigger(waitset_.handle(), true)); }
  /// Clears a wake().
  void clear_wake() noexcept {
    static_cast<void>(dds_waitset_set_trigger(waitset_.handle(), false));
  }

  /// Writers matched.
  MatchCounts match_counts() const {
    const auto matched_status = detail::get_status(dds_get_subscription_matched_status, handle(),
                                                   "subscription matched status");
    return {matched_status.current_count, matched_status.total_count};
  }
  /// Writers matched now.
  std::uint32_t matched() const { return match_counts().current; }
  /// Waits until at least count writers are matched; false on timeout.
  bool wait_for_writers(std::uint32_t count, dds_duration_t timeout) const {
    return detail::wait_until([&] { return matched() >= count; }, timeout);
  }
  /// Liveliness of the matched writers (a writer whose lease expired or that left is not alive).
  LivelinessStatus liveliness() const {
    const auto changed = detail::get_status(dds_get_liveliness_changed_status, handle(),
                                            "liveliness changed status");
    return {changed.alive_count, changed.not_alive_count};
  }
  const std::string& topic_name() const noexcept { return topic_name_; }

 private:
  ReadResult fill(SampleBuffer<T>& buffer, bool take) noexcept {
    const auto capacity = buffer.capacity();
    const dds_return_t n = take ? dds_take(handle(), buffer.pointers(), buffer.infos(), capacity,
                                           static_cast<uint32_t>(capacity))
                                : dds_read(handle(), buffer.pointers(), buffer.infos(), capacity,
                                           static_cast<uint32_t>(capacity));
    buffer.set_size(n > 0 ? static_cast<std::size_t>(n) : 0);
    return {status(n), buffer.size()};
  }

  std::string topic_name_;
  ReadCondition data_;
  WaitSet waitset_;
};

}  // namespace fivebar::dds
