#pragma once

// Request/reply over two keyed topics (DESIGN.md §6): the reply carries the request's key
// (client_id, request_id or command_id); only standard DDS, so any vendor's client interoperates.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/matching.hpp"
#include "fivebar/dds/qos.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/dds/topic.hpp"

namespace fivebar::dds {

/// A request or reply type: keyed by client_id and request_id (or command_id).
template <class T>
concept Keyed = Message<T> && requires(T t) {
  t.client_id;
} &&(
    requires(T t) { t.request_id; } || requires(T t) { t.command_id; });

template <Keyed T>
std::uint64_t& request_id_of(T& sample) noexcept {
  if constexpr (requires { sample.request_id; }) {
    return sample.request_id;
  } else {
    return sample.command_id;
  }
}
template <Keyed T>
std::uint64_t request_id_of(const T& sample) noexcept {
  if constexpr (requires { sample.request_id; }) {
    return sample.request_id;
  } else {
    return sample.command_id;
  }
}

/// Copies the key of a request into its reply.
template <Keyed Req, Keyed Resp>
void copy_key(const Req& request, Resp& reply) noexcept {
  static_assert(sizeof request.client_id == sizeof reply.client_id, "client_id bounds differ");
  std::memcpy(reply.client_id, request.client_id, sizeof reply.client_id);
  request_id_of(reply) = request_id_of(request);
}

/// "host-pid-n": unique per process and call, at most 64 characters.
std::string default_client_id();
/// First request id of a client: nanoseconds since the epoch, so a restarted client with the same
/// client_id never repeats an id that a server still has in its cache.
std::uint64_t clock_seeded_id() noexcept;

/// The two topics and the partitions of a request/reply pair.
struct Endpoints {
  std::string request_topic;            ///< e.g. fivebar/plan_request
  std::string reply_topic;              ///< e.g. fivebar/plan_response
  std::vector<std::string> partitions;  ///< empty: the default partition
};

enum class CallStatus { Ok, NoServer, Timeout, Error };
std::string_view call_status_name(CallStatus status) noexcept;

struct CallOptions {
  dds_duration_t attempt_timeout = DDS_SECS(2);  ///< wait for the reply of one attempt [ns]
  int attempts = 3;                              ///< sends of the same request id
  dds_duration_t match_timeout = DDS_SECS(5);    ///< wait for a server to be matched [ns]
  /// Once a reply writer comes, goes or changes liveliness during a call (a server died, came back,
  /// took over), the request is sent again at once and then every resend_interval for resend_window
  /// after the last such change, within the attempts' time [ns].
  dds_duration_t resend_interval = DDS_MSECS(250);
  dds_duration_t resend_window = DDS_SECS(5);
  /// Throws UsageError unless timeouts and resend times are positive and attempts >= 1.
  void validate() const;
};

struct CallResult {
  CallStatus status = CallStatus::Ok;
  int attempts = 0;     ///< sends made after an attempt timeout (the first send included)
  std::string message;  ///< what went wrong, empty when ok
  int resends = 0;      ///< sends made because the servers changed (CallOptions::resend_interval)
  bool ok() const noexcept { return status == CallStatus::Ok; }
};

namespace detail {
std::string no_server_message(const Endpoints& endpoints, dds_duration_t timeout);
std::string timeout_message(const Endpoints& endpoints, int attempts,
                            dds_duration_t attempt_timeout);
}  // namespace detail

/// Client side: sends a request once a server is matched both ways, waits for the reply with the
/// same key (ignoring the others), retries with the same id. One call at a time per client; the
/// participant must outlive it.
///
/// Replies are taken on the thread that delivers them (a data-available listener) and handed to the
/// waiting call through a condition variable of our own. Cyclone signals a waitset from inside its
/// reader cache's lock: a caller woken there on the delivering thread's core blocked at once on
/// that lock and on the waitset's, three context switches per reply (ftrace).
///
/// A finished request's instance is unregistered together with those of the calls before it, every
/// requests_released_together calls, in one datagram after the next request: each instance a reader
/// frees wakes Cyclone's gc thread (the deferred free of its key), a context switch per call on the
/// server otherwise. Until then up to that many finished requests stay registered at the server, so
/// that a server of any vendor at its default resource limits (Fast DDS: 10 instances per reader)
/// holds at most kRequestsReleasedTogether + 1 of a client (idl/README.md, "Instance lifecycle").
///
/// The reply reader's listener also sees reply writers (servers) come, go and lose or regain
/// liveliness: a call in progress then resends its request (the same id) at once and for a while
/// after, so it is answered as soon as a server claims it again rather than after the attempt
/// timeout. (Readers of requests alone, e.g. a logger joining, do not count.)
template <Keyed Req, Keyed Resp>
class Client {
 public:
  static constexpr std::size_t kRequestsReleasedTogether = 3;

