#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_support.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"

namespace fivebar::dds {
namespace {

using PlanClient = Client<fivebar_PlanRequest, fivebar_PlanResponse>;
using PlanServer = Server<fivebar_PlanRequest, fivebar_PlanResponse>;

const Endpoints kPlan{fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}};
constexpr dds_duration_t kWait = DDS_SECS(5);

/// A planner stand-in on its own participant and thread: answers duration = goal.x with `points`
/// points (the last at goal.x), counts handler runs.
class EchoServer {
 public:
  explicit EchoServer(dds_domainid_t domain, ServerOptions options = {}, std::uint32_t points = 2)
      : points_(points),
        participant_(domain),
        server_(participant_, kPlan, options),
        thread_([this] { run(); }) {}
  ~EchoServer() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    server_.wake();
    thread_.join();
  }
  int runs() const { return runs_; }
  PlanServer& server() { return server_; }
  Participant& participant() { return participant_; }

 private:
  void run() {
    while (!stop_) {
      server_.serve(
          [this](const fivebar_PlanRequest& request, fivebar_PlanResponse& reply) {
            ++runs_;
            reply.status = fivebar_PLAN_OK;
            reply.duration = request.goal.x;
            resize(reply.points, points_);
            reply.points._buffer[points_ - 1].time_from_start = request.goal.x;
          },
          DDS_MSECS(100));
    }
  }

  std::uint32_t points_;
  Participant participant_;
  PlanServer server_;
  std::atomic<bool> stop_{false};
  std::atomic<int> runs_{0};
  std::thread thread_;
};

TEST(DdsRequestReply, EachReplyReachesOnlyItsClient) {
  EchoServer echo(test::domain(20));
  Participant participant(test::domain(20));
  PlanClient alice(participant, kPlan, "alice");
  PlanClient bob(participant, kPlan, "bob");
  ASSERT_TRUE(alice.wait_for_server(kWait));
  ASSERT_TRUE(bob.wait_for_server(kWait));
  for (int i = 1; i <= 20; ++i) {
    fivebar_PlanRequest a{};
    a.goal.x = i;
    fivebar_PlanRequest b{};
    b.goal.x = -i;
    Sample<fivebar_PlanResponse> reply_a;
    Sample<fivebar_PlanResponse> reply_b;
    // Both requests in flight before either reply is taken: each reader sees the other's reply too.
    std::thread other([&] { EXPECT_TRUE(bob.call(b, reply_b).ok()); });
    const CallResult result = alice.call(a, reply_a);
    other.join();
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_EQ(view(reply_a->client_id), "alice");
    EXPECT_EQ(reply_a->request_id, a.request_id);
    EXPECT_EQ(reply_a->duration, i);
    ASSERT_EQ(reply_a->points._length, 2u);
    EXPECT_EQ(reply_a->points._buffer[1].time_from_start, i);
    EXPECT_EQ(view(reply_b->client_id), "bob");
    EXPECT_EQ(reply_b->duration, -i);
  }
  EXPECT_EQ(echo.runs(), 40);
}

TEST(DdsRequestReply, RepeatedRequestIsAnsweredFromTheCache) {
  EchoServer echo(test::domain(21));
  Participant participant(test::domain(21));
  PlanClient client(participant, kPlan, "retrying");
  fivebar_PlanRequest request{};
  request.goal.x = 0.5;
  Sample<fivebar_PlanResponse> first;
  ASSERT_TRUE(client.call(request, first).ok());
  const std::uint64_t id = request.request_id;
  ASSERT_NE(id, 0u);
  // The same id again (a retry after a lost reply): answered, and the handler does not run again.
  Sample<fivebar_PlanResponse> second;
  const CallResult result = client.call(request, second);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(request.request_id, id);
  EXPECT_EQ(second->request_id, id);
  EXPECT_EQ(second->duration, 0.5);
  EXPECT_EQ(echo.runs(), 1);
  EXPECT_EQ(echo.server().stats().repeats_answered, 1u);
  EXPECT_EQ(echo.server().stats().handled, 1u);
  // A new id runs the handler.
  request.request_id = 0;
  ASSERT_TRUE(client.call(request, second).ok());
  EXPECT_NE(request.request_id, id);
  EXPECT_EQ(echo.runs(), 2);
}

