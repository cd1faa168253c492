#include "foxglove_clients.hpp"

#define ASIO_STANDALONE  // websocketpp on standalone asio (libasio-dev), not Boost
#include <nlohmann/json.hpp>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "fivebar/foxglove/protocol.hpp"

namespace fivebar::bench {
namespace {

using Endpoint = websocketpp::client<websocketpp::config::asio_client>;
using Handle = websocketpp::connection_hdl;

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

template <class T>
T little_endian(const char* bytes) {
  T value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    value |= static_cast<T>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  return value;
}

}  // namespace

struct FoxgloveClients::State {
  Endpoint endpoint;
  std::thread thread;
  std::string topic;
  mutable std::mutex mutex;
  std::vector<double> latencies;  ///< [s], under mutex
  std::atomic<int> receiving{0};  ///< clients that got a first message
  std::vector<bool> first_seen;   ///< per connection index, under mutex

  void receive(std::size_t index, Handle handle, const Endpoint::message_ptr& message) {
    const std::string& payload = message->get_payload();
    if (message->get_opcode() == websocketpp::frame::opcode::text) {
      subscribe(handle, payload);
      return;
    }
    if (payload.size() < foxglove::kMessageDataHeader ||
        static_cast<std::uint8_t>(payload[0]) != foxglove::kMessageDataOpcode) {
      return;
    }
    const auto stamp = little_endian<std::uint64_t>(payload.data() + 5);
    const double latency = 1e-9 * static_cast<double>(wall_ns() - static_cast<std::int64_t>(stamp));
    std::scoped_lock lock(mutex);
    latencies.push_back(latency);
    if (!first_seen[index]) {
      first_seen[index] = true;
      ++receiving;
    }
  }

  /// On the advertise message: a subscription (id 1) to the channel of `topic`.
  void subscribe(Handle handle, const std::string& text) {
    const auto message = nlohmann::json::parse(text, nullptr, false);
    if (!message.is_object() || message.value("op", "") != "advertise") return;
    for (const auto& channel : message.at("channels")) {
      if (channel.value("topic", "") != topic) continue;
      const nlohmann::json request{
          {"op", "subscribe"},
          {"subscriptions", {{{"id", 1}, {"channelId", channel.at("id").get<std::uint32_t>()}}}}};
      websocketpp::lib::error_code ignored;
      endpoint.send(handle, request.dump(), websocketpp::frame::opcode::text, ignored);
    }
  }
};

FoxgloveClients::FoxgloveClients(std::uint16_t port, int clients, const std::string& topic,
                                 double timeout_s)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.topic = topic;
  s.first_seen.assign(static_cast<std::size_t>(clients), false);
  s.endpoint.clear_access_channels(websocketpp::log::alevel::all);
  s.endpoint.clear_error_channels(websocketpp::log::elevel::all);
  s.endpoint.init_asio();
  s.endpoint.start_perpetual();
  for (int i = 0; i < clients; ++i) {
    websocketpp::lib::error_code ec;
    const auto connection = s.endpoint.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (ec) throw std::runtime_error("bench bridge: " + ec.message());
    connection->add_subprotocol(std::string(foxglove::kSubprotocols[0]));
    const auto index = static_cast<std::size_t>(i);
    connection->set_message_handler([&s, index](Handle handle, Endpoint::message_ptr message) {
      s.receive(index, std::move(handle), message);
    });
    s.endpoint.connect(connection);
  }
  s.thread = std::thread([&s] { s.endpoint.run(); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (s.receiving.load() < clients) {
    if (std::chrono::steady_clock::now() > deadline) {
      const int receiving = s.receiving.load();
      stop();
      throw std::runtime_error("bench bridge: " + std::to_string(receiving) + " of " +
                               std::to_string(clients) + " clients received " + topic);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

FoxgloveClients::~FoxgloveClients() {
  stop();
}

void FoxgloveClients::stop() {
  state_->endpoint.stop_perpetual();
  state_->endpoint.stop();
  if (state_->thread.joinable()) state_->thread.join();
}

void FoxgloveClients::clear() {
  std::scoped_lock lock(state_->mutex);
  state_->latencies.clear();
}

std::vector<double> FoxgloveClients::latencies() const {
  std::scoped_lock lock(state_->mutex);
  return state_->latencies;
}

}  // namespace fivebar::bench