  Client(const Participant& participant, Endpoints endpoints,
         std::string client_id = default_client_id(),
         std::size_t requests_released_together = kRequestsReleasedTogether)
      : endpoints_(std::move(endpoints)),
        client_id_(std::move(client_id)),
        requests_released_together_(requests_released_together),
        next_id_(clock_seeded_id()),
        publisher_(participant, endpoints_.partitions),
        subscriber_(participant, endpoints_.partitions),
        request_topic_(participant, endpoints_.request_topic),
        reply_topic_(participant, endpoints_.reply_topic),
        writer_(publisher_, request_topic_, writer_qos(Profile::Command)),
        reader_(subscriber_, reply_topic_, reader_qos(Profile::Command)) {
    assign_string(finished_key_->client_id, client_id_, "client_id");
    if (client_id_.empty()) throw UsageError("client_id must not be empty");
    if (requests_released_together == 0)
      throw UsageError("requests_released_together must be at least 1");
    finished_ids_.reserve(requests_released_together_);
    dds_listener_t* reader_listener = dds_create_listener(this);
    dds_lset_data_available(reader_listener, &Client::on_data_available);
    dds_lset_liveliness_changed(reader_listener, &Client::on_reply_writers_changed);
    dds_lset_subscription_matched(reader_listener, &Client::on_reply_writers_matched);
    set_listener(reader_.handle(), reader_listener, this,
                 "listen to '" + endpoints_.reply_topic + "'");
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  /// Returns once a listener call in progress has ended.
  ~Client() { clear_listener(reader_.handle(), this); }

  const std::string& client_id() const noexcept { return client_id_; }
  std::uint64_t next_request_id() noexcept { return next_id_++; }

  /// True once one participant reads our requests and writes replies we read. The full check
  /// (discovery data of every match) runs again only when some match was gained or lost.
  bool wait_for_server(dds_duration_t timeout) {
    return detail::wait_until(
        [&] {
          const MatchStamp now{writer_.match_counts(), reader_.match_counts()};
          if (server_seen_ && now == seen_at_) return true;
          server_seen_ = matched_both_ways(writer_.handle(), reader_.handle());
          seen_at_ = now;
          return server_seen_;
        },
        timeout);
  }
  /// True while some reply writer is alive (its liveliness lease holds).
  bool server_alive() const { return reader_.liveliness().alive > 0; }
  Reader<Resp>& reader() noexcept { return reader_; }
  /// Sample info of the reply the last successful call() returned (source_timestamp: when the
  /// server wrote it, on the server's clock).
  const dds_sample_info_t& reply_info() const noexcept { return reply_info_; }

  /// Sets request's client_id (and request id when 0), sends it, and swaps the matching reply into
  /// reply. Retries with the same id after each attempt_timeout, and resends it while the servers
  /// change (CallOptions::resend_interval).
  CallResult call(Req& request, Sample<Resp>& reply, const CallOptions& options = {}) {
    options.validate();
    assign_string(request.client_id, client_id_, "client_id");
    if (request_id_of(request) == 0) request_id_of(request) = next_request_id();
    if (!wait_for_server(options.match_timeout)) {
      return {CallStatus::NoServer, 0,
              detail::no_server_message(endpoints_, options.match_timeout)};
    }
    {
      std::scoped_lock lock(reply_mutex_);
      awaited_id_ = request_id_of(request);
      arrived_ = false;
      servers_changed_ = false;
    }
    CallResult result{CallStatus::Timeout, 0, {}};
    std::optional<Clock::time_point> resend_at;  // while the servers are changing
    Clock::time_point resend_until{};
    const auto failed_write = [&](Retcode code) {
      result.status = CallStatus::Error;
      result.message =
          "write to '" + endpoints_.request_topic + "': " + std::string(retcode_name(code));
    };
    for (int attempt = 1; attempt <= options.attempts && result.status == CallStatus::Timeout;
         ++attempt) {
      result.attempts = attempt;
      // The request first, then (a full batch) the ends of the finished requests' instances, in
      // one datagram: the server takes the request before it frees those.
      const Retcode code = writer_.write(request, Send::WithNext);
      if (attempt == 1) release_finished_requests();
      writer_.flush();
      if (code != Retcode::Ok) {
        failed_write(code);
        break;
      }
      const Clock::time_point attempt_end =
          Clock::now() + std::chrono::nanoseconds(options.attempt_timeout);
      for (;;) {
        const Woken woken = await_reply(reply, attempt_end, resend_at);
        if (woken == Woken::AttemptOver) break;
        if (woken == Woken::Reply) {
          result.status = CallStatus::Ok;
          break;
        }
        const Clock::time_point now = Clock::now();
        if (woken == Woken::ServersChanged)
          resend_until = now + std::chrono::nanoseconds(options.resend_window);
        resend_at.reset();
        if (now > resend_until) continue;
        if (const Retcode resent = writer_.write(request); resent != Retcode::Ok) {
          failed_write(resent);
          break;
        }
        ++result.resends;
        resend_at = now + std::chrono::nanoseconds(options.resend_interval);
      }
    }
    {
      std::scoped_lock lock(reply_mutex_);
      awaited_id_ = 0;  // replies to this request from now on are late: dropped
    }
    finished_ids_.push_back(request_id_of(request));
    if (result.status == CallStatus::Timeout) {
      result.message =
          detail::timeout_message(endpoints_, result.attempts, options.attempt_timeout);
    }
    return result;
  }

 private:
  using Clock = std::chrono::steady_clock;
  enum class Woken { Reply, ServersChanged, ResendDue, AttemptOver };

  /// Waits for the reply (swapped into reply), a change of the servers, resend_at or attempt_end,
  /// whichever comes first.
  Woken await_reply(Sample<Resp>& reply, Clock::time_point attempt_end,
                    std::optional<Clock::time_point> resend_at) {
    std::unique_lock lock(reply_mutex_);
    const Clock::time_point until = resend_at ? std::min(*resend_at, attempt_end) : attempt_end;
    reply_arrived_.wait_until(lock, until, [&] { return arrived_ || servers_changed_; });
    if (arrived_) {
      reply.swap(*arrived_reply_);
      reply_info_ = arrived_info_;
      return Woken::Reply;
    }
    if (servers_changed_) {
      servers_changed_ = false;
      return Woken::ServersChanged;
    }
    return Clock::now() >= attempt_end ? Woken::AttemptOver : Woken::ResendDue;
  }

  /// Queues (Send::WithNext) the unregistrations of the finished requests once there is a full
  /// batch.
  void release_finished_requests() noexcept {
    if (finished_ids_.size() < requests_released_together_) return;
    for (const std::uint64_t id : finished_ids_) {
      request_id_of(*finished_key_) = id;
      static_cast<void>(writer_.unregister(*finished_key_, Send::WithNext));
    }
    finished_ids_.clear();
  }

  static void on_data_available(dds_entity_t, void* client) noexcept {
    const CycloneCall call(client);
    static_cast<Client*>(client)->take_replies();
  }
  static void on_reply_writers_changed(dds_entity_t, const dds_liveliness_changed_status_t,
                                       void* client) noexcept {
    const CycloneCall call(client);
    static_cast<Client*>(client)->note_servers_changed();
  }
  static void on_reply_writers_matched(dds_entity_t, const dds_subscription_matched_status_t,
                                       void* client) noexcept {
    const CycloneCall call(client);
    static_cast<Client*>(client)->note_servers_changed();
  }
  /// On the delivering thread: wakes a call in progress to resend.
  void note_servers_changed() noexcept {
    {
      std::scoped_lock lock(reply_mutex_);
      if (awaited_id_ == 0) return;
      servers_changed_ = true;
    }
    reply_arrived_.notify_one();
  }
  /// On the delivering thread: takes every reply, keeps the awaited one, drops the others (late
  /// replies to earlier calls, instance-state changes).
  void take_replies() noexcept {
    bool arrived = false;
    {
      std::scoped_lock lock(reply_mutex_);
      while (reader_.take(buffer_).count > 0) {
        for (std::size_t i = 0; i < buffer_.size(); ++i) {
          if (awaited_id_ != 0 && buffer_.valid(i) && request_id_of(buffer_[i]) == awaited_id_ &&
              view(buffer_[i].client_id) == client_id_) {
            arrived_reply_.swap(buffer_[i]);
            arrived_info_ = buffer_.info(i);
            arrived_ = arrived = true;
          }
        }
      }
    }
    if (arrived) reply_arrived_.notify_one();
  }

  struct MatchStamp {
    MatchCounts writer;
    MatchCounts reader;
    bool operator==(const MatchStamp&) const = default;
  };

  Endpoints endpoints_;
  std::string client_id_;
  std::size_t requests_released_together_;
  std::uint64_t next_id_;
  bool server_seen_ = false;
  MatchStamp seen_at_{};
  Publisher publisher_;
  Subscriber subscriber_;
  Topic<Req> request_topic_;
  Topic<Resp> reply_topic_;
  Writer<Req> writer_;
  Reader<Resp> reader_;
  Sample<Req> finished_key_;                 ///< key of a finished request, to unregister it
  std::vector<std::uint64_t> finished_ids_;  ///< finished requests still registered
  std::mutex reply_mutex_;  ///< what follows, between the delivering thread and the caller
  std::condition_variable reply_arrived_;
  std::uint64_t awaited_id_ = 0;  ///< request id of the call in progress, 0 between calls
  bool arrived_ = false;
  bool servers_changed_ = false;  ///< a reply writer came, went or changed liveliness
  SampleBuffer<Resp> buffer_{8};
  Sample<Resp> arrived_reply_;
  dds_sample_info_t arrived_info_{};
  dds_sample_info_t reply_info_{};  ///< the caller's copy of arrived_info_
};

struct ServerOptions {
  std::size_t cache_per_client = 16;  ///< replies kept per client for repeated requests
  std::size_t max_clients = 256;      ///< clients kept in the cache, least recently seen evicted
  /// Bytes of all cached replies (reply_bytes), the oldest evicted beyond it; a repeat of an
  /// evicted request is handled as a new one.
  std::size_t cache_bytes = std::size_t{64} << 20;
  dds_duration_t reply_match_timeout = DDS_SECS(1);  ///< wait for the requester's reply reader [ns]
  /// Throws UsageError unless the sizes are >= 1 and the timeout >= 0.
  void validate() const;
};

struct ServerStats {
  std::uint64_t handled = 0;           ///< new requests passed on
  std::uint64_t repeats_answered = 0;  ///< repeated requests answered from the cache
  std::uint64_t repeats_pending = 0;   ///< repeated requests dropped while the first is in progress
  /// Cached replies dropped to keep ServerOptions::cache_bytes.
  std::uint64_t evicted_for_bytes = 0;
};

/// Memory a cached reply holds: the sample and, for replies with an unbounded `points` sequence
/// (the only heap part of the contract's replies: strings are bounded, inline), its buffer [bytes].
template <Keyed Resp>
std::size_t reply_bytes(const Resp& reply) noexcept {
  std::size_t bytes = sizeof reply;
  if constexpr (requires { reply.points._length; })
    bytes += std::size_t{reply.points._length} * sizeof *reply.points._buffer;
  return bytes;
}

/// Server side: takes requests, answers a repeated (client_id, id) from a per-client cache without
/// running the handler again, waits (bounded) until the requester's reply reader is matched before
/// replying. A reply's instance ends at its client's next request or when its request's instance
/// ends (the requester unregistered it, or its writer is gone), and a repeat writes the cached
/// reply again. So a reader holds about one reply instance per client, and a requester of any
/// vendor at its default resource limits (Fast DDS: 10 instances per reader) gets every answer
/// (idl/README.md, "Instance lifecycle"). Requests are taken either by a thread of the
/// caller (serve, take_new) or, after listen(), on the thread that delivers them, which saves a
/// thread hand-off per request. reply() and reply_or_defer() may be called from any thread.
template <Keyed Req, Keyed Resp>
class Server {
 public:
  using Handler = std::function<void(const Req& request, Resp& reply)>;
  using Accept = std::function<void(Sample<Req>&& request)>;
  /// Says whether this server answers a request at all; a request it declines is neither cached
  /// nor answered (another server answers it, e.g. the claim rule of several planners).
  using Filter = std::function<bool(const Req& request)>;
  /// Told what went wrong while taking requests on the delivering thread (nothing may throw there).
  using ErrorSink = std::function<void(const std::string& what)>;