TEST(DdsRequestReply, CacheForgetsTheOldestRepliesOfAClient) {
  ServerOptions options;
  options.cache_per_client = 2;
  EchoServer echo(test::domain(22), options);
  Participant participant(test::domain(22));
  PlanClient client(participant, kPlan);
  std::uint64_t ids[3] = {};
  for (auto& id : ids) {
    fivebar_PlanRequest request{};
    Sample<fivebar_PlanResponse> reply;
    ASSERT_TRUE(client.call(request, reply).ok());
    id = request.request_id;
  }
  fivebar_PlanRequest oldest{};
  oldest.request_id = ids[0];
  Sample<fivebar_PlanResponse> reply;
  ASSERT_TRUE(client.call(oldest, reply).ok());
  EXPECT_EQ(echo.runs(), 4);  // evicted: planned again
  fivebar_PlanRequest newest{};
  newest.request_id = ids[2];
  ASSERT_TRUE(client.call(newest, reply).ok());
  EXPECT_EQ(echo.runs(), 4);  // still cached
}

// The reply cache was bounded in replies only (16 per client, 256 clients): replies of 829,496
// points grew plannerd by gigabytes (issue 18). It is bounded in bytes, the oldest reply of any
// client dropped first, and a repeat of a dropped request is handled again.
TEST(DdsRequestReply, TheReplyCacheStaysWithinItsBytesWithManyClientsAndLargeReplies) {
  constexpr std::uint32_t kPoints = 10'000;  // 720 KB a reply
  ServerOptions options;
  options.cache_bytes = std::size_t{2} << 20;           // room for two replies
  EchoServer echo(test::domain(36), options, kPoints);  // domain 186
  Participant participant(test::domain(36));
  std::vector<std::unique_ptr<PlanClient>> clients;
  for (int i = 0; i < 6; ++i) clients.push_back(std::make_unique<PlanClient>(participant, kPlan));
  std::vector<std::pair<PlanClient*, std::uint64_t>> calls;
  Sample<fivebar_PlanResponse> reply;
  for (int round = 0; round < 2; ++round) {
    for (auto& client : clients) {
      fivebar_PlanRequest request{};
      ASSERT_TRUE(client->call(request, reply).ok());
      ASSERT_EQ(reply->points._length, kPoints);
      calls.emplace_back(client.get(), request.request_id);
      EXPECT_LE(echo.server().cached_bytes(), options.cache_bytes);
    }
  }
  EXPECT_GE(echo.server().cached_bytes(), reply_bytes(*reply)) << "the newest reply is cached";
  // Two replies fit; the last one may still be on its way into the cache.
  EXPECT_GE(echo.server().stats().evicted_for_bytes, calls.size() - 3);
  const auto repeat = [&](const std::pair<PlanClient*, std::uint64_t>& call) {
    fivebar_PlanRequest request{};
    request.request_id = call.second;
    EXPECT_TRUE(call.first->call(request, reply).ok());
    EXPECT_EQ(reply->request_id, call.second);
  };
  const int runs = echo.runs();
  repeat(calls.front());
  EXPECT_EQ(echo.runs(), runs + 1) << "the oldest reply was dropped: handled again";
  repeat(calls.back());
  EXPECT_EQ(echo.runs(), runs + 1) << "the newest reply is answered from the cache";
  EXPECT_LE(echo.server().cached_bytes(), options.cache_bytes);
}

// A client waiting on a server that died waited for its attempt timeout (15 s in the CLI) although
// another server was there within a second (issue 18): a change of the servers resends the request.
TEST(DdsRequestReply, ACallWhoseServerGoesIsAnsweredByTheNextServerBeforeItsAttemptTimeout) {
  Participant participant(test::domain(37));  // domain 187
  PlanClient client(participant, kPlan, "patient");
  auto mute_side = std::make_unique<Participant>(test::domain(37));
  auto mute = std::make_unique<PlanServer>(*mute_side, kPlan);  // takes requests, answers none
  ASSERT_TRUE(client.wait_for_server(kWait));
  fivebar_PlanRequest request{};
  Sample<fivebar_PlanResponse> reply;
  CallResult result;
  std::thread calling_thread([&] {
    result = client.call(request, reply, {.attempt_timeout = DDS_SECS(60), .attempts = 1});
  });
  std::size_t taken = 0;
  for (int i = 0; i < 100 && taken == 0; ++i) {
    taken = mute->take_new([](Sample<fivebar_PlanRequest>&&) {}, DDS_MSECS(100));
  }
  ASSERT_EQ(taken, 1u);
  mute.reset();  // the server that had the request goes, its participant with it
  mute_side.reset();
  EchoServer next(test::domain(37));
  calling_thread.join();
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.attempts, 1) << "answered before the attempt timeout";
  EXPECT_GE(result.resends, 1);
  EXPECT_EQ(reply->request_id, request.request_id);
  EXPECT_EQ(next.runs(), 1);
}

