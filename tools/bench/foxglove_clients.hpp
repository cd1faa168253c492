// Foxglove WebSocket clients for `fivebar bench bridge`: n clients of a fivebar-bridge on one asio
// thread, each subscribed to one topic's channel, noting for every Message Data frame how long
// after its timestamp (the DDS source time) it arrived. Kept C++17 (websocketpp 0.8).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fivebar::bench {

class FoxgloveClients {
 public:
  /// Connects `clients` clients to ws://127.0.0.1:port (subprotocol foxglove.websocket.v1) and
  /// subscribes each to the channel of `topic`; throws std::runtime_error unless every one gets
  /// a first message within timeout_s.
  FoxgloveClients(std::uint16_t port, int clients, const std::string& topic, double timeout_s);
  ~FoxgloveClients();
  FoxgloveClients(const FoxgloveClients&) = delete;
  FoxgloveClients& operator=(const FoxgloveClients&) = delete;

  /// Forgets what arrived so far.
  void clear();
  /// Arrival minus timestamp [s] of every message since clear(), all clients together.
  std::vector<double> latencies() const;

 private:
  void stop();
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace fivebar::bench