  Server(const Participant& participant, Endpoints endpoints, ServerOptions options = {})
      : endpoints_((options.validate(), std::move(endpoints))),
        options_(options),
        publisher_(participant, endpoints_.partitions),
        subscriber_(participant, endpoints_.partitions),
        request_topic_(participant, endpoints_.request_topic),
        reply_topic_(participant, endpoints_.reply_topic),
        writer_(publisher_, reply_topic_, writer_qos(Profile::Command)),
        reader_(subscriber_, request_topic_, reader_qos(Profile::Command)) {}
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  /// Stops listening first: no callback runs once the members below the reader are gone.
  ~Server() { stop_listening(); }

  /// Waits up to timeout for requests and answers them: a new one with handler (the reply's key
  /// already set), a repeat from the cache. Returns the number of new requests handled.
  std::size_t serve(const Handler& handler, dds_duration_t timeout) {
    return take_new(
        [&](Sample<Req>&& request) {
          Sample<Resp> answer;
          copy_key(*request, *answer);
          handler(*request, *answer);
          reply(std::move(answer));
        },
        timeout);
  }

  /// For worker pools: waits up to timeout, answers repeats, passes each new request to accept
  /// (which owns it) and expects a reply() for it later. Requests that `wanted` declines (when
  /// given) are dropped before the cache. Returns the number passed on.
  std::size_t take_new(const Accept& accept, dds_duration_t timeout, const Filter& wanted = {}) {
    if (!reader_.wait_for_data(timeout)) return 0;
    return take_pending(accept, wanted, [](const auto& step) { step(); });
  }