/// Watches a topic from outside: whether the instance of (client_id, id) is alive at a reader of
/// its own, i.e. still registered by its writer (waits up to 5 s for the state `alive`).
template <Keyed T>
class InstanceSpy {
 public:
  InstanceSpy(const Participant& participant, const std::string& topic)
      : topic_(participant, topic), reader_(participant, topic_, reader_qos(Profile::Command)) {}
  bool wait_for_writers(std::uint32_t count) { return reader_.wait_for_writers(count, kWait); }
  bool becomes(std::uint64_t id, bool alive) {
    return eventually(id, [&](const dds_sample_info_t& info) {
      return (info.instance_state == DDS_IST_ALIVE) == alive;
    });
  }
  /// True once a sample of id came, whatever its instance's state now (waits up to 5 s).
  bool received(std::uint64_t id) {
    return eventually(id, [](const dds_sample_info_t& info) { return info.valid_data; });
  }

 private:
  template <class Holds>
  bool eventually(std::uint64_t id, const Holds& holds) {
    for (int i = 0; i < 500; ++i) {
      reader_.read(buffer_);
      for (std::size_t k = 0; k < buffer_.size(); ++k) {
        if (request_id_of(buffer_[k]) == id && holds(buffer_.info(k))) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  Topic<T> topic_;
  Reader<T> reader_;
  SampleBuffer<T> buffer_{64};
};

// Fast DDS's default resource limits hold 10 instances per reader and per writer, and every request
// and reply is an instance of its own: a server that kept 16 replies per client registered, and a
// client that kept 16 finished requests, left a Fast DDS peer at its defaults silent from call 11.
TEST(DdsRequestReply, ReplyInstancesEndWithTheirRequestsWhichEndInBatchesOfThree) {
  EchoServer echo(test::domain(73));  // domain 223
  Participant participant(test::domain(73));
  InstanceSpy<fivebar_PlanRequest> requests(participant, kPlan.request_topic);
  InstanceSpy<fivebar_PlanResponse> replies(participant, kPlan.reply_topic);
  PlanClient client(participant, kPlan, "instances");
  ASSERT_TRUE(requests.wait_for_writers(1));
  ASSERT_TRUE(replies.wait_for_writers(1));
  std::vector<std::uint64_t> ids;
  Sample<fivebar_PlanResponse> reply;
  for (int i = 0; i < 5; ++i) {
    fivebar_PlanRequest request{};
    ASSERT_TRUE(client.call(request, reply).ok());
    ids.push_back(request.request_id);
  }
  // Requests 1 to 3 were unregistered with request 4; 4 and 5 wait for the next batch. Each reply
  // ended with the client's next request (or its own request's end, whichever came first).
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_TRUE(requests.becomes(ids[i], i >= 3)) << "request " << i + 1;
    EXPECT_TRUE(replies.becomes(ids[i], i == 4)) << "reply " << i + 1;
  }
  EXPECT_EQ(PlanClient::kRequestsReleasedTogether + 1, 4u)
      << "at most 4 requests of a client registered";
  // A repeat of a released reply writes the cached reply again: a new instance, ended with the
  // repeated request's.
  fivebar_PlanRequest repeat{};
  repeat.request_id = ids[0];
  ASSERT_TRUE(client.call(repeat, reply).ok());
  EXPECT_EQ(reply->request_id, ids[0]);
  EXPECT_EQ(echo.server().stats().repeats_answered, 1u);
  EXPECT_EQ(echo.runs(), 5);
  EXPECT_TRUE(replies.becomes(ids[0], true));
  fivebar_PlanRequest next{};
  ASSERT_TRUE(client.call(next, reply).ok());  // releases requests 4, 5 and the repeat
  EXPECT_TRUE(replies.becomes(ids[0], false));
  EXPECT_TRUE(replies.becomes(ids[4], false));
  EXPECT_THROW(PlanClient(participant, kPlan, "no-batch", 0), UsageError);
}

/// A server that keeps one reply per client, served by hand from the test's thread (take_new,
/// reply), with a participant for its clients and a spy on the replies.
class HandServed {
 public:
  explicit HandServed(int test_index)
      : server_side_(test::domain(test_index)),
        server_(server_side_, kPlan, ServerOptions{.cache_per_client = 1}),
        client_side_(test::domain(test_index)),
        replies_(client_side_, kPlan.reply_topic) {}
  const Participant& client_side() const { return client_side_; }
  PlanServer& server() { return server_; }
  InstanceSpy<fivebar_PlanResponse>& replies() { return replies_; }
  /// Takes requests until `count` have been taken in all; false when they do not come.
  bool take_until(std::size_t count) {
    for (int i = 0; i < 200 && taken_.size() < count; ++i) {
      server_.take_new(
          [&](Sample<fivebar_PlanRequest>&& request) { taken_.push_back(std::move(request)); },
          DDS_MSECS(100));
    }
    return taken_.size() == count;
  }
  std::uint64_t id(std::size_t i) const { return taken_[i]->request_id; }
  /// Replies to the i-th request taken.
  void answer(std::size_t i) {
    Sample<fivebar_PlanResponse> reply;
    copy_key(*taken_[i], *reply);
    server_.reply(std::move(reply));
  }

 private:
  Participant server_side_;
  PlanServer server_;
  Participant client_side_;
  InstanceSpy<fivebar_PlanResponse> replies_;
  std::vector<Sample<fivebar_PlanRequest>> taken_;
};

/// Calls of a client from a thread of their own, each expected to succeed.
std::thread calling(PlanClient& client, int calls) {
  return std::thread([&client, calls] {
    for (int i = 0; i < calls; ++i) {
      fivebar_PlanRequest request{};
      Sample<fivebar_PlanResponse> reply;
      EXPECT_TRUE(
          client.call(request, reply, {.attempt_timeout = DDS_SECS(20), .attempts = 1}).ok());
    }
  });
}

TEST(DdsRequestReply, AReplyEvictedWhilePendingIsSentAndThenUnregistered) {
  HandServed served(74);  // domain 224
  ASSERT_TRUE(served.replies().wait_for_writers(1));
  // Two requests of one client_id in flight: admitting the second evicts the first, still pending.
  PlanClient first(served.client_side(), kPlan, "twin");
  PlanClient second(served.client_side(), kPlan, "twin");
  std::thread first_calls = calling(first, 1);
  std::thread second_calls = calling(second, 1);
  ASSERT_TRUE(served.take_until(2));
  served.answer(0);
  served.answer(1);
  first_calls.join();
  second_calls.join();
  EXPECT_TRUE(served.replies().becomes(served.id(0), false)) << "sent, not cached, unregistered";
  EXPECT_TRUE(served.replies().becomes(served.id(1), true))
      << "cached, registered while its request is";
  EXPECT_EQ(served.server().stats().handled, 2u);
}

// Replies are taken by the client's listener as they arrive: one that comes after its call timed
// out, while the next call waits, must be dropped and not returned for the next request.
TEST(DdsRequestReply, AReplyThatComesAfterItsCallTimedOutIsNotTheNextCallsReply) {
  HandServed served(34);  // domain 184
  ASSERT_TRUE(served.replies().wait_for_writers(1));
  PlanClient client(served.client_side(), kPlan, "impatient");
  fivebar_PlanRequest first{};
  Sample<fivebar_PlanResponse> reply;
  EXPECT_EQ(client.call(first, reply, {.attempt_timeout = DDS_MSECS(300), .attempts = 1}).status,
            CallStatus::Timeout);
  fivebar_PlanRequest second{};
  CallResult second_result;
  std::atomic<bool> returned{false};
  std::thread waiting([&] {
    second_result = client.call(second, reply, {.attempt_timeout = DDS_SECS(20), .attempts = 1});
    returned = true;
  });
  ASSERT_TRUE(served.take_until(2));  // the second call waits now
  served.answer(0);                   // late
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(returned) << "the second call returned the first call's reply";
  served.answer(1);
  waiting.join();
  ASSERT_TRUE(second_result.ok()) << second_result.message;
  EXPECT_EQ(reply->request_id, served.id(1));
  EXPECT_NE(served.id(0), served.id(1));
}

TEST(DdsRequestReply, NoServerGivesNoServerAndASilentServerATimeout) {
  Participant participant(test::domain(23));
  PlanClient client(participant, kPlan, "lonely");
  fivebar_PlanRequest request{};
  Sample<fivebar_PlanResponse> reply;
  CallOptions options;
  options.match_timeout = DDS_MSECS(300);
  options.attempt_timeout = DDS_MSECS(100);
  options.attempts = 2;
  CallResult result = client.call(request, reply, options);
  EXPECT_EQ(result.status, CallStatus::NoServer);
  EXPECT_EQ(result.attempts, 0);
  EXPECT_NE(result.message.find("fivebar/plan_request"), std::string::npos) << result.message;

  // A server that is matched but never serves: every attempt times out, with the same id.
  Participant server_side(test::domain(23));
  PlanServer silent(server_side, kPlan);
  ASSERT_TRUE(client.wait_for_server(kWait));
  request.request_id = 0;
  result = client.call(request, reply, options);
  EXPECT_EQ(result.status, CallStatus::Timeout);
  EXPECT_EQ(result.attempts, 2);
  EXPECT_NE(result.message.find("2 attempt(s)"), std::string::npos) << result.message;
  // Both sends carried one id: the server sees one new request and one repeat still pending.
  std::size_t taken = 0;
  silent.take_new(
      [&](Sample<fivebar_PlanRequest>&& r) {
        ++taken;
        EXPECT_EQ(r->request_id, request.request_id);
      },
      DDS_MSECS(500));
  EXPECT_EQ(taken, 1u);
}

TEST(DdsRequestReply, A_ReaderThatIsNotAServerDoesNotCountAsMatched) {
  Participant participant(test::domain(24));
  PlanClient client(participant, kPlan);
  // A logger-like participant reads requests but never writes replies.
  Participant logger(test::domain(24));
  Topic<fivebar_PlanRequest> topic(logger, kPlan.request_topic);
  Reader<fivebar_PlanRequest> recorder(logger, topic, reader_qos(Profile::Command));
  ASSERT_TRUE(recorder.wait_for_writers(1, kWait));
  EXPECT_FALSE(client.wait_for_server(DDS_MSECS(300)));
}

TEST(DdsRequestReply, ClientLearnsQuicklyThatTheServerIsGone) {
  Participant participant(test::domain(25));
  PlanClient client(participant, kPlan);
  std::optional<EchoServer> echo;
  echo.emplace(test::domain(25));
  ASSERT_TRUE(client.wait_for_server(kWait));
  ASSERT_TRUE(detail::wait_until([&] { return client.server_alive(); }, kWait));
  const auto gone_at = std::chrono::steady_clock::now();
  echo.reset();  // deletes the server's participant
  // Generous bound: the design asks for about a second; this only proves the event arrives.
  EXPECT_TRUE(detail::wait_until([&] { return !client.server_alive(); }, DDS_SECS(5)));
  EXPECT_LT(std::chrono::steady_clock::now() - gone_at, std::chrono::seconds(5));
  fivebar_PlanRequest request{};
  Sample<fivebar_PlanResponse> reply;
  CallOptions options;
  options.match_timeout = DDS_MSECS(200);
  EXPECT_EQ(client.call(request, reply, options).status, CallStatus::NoServer);
}

TEST(DdsRequestReply, BadClientAndOptionsAreRejected) {
  Participant participant(test::domain(26));
  EXPECT_THROW(PlanClient(participant, kPlan, std::string(65, 'x')), UsageError);
  EXPECT_THROW(PlanClient(participant, kPlan, ""), UsageError);
  PlanClient client(participant, kPlan);
  EXPECT_LE(client.client_id().size(), 64u);
  fivebar_PlanRequest request{};
  Sample<fivebar_PlanResponse> reply;
  CallOptions options;
  options.attempts = 0;
  EXPECT_THROW(client.call(request, reply, options), UsageError);
  ServerOptions server_options;
  server_options.cache_per_client = 0;
  EXPECT_THROW(PlanServer(participant, kPlan, server_options), UsageError);
}

TEST(DdsRequestReply, WorkerThreadsReplyToRequestsTakenElsewhere) {
  Participant server_side(test::domain(28));
  PlanServer server(server_side, kPlan);
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<Sample<fivebar_PlanRequest>> queue;
  std::atomic<bool> stop{false};
  std::thread taker([&] {
    while (!stop) {
      server.take_new(
          [&](Sample<fivebar_PlanRequest>&& request) {
            std::scoped_lock lock(mutex);
            queue.push_back(std::move(request));
            ready.notify_one();
          },
          DDS_MSECS(50));
    }
  });
  std::thread worker([&] {
    std::unique_lock lock(mutex);
    while (!stop) {
      if (!ready.wait_for(lock, std::chrono::milliseconds(50), [&] { return !queue.empty(); }))
        continue;
      Sample<fivebar_PlanRequest> request = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      Sample<fivebar_PlanResponse> reply;
      copy_key(*request, *reply);
      reply->duration = 2.0 * request->goal.x;
      server.reply(std::move(reply));
      lock.lock();
    }
  });
  Participant client_side(test::domain(28));
  PlanClient client(client_side, kPlan);
  for (int i = 1; i <= 10; ++i) {
    fivebar_PlanRequest request{};
    request.goal.x = i;
    Sample<fivebar_PlanResponse> reply;
    const CallResult result = client.call(request, reply);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_EQ(reply->duration, 2.0 * i);
  }
  stop = true;
  server.wake();
  taker.join();
  worker.join();
  EXPECT_EQ(server.stats().handled, 10u);
}

TEST(DdsRequestReply, ExecutionCommandsUseCommandIdAsTheirKey) {
  using ExecClient = Client<fivebar_ExecutionCommand, fivebar_ExecutionAck>;
  using ExecServer = Server<fivebar_ExecutionCommand, fivebar_ExecutionAck>;
  const Endpoints endpoints{
      fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}};
  Participant participant(test::domain(27));
  ExecServer server(participant, endpoints);
  std::atomic<bool> stop{false};
  std::thread serving([&] {
    while (!stop) {
      server.serve([](const fivebar_ExecutionCommand& c,
                      fivebar_ExecutionAck& ack) { ack.accepted = c.preempt; },
                   DDS_MSECS(50));
    }
  });
  ExecClient client(participant, endpoints, "exec-client");
  fivebar_ExecutionCommand command{};
  command.preempt = true;
  Sample<fivebar_ExecutionAck> ack;
  const CallResult result = client.call(command, ack);
  stop = true;
  server.wake();
  serving.join();
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(ack->command_id, command.command_id);
  EXPECT_TRUE(ack->accepted);
}

/// A server on its own participant that takes requests on the delivering thread after listen():
/// accept counts each request and notes its thread, throws for a negative goal.x, else answers at
/// once with reply_or_defer (duration = goal.x); on_error's messages are kept.
class ListeningEcho {
 public:
  explicit ListeningEcho(dds_domainid_t domain, ServerOptions options = {})
      : participant_(domain), server_(participant_, kPlan, options) {}
  void listen(PlanServer::Filter wanted = {}) {
    server_.listen([this](Sample<fivebar_PlanRequest>&& request) { accept(std::move(request)); },
                   std::move(wanted),
                   [this](const std::string& what) {
                     std::scoped_lock lock(mutex_);
                     errors_.push_back(what);
                   });
  }
  PlanServer& server() { return server_; }
  int accepts() const { return accepts_; }
  /// Replies that reply_or_defer kept for send_deferred.
  int deferred() const { return deferred_; }
  std::thread::id accept_thread() const {
    std::scoped_lock lock(mutex_);
    return accept_thread_;
  }
  std::vector<std::string> errors() const {
    std::scoped_lock lock(mutex_);
    return errors_;
  }

 private:
  void accept(Sample<fivebar_PlanRequest>&& request) {
    {
      std::scoped_lock lock(mutex_);
      accept_thread_ = std::this_thread::get_id();
    }
    ++accepts_;
    if (request->goal.x < 0)
      throw std::runtime_error("negative goal " + std::to_string(request->goal.x));
    Sample<fivebar_PlanResponse> reply;
    copy_key(*request, *reply);
    reply->duration = request->goal.x;
    if (!server_.reply_or_defer(std::move(reply))) ++deferred_;
  }

  Participant participant_;
  mutable std::mutex mutex_;
  std::thread::id accept_thread_;
  std::vector<std::string> errors_;
  std::atomic<int> accepts_{0};
  std::atomic<int> deferred_{0};
  PlanServer server_;  // last: gone (and no longer listening) before what accept uses
};

/// Calls with request (a request id of 0 gets a new one); succeeds when the reply is the one to
/// this request (duration = goal.x).
::testing::AssertionResult answered(PlanClient& client, fivebar_PlanRequest& request) {
  Sample<fivebar_PlanResponse> reply;
  const CallResult result = client.call(request, reply);
  if (!result.ok()) return ::testing::AssertionFailure() << result.message;
  if (reply->request_id != request.request_id || reply->duration != request.goal.x) {
    return ::testing::AssertionFailure()
           << "reply " << reply->request_id << " with duration " << reply->duration
           << " to request " << request.request_id << " with goal.x " << request.goal.x;
  }
  return ::testing::AssertionSuccess();
}

/// A call of a new request with goal.x = x, answered.
::testing::AssertionResult echoes(PlanClient& client, double x) {
  fivebar_PlanRequest request{};
  request.goal.x = x;
  return answered(client, request);
}

/// One short attempt, for calls that are expected to time out.
constexpr CallOptions kOnce{.attempt_timeout = DDS_MSECS(200), .attempts = 1};

/// Writes requests of client "plain" with a bare writer: a requester without a reply reader.
class PlainRequester {
 public:
  explicit PlainRequester(const Participant& participant)
      : topic_(participant, kPlan.request_topic),
        writer_(participant, topic_, writer_qos(Profile::Command)) {}
  bool wait_for_server() { return writer_.wait_for_readers(1, kWait); }
  void send(std::uint64_t id, double x) {
    fivebar_PlanRequest request{};
    assign_string(request.client_id, "plain", "client_id");
    request.request_id = id;
    request.goal.x = x;
    writer_.write_or_throw(request);
  }
  /// Ends the instance of request id (the contract's "once answered").
  void unregister(std::uint64_t id) {
    fivebar_PlanRequest request{};
    assign_string(request.client_id, "plain", "client_id");
    request.request_id = id;
    ASSERT_EQ(writer_.unregister(request), Retcode::Ok);
  }