  /// From now on, takes requests on the thread that delivers them (see set_data_listener): repeats
  /// are answered there, new requests passed to accept, which must not block (queue the work, or
  /// answer with reply_or_defer). Exceptions from accept or wanted go to on_error. Replaces an
  /// earlier listen(); do not mix with serve/take_new.
  void listen(Accept accept, Filter wanted = {}, ErrorSink on_error = {}) {
    stop_listening();
    listening_ = Listening{std::move(accept), std::move(wanted), std::move(on_error)};
    set_data_listener(reader_.handle(), &Server::on_data_available, this,
                      "listen to '" + endpoints_.request_topic + "'");
    take_on_listener();  // requests that arrived before the listener was set
  }
  /// Stops listen(); returns once a callback in progress has ended. Not from inside accept.
  void stop_listening() noexcept { clear_listener(reader_.handle(), this); }

  /// Sends the reply to the request with its key and caches it; its instance ends at the client's
  /// next request or with the request's (at once when that ended already). Thread-safe.
  void reply(Sample<Resp>&& answer) {
    const std::string client{view(answer->client_id)};
    const std::uint64_t id = request_id_of(*answer);
    std::optional<ParticipantKey> requester;
    {
      std::scoped_lock lock(mutex_);
      if (Entry* entry = find(client, id)) {
        requester = entry->requester;
        entry->state = EntryState::Sending;
      }
    }
    if (requester) wait_for_reply_reader(*requester);
    writer_.write_or_throw(*answer, Send::WithNext);
    std::scoped_lock lock(mutex_);
    Entry* entry = find(client, id);
    if (entry == nullptr ||
        entry->request_ended) {  // evicted while pending, or the requester gave up
      static_cast<void>(writer_.unregister(*answer));
      if (entry == nullptr) return;
    } else {
      if (entry->state == EntryState::RepeatedWhileSending)
        writer_.write_or_throw(*answer, Send::WithNext);
      writer_.flush();
      entry->registered = true;
    }
    entry->state = EntryState::Answered;
    entry->bytes = reply_bytes(*answer);
    entry->reply = std::move(answer);
    cached_bytes_ += entry->bytes;
    keep_cache_bytes();
  }

  /// Replies now when the requester's reply reader is known (or the requester is not), else keeps
  /// the reply for send_deferred(): never waits, for the delivering thread. True when sent now.
  bool reply_or_defer(Sample<Resp>&& answer) {
    std::optional<ParticipantKey> requester;
    {
      std::scoped_lock lock(mutex_);
      if (Entry* entry = find(std::string(view(answer->client_id)), request_id_of(*answer))) {
        requester = entry->requester;
      }
    }
    if (!requester || reply_reader_known(*requester)) {
      reply(std::move(answer));
      return true;
    }
    {
      std::scoped_lock lock(mutex_);
      deferred_.push_back(std::move(answer));
    }
    deferred_ready_.notify_one();
    return false;
  }

  /// Waits up to timeout for replies that reply_or_defer() kept and sends them, each after a
  /// bounded wait for its requester's reader (reply()). Returns the number sent.
  std::size_t send_deferred(dds_duration_t timeout) {
    std::vector<Sample<Resp>> ready;
    {
      std::unique_lock lock(mutex_);
      const auto kept_or_woken = [&] { return !deferred_.empty() || woken_; };
      if (timeout == DDS_INFINITY) {
        deferred_ready_.wait(lock, kept_or_woken);
      } else {
        deferred_ready_.wait_for(lock, std::chrono::nanoseconds(timeout), kept_or_woken);
      }
      woken_ = false;
      ready.swap(deferred_);
    }
    for (Sample<Resp>& answer : ready) reply(std::move(answer));
    return ready.size();
  }