 private:
  Topic<fivebar_PlanRequest> topic_;
  Writer<fivebar_PlanRequest> writer_;
};

TEST(DdsRequestReply, ListeningServerAnswersEachCallOnTheDeliveringThread) {
  ListeningEcho listening(test::domain(14));  // domain 164
  listening.listen();
  Participant participant(test::domain(14));
  PlanClient client(participant, kPlan, "listened");
  // Cyclone delivers a writer's samples to readers of its own process on the writer's thread
  // (remote ones on its receive thread): the calls go from a thread other than the test's.
  std::thread calls([&] {
    for (int i = 1; i <= 10; ++i) EXPECT_TRUE(echoes(client, i));
  });
  calls.join();
  EXPECT_EQ(listening.accepts(), 10);
  EXPECT_EQ(listening.server().stats().handled, 10u);
  EXPECT_EQ(listening.deferred(), 0);
  EXPECT_NE(listening.accept_thread(), std::this_thread::get_id());
}

TEST(DdsRequestReply, ListeningServerAnswersARepeatFromTheCacheWithoutAccept) {
  ListeningEcho listening(test::domain(15));  // domain 165
  listening.listen();
  Participant participant(test::domain(15));
  PlanClient client(participant, kPlan, "repeating");
  fivebar_PlanRequest request{};
  request.goal.x = 0.25;
  ASSERT_TRUE(answered(client, request));
  EXPECT_TRUE(answered(client, request)) << "again with the same request id";
  EXPECT_EQ(listening.accepts(), 1);
  EXPECT_EQ(listening.server().stats().repeats_answered, 1u);
  EXPECT_EQ(listening.server().stats().handled, 1u);
}

TEST(DdsRequestReply, ListeningServerDropsDeclinedRequestsAndServesWantedOnes) {
  ListeningEcho listening(test::domain(16));  // domain 166
  listening.listen([](const fivebar_PlanRequest& request) { return request.goal.x < 100; });
  Participant participant(test::domain(16));
  PlanClient client(participant, kPlan, "declined");
  fivebar_PlanRequest declined{};
  declined.goal.x = 100;
  Sample<fivebar_PlanResponse> reply;
  EXPECT_EQ(client.call(declined, reply, kOnce).status, CallStatus::Timeout);
  EXPECT_EQ(listening.accepts(), 0);
  EXPECT_TRUE(echoes(client, 1.0));
  EXPECT_EQ(listening.accepts(), 1);
  EXPECT_EQ(listening.server().stats().handled, 1u);
}

TEST(DdsRequestReply, ListeningServerReportsEachExceptionOfAcceptAndLosesNoOtherRequest) {
  ListeningEcho listening(test::domain(17));  // domain 167
  Participant participant(test::domain(17));
  PlainRequester plain(participant);
  ASSERT_TRUE(plain.wait_for_server());
  // Waiting before listen(), so taken at once, together: accept throws for each.
  for (std::uint64_t id = 1; id <= 3; ++id) plain.send(id, -static_cast<double>(id));
  listening.listen();
  ASSERT_TRUE(detail::wait_until([&] { return listening.errors().size() >= 3; }, kWait))
      << listening.errors().size() << " error(s) reported";
  for (const std::string& error : listening.errors()) {
    EXPECT_NE(error.find(kPlan.request_topic), std::string::npos) << error;
    EXPECT_NE(error.find("negative goal"), std::string::npos) << error;
  }
  // A request whose accept threw is not left pending: the same id again runs accept again.
  plain.send(1, -1.0);
  EXPECT_TRUE(detail::wait_until([&] { return listening.errors().size() >= 4; }, kWait));
  EXPECT_EQ(listening.server().stats().repeats_pending, 0u);
  PlanClient client(participant, kPlan, "after-errors");
  EXPECT_TRUE(echoes(client, 1.0));
  EXPECT_EQ(listening.accepts(), 5);
}

TEST(DdsRequestReply, StopListeningLeavesRequestsInTheReaderUntilListenAgain) {
  ListeningEcho listening(test::domain(18));  // domain 168
  listening.listen();
  Participant participant(test::domain(18));
  PlanClient client(participant, kPlan, "paused");
  ASSERT_TRUE(echoes(client, 1.0));
  listening.server().stop_listening();
  fivebar_PlanRequest unheard{};
  Sample<fivebar_PlanResponse> reply;
  EXPECT_EQ(client.call(unheard, reply, kOnce).status, CallStatus::Timeout);
  EXPECT_EQ(listening.accepts(), 1);
  // Not taken by the listener: still in the reader for a take by hand.
  std::vector<std::uint64_t> taken;
  listening.server().take_new(
      [&](Sample<fivebar_PlanRequest>&& request) { taken.push_back(request->request_id); }, kWait);
  EXPECT_EQ(taken, std::vector<std::uint64_t>{unheard.request_id});
  listening.listen();
  EXPECT_TRUE(echoes(client, 2.0));
  EXPECT_EQ(listening.accepts(), 2);
}

// The ends of a reply's instance (idl/README.md, "Instance lifecycle"): its request unregistered
// once answered, the client's next request, or the requester gone.
TEST(DdsRequestReply, AReplyInstanceEndsWithItsRequestTheClientsNextRequestOrTheClient) {
  EchoServer echo(test::domain(38));  // domain 188
  auto requester_side = std::make_unique<Participant>(test::domain(38));
  auto plain = std::make_unique<PlainRequester>(*requester_side);
  auto requester_reads =
      std::make_unique<InstanceSpy<fivebar_PlanResponse>>(*requester_side, kPlan.reply_topic);
  Participant spy_side(test::domain(38));
  InstanceSpy<fivebar_PlanResponse> replies(spy_side, kPlan.reply_topic);
  ASSERT_TRUE(plain->wait_for_server());
  ASSERT_TRUE(requester_reads->wait_for_writers(1));
  ASSERT_TRUE(replies.wait_for_writers(1));
  plain->send(1, 0.5);
  EXPECT_TRUE(replies.becomes(1, true)) << "answered";
  plain->unregister(1);
  EXPECT_TRUE(replies.becomes(1, false)) << "ended with its request";
  plain->send(2, 0.5);
  EXPECT_TRUE(replies.becomes(2, true)) << "answered";
  plain->send(3, 0.5);  // the client has taken reply 2 (Fast DDS's unregistrations do not reach us)
  EXPECT_TRUE(replies.becomes(2, false)) << "ended at the client's next request";
  EXPECT_TRUE(replies.becomes(3, true)) << "answered";
  requester_reads.reset();
  plain.reset();  // request 3's writer is gone
  requester_side.reset();
  EXPECT_TRUE(replies.becomes(3, false)) << "ended with its requester";
}

TEST(DdsRequestReply, ReplyOrDeferKeepsRepliesUntilTheRequesterCanReadThem) {
  ListeningEcho listening(test::domain(19),
                          ServerOptions{.reply_match_timeout = DDS_MSECS(50)});  // domain 169
  listening.listen();
  Participant requester_side(test::domain(19));
  PlainRequester plain(requester_side);
  Participant spy_side(test::domain(19));
  InstanceSpy<fivebar_PlanResponse> replies(spy_side, kPlan.reply_topic);
  ASSERT_TRUE(plain.wait_for_server());
  ASSERT_TRUE(replies.wait_for_writers(1));
  plain.send(1, 0.5);
  ASSERT_TRUE(detail::wait_until([&] { return listening.deferred() == 1; }, kWait));
  EXPECT_EQ(listening.server().send_deferred(kWait), 1u);  // after the bounded wait for its reader
  EXPECT_TRUE(replies.received(1)) << "the kept reply was sent";
  // A client's reply reader is matched: answered at once.
  PlanClient client(requester_side, kPlan, "matched");
  EXPECT_TRUE(echoes(client, 1.0));
  EXPECT_EQ(listening.deferred(), 1);
  // Nothing kept: wake() ends a long wait with nothing sent.
  std::size_t sent = 1;
  std::thread waiting([&] { sent = listening.server().send_deferred(DDS_SECS(60)); });
  listening.server().wake();
  waiting.join();
  EXPECT_EQ(sent, 0u);
}

TEST(DdsRequestReply, DestroyingAListeningServerWhileRequestsArriveEndsCleanly) {
  Participant participant(test::domain(29));  // domain 179
  PlanClient client(participant, kPlan, "insistent");
  for (int round = 0; round < 3; ++round) {
    std::optional<ListeningEcho> listening(std::in_place, test::domain(29));
    listening->listen();
    std::atomic<bool> stop{false};
    std::atomic<int> answered{0};
    std::thread calls([&] {
      const CallOptions quick{
          .attempt_timeout = DDS_MSECS(50), .attempts = 1, .match_timeout = DDS_MSECS(50)};
      for (int i = 0; i < 1000 && !stop; ++i) {
        fivebar_PlanRequest request{};
        Sample<fivebar_PlanResponse> reply;
        if (client.call(request, reply, quick).ok()) ++answered;
      }
    });
    EXPECT_TRUE(detail::wait_until([&] { return answered >= 5; }, kWait)) << "round " << round;
    listening.reset();  // while calls go on
    stop = true;
    calls.join();
  }
}

}  // namespace
}  // namespace fivebar::dds