  /// Wakes a thread blocked in serve/take_new/send_deferred (e.g. on shutdown).
  void wake() noexcept {
    reader_.wake();
    {
      std::scoped_lock lock(mutex_);
      woken_ = true;
    }
    deferred_ready_.notify_all();
  }
  ServerStats stats() const {
    std::scoped_lock lock(mutex_);
    return stats_;
  }
  /// Bytes of the replies in the cache (reply_bytes), at most ServerOptions::cache_bytes.
  std::size_t cached_bytes() const {
    std::scoped_lock lock(mutex_);
    return cached_bytes_;
  }
  const Writer<Resp>& writer() const noexcept { return writer_; }

 private:
  struct Listening {
    Accept accept;
    Filter wanted;
    ErrorSink on_error;
  };

  static void on_data_available(dds_entity_t, void* server) noexcept {
    const CycloneCall call(server);
    static_cast<Server*>(server)->take_on_listener();
  }
  /// Each request on its own: an exception is reported and the other requests taken with it go on.
  void take_on_listener() noexcept {
    const auto reporting = [this](const auto& step) noexcept {
      try {
        step();
      } catch (const std::exception& error) {
        report(error.what());
      } catch (...) {
        report("unknown exception");
      }
    };
    reporting([&] { take_pending(listening_.accept, listening_.wanted, reporting); });
  }
  void report(const std::string& what) noexcept {
    try {
      if (listening_.on_error)
        listening_.on_error("taking requests on '" + endpoints_.request_topic + "': " + what);
    } catch (...) {  // the delivering thread must not see an exception
    }
  }

  /// Answers the repeats among the requests held and passes the new ones to accept; each request is
  /// handled inside guard(step), which lets an exception through (take_new) or reports it (listen).
  template <class Guard>
  std::size_t take_pending(const Accept& accept, const Filter& wanted, const Guard& guard) {
    std::scoped_lock taking(take_mutex_);
    std::size_t passed = 0;
    bool released = false;
    while (reader_.take(buffer_).count > 0) {
      for (std::size_t i = 0; i < buffer_.size(); ++i) {
        if (!buffer_.valid(i)) {
          if (buffer_.info(i).instance_state != DDS_IST_ALIVE) released |= release(buffer_[i]);
          continue;
        }
        guard([&] {
          if ((!wanted || wanted(buffer_[i])) && admit(buffer_[i], buffer_.info(i))) {
            Sample<Req> request;
            request.swap(buffer_[i]);
            ++passed;
            const std::string client{view(request->client_id)};
            const std::uint64_t id = request_id_of(*request);
            try {
              accept(std::move(request));
            } catch (...) {
              forget(client, id);  // not pending any more: a retry runs it again
              throw;
            }
          }
        });
      }
    }
    bool queued = false;
    {
      std::scoped_lock lock(mutex_);
      queued = std::exchange(release_queued_, false);
    }
    if (released || queued) writer_.flush();
    return passed;
  }

  /// The instance of a request ended (its writer unregistered it once answered, or is gone): the
  /// reply's instance ends too, now if it was written (queued with the next write) or when it is.
  /// True when an unregistration was queued.
  bool release(const Req& request) {
    std::scoped_lock lock(mutex_);
    if (Entry* entry = find(std::string(view(request.client_id)), request_id_of(request))) {
      if (entry->state != EntryState::Answered) {
        entry->request_ended = true;
      } else {
        end_instance(*entry);
      }
      return false;  // end_instance queued it
    }
    copy_key(request, *released_key_);  // a reply never written (declined) is no instance: a no-op
    return writer_.unregister(*released_key_, Send::WithNext) == Retcode::Ok;
  }

  enum class EntryState { Pending, Sending, RepeatedWhileSending, Answered };
  struct Entry {
    std::uint64_t id = 0;
    std::optional<ParticipantKey> requester;
    EntryState state = EntryState::Pending;
    Sample<Resp> reply;
    std::uint64_t admitted = 0;  ///< clock_ when admitted: the oldest go first
    std::size_t bytes = 0;       ///< reply_bytes of reply once answered
    bool request_ended = false;  ///< the request's instance ended before the reply was written
    bool registered = false;     ///< the reply's instance is registered (written, not yet ended)
  };
  struct ClientEntries {
    std::deque<Entry> entries;
    std::uint64_t last_seen = 0;
  };

  /// Queues the unregistration of a cached reply's instance (sent at the end of the take or with
  /// the next reply). Under mutex_.
  void end_instance(Entry& entry) {
    if (!entry.registered) return;
    static_cast<void>(writer_.unregister(*entry.reply, Send::WithNext));
    entry.registered = false;
    release_queued_ = true;
  }

  Entry* find(const std::string& client, std::uint64_t id) {
    const auto it = clients_.find(client);
    if (it == clients_.end()) return nullptr;
    for (Entry& entry : it->second.entries) {
      if (entry.id == id) return &entry;
    }
    return nullptr;
  }

  void forget(const std::string& client, std::uint64_t id) {
    std::scoped_lock lock(mutex_);
    const auto it = clients_.find(client);
    if (it != clients_.end())
      std::erase_if(it->second.entries, [&](const Entry& entry) { return entry.id == id; });
  }

  /// True for a new request (now pending); a repeat is answered from the cache or dropped.
  bool admit(const Req& request, const dds_sample_info_t& info) {
    std::scoped_lock lock(mutex_);
    const std::string client{view(request.client_id)};
    const std::uint64_t id = request_id_of(request);
    if (Entry* entry = find(client, id)) {
      if (entry->state == EntryState::Answered) {
        writer_.write_or_throw(
            *entry->reply);  // its instance again, until the request's ends again
        entry->registered = true;
        ++stats_.repeats_answered;
      } else if (entry->state == EntryState::Pending) {
        ++stats_.repeats_pending;  // the reply to come answers it
      } else {
        // The reply is being written and may already have reached the requester, which asks again
        // for it: written once more when cached.
        entry->state = EntryState::RepeatedWhileSending;
        ++stats_.repeats_answered;
      }
      clients_[client].last_seen = ++clock_;
      return false;
    }
    ClientEntries& entries = clients_[client];
    entries.last_seen = ++clock_;
    // A new request: the client has taken its earlier replies (calls of one client_id follow each
    // other), whose instances end now even if its unregistrations never reach us (Cyclone cannot
    // read the key of Fast DDS's unregistration, which carries only the key hash).
    for (Entry& earlier : entries.entries) {
      if (earlier.state == EntryState::Answered) end_instance(earlier);
    }
    entries.entries.push_back(Entry{id,
                                    requester_of(info.publication_handle),
                                    EntryState::Pending,
                                    {},
                                    clock_,
                                    0,
                                    false,
                                    false});
    while (entries.entries.size() > options_.cache_per_client) {
      cached_bytes_ -= entries.entries.front().bytes;
      entries.entries.pop_front();
    }
    if (clients_.size() > options_.max_clients) evict_least_recent();
    ++stats_.handled;
    return true;
  }

  /// Participant of a request writer, looked up in discovery data once per writer.
  std::optional<ParticipantKey> requester_of(dds_instance_handle_t publication) {
    for (const auto& [handle, key] : requesters_) {
      if (handle == publication) return key;
    }
    const auto key = publisher_participant(reader_.handle(), publication);
    if (key) {
      if (requesters_.size() >= options_.max_clients) requesters_.erase(requesters_.begin());
      requesters_.emplace_back(publication, *key);
    }
    return key;
  }

  void evict_least_recent() {
    auto oldest = std::min_element(
        clients_.begin(), clients_.end(),
        [](const auto& a, const auto& b) { return a.second.last_seen < b.second.last_seen; });
    for (Entry& entry : oldest->second.entries) {
      cached_bytes_ -= entry.bytes;
      end_instance(entry);
    }
    clients_.erase(oldest);
  }

  /// Drops the oldest cached replies, of any client, until they fit in ServerOptions::cache_bytes
  /// (one pass over the cache per reply dropped: they are few next to the replies kept).
  void keep_cache_bytes() {
    while (cached_bytes_ > options_.cache_bytes) {
      ClientEntries* owner = nullptr;
      std::size_t oldest = 0;
      for (auto& [client, entries] : clients_) {
        for (std::size_t i = 0; i < entries.entries.size(); ++i) {
          const Entry& entry = entries.entries[i];
          if (entry.bytes > 0 &&
              (owner == nullptr || entry.admitted < owner->entries[oldest].admitted)) {
            owner = &entries;
            oldest = i;
          }
        }
      }
      cached_bytes_ -= owner->entries[oldest].bytes;
      end_instance(owner->entries[oldest]);
      owner->entries.erase(owner->entries.begin() + static_cast<std::ptrdiff_t>(oldest));
      ++stats_.evicted_for_bytes;
    }
  }

  /// True when the requester's reply reader is matched with our writer (one look at discovery data
  /// when it is not among the readers already known).
  bool reply_reader_known(const ParticipantKey& requester) {
    {
      std::scoped_lock lock(mutex_);
      if (contains(known_readers_, requester)) return true;
    }
    std::vector<ParticipantKey> readers = reader_participants(writer_.handle());
    const bool known = contains(readers, requester);
    std::scoped_lock lock(mutex_);
    known_readers_ = std::move(readers);
    return known;
  }

  /// Cyclone delivers only to readers matched when writing: wait (bounded) for the requester's.
  void wait_for_reply_reader(const ParticipantKey& requester) {
    detail::wait_until([&] { return reply_reader_known(requester); }, options_.reply_match_timeout);
  }

  Endpoints endpoints_;
  ServerOptions options_;
  Publisher publisher_;
  Subscriber subscriber_;
  Topic<Req> request_topic_;
  Topic<Resp> reply_topic_;
  Writer<Resp> writer_;
  Reader<Req> reader_;
  std::mutex take_mutex_;  ///< buffer_ and listening_ between the delivering thread and the others
  SampleBuffer<Req> buffer_{8};
  Listening listening_;
  mutable std::mutex mutex_;
  std::condition_variable deferred_ready_;
  std::vector<Sample<Resp>>
      deferred_;  ///< replies waiting for their requester's reader (reply_or_defer)
  bool woken_ = false;
  std::map<std::string, ClientEntries, std::less<>> clients_;
  std::vector<ParticipantKey> known_readers_;
  std::size_t cached_bytes_ = 0;  ///< sum of the cached entries' bytes
  Sample<Resp> released_key_;     ///< key of a reply whose instance release() ends
  bool release_queued_ = false;   ///< end_instance() queued an unregistration to flush
  std::vector<std::pair<dds_instance_handle_t, ParticipantKey>> requesters_;
  std::uint64_t clock_ = 0;
  ServerStats stats_;
};

}  // namespace fivebar::dds
