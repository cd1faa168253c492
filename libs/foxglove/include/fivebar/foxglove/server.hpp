#pragma once

// A Foxglove WebSocket server (protocol v1, subprotocols foxglove.websocket.v1 and
// foxglove.sdk.v1) on websocketpp and standalone asio, one thread of its own. It advertises a fixed
// channel table, keeps each client's subscriptions, and streams what publish() is given to the
// clients subscribed to its channel. Each client has a bounded send queue: a message that would
// push it past ServerOptions::client_queue_bytes is dropped for that client alone (and counted), so
// a client that stops reading never slows the caller or another client. Clients cannot publish;
// they may call the services given (capability "services", JSON), answered from any thread. Plain
// HTTP GETs on the same port get the files of ServerOptions::http_root (a page that then opens
// the WebSocket). Kept C++17 (websocketpp 0.8 does not compile as C++20); knows nothing of DDS.

#include <spdlog/logger.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fivebar/foxglove/protocol.hpp"

namespace fivebar::foxglove {

struct ServerOptions {
  std::string name = "fivebar-bridge";  ///< serverInfo name
  std::string bind = "127.0.0.1";       ///< address to listen on
  std::uint16_t port = 8765;            ///< TCP port, 0: any free one (see Server::port)
  /// Per client: bytes waiting to be sent, at most, in its queue and again in its socket's send
  /// buffer (SO_SNDBUF, capped by the kernel).
  std::size_t client_queue_bytes = 4u << 20;
  std::size_t backlog_bytes = 64u << 20;  ///< all clients: published bytes not yet handed over
  /// Directory whose files plain HTTP GETs get ("/" is its index.html); empty: 404 for all.
  std::string http_root;
  /// Throws std::invalid_argument for an empty bind address or a queue outside [1 KiB, 1 GiB].
  void validate() const;
};

/// The server cannot listen (port taken, address not on this host).
class ListenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One connected client, as last seen by the server thread.
struct ClientStats {
  std::uint64_t id = 0;     ///< 1, 2, ... in order of connection
  std::string address;      ///< remote endpoint
  std::string subprotocol;  ///< the one chosen
  std::size_t subscriptions = 0;
  std::uint64_t sent = 0;        ///< messages handed to the socket
  std::uint64_t dropped = 0;     ///< messages not sent because its queue was full
  std::size_t queued_bytes = 0;  ///< waiting in its queue when last sent to
};

/// The services clients may call, and who takes their calls.
struct ServiceTable {
  std::vector<Service> services;  ///< empty: no "services" capability
  /// Called on the server thread for each call of an advertised service in JSON (anything else
  /// gets a serviceCallFailure there); must not block: answer later with Server::respond or
  /// Server::fail_call.
  std::function<void(std::uint64_t client_id, ServiceCall call)> on_call;
};

class Server {
 public:
  /// Listens and starts serving. Throws std::invalid_argument for bad options or channels,
  /// ListenError when it cannot listen.
  Server(ServerOptions options, std::vector<Channel> channels,
         std::shared_ptr<spdlog::logger> logger, ServiceTable services = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port listened on (the one chosen when ServerOptions::port was 0).
  std::uint16_t port() const noexcept;
  /// True while some client is subscribed to the channel (cheap: one atomic read).
  bool subscribed(std::uint32_t channel_id) const noexcept;
  /// Streams one message of a channel to its subscribers; thread-safe, never blocks. The bytes are
  /// copied. Dropped (counted in overflow()) when the server thread is backlog_bytes behind.
  void publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, const void* data,
               std::size_t size);
  /// Answers a client's service call with a JSON payload; thread-safe, never blocks (nothing is
  /// sent when the client has left).
  void respond(std::uint64_t client_id, const ServiceCall& call, std::string payload);
  /// Tells a client its service call failed, and why; thread-safe, never blocks.
  void fail_call(std::uint64_t client_id, const ServiceCall& call, std::string message);
  /// The clients connected now.
  std::vector<ClientStats> clients() const;
  /// Messages dropped for every client because the server thread was too far behind.
  std::uint64_t overflow() const noexcept;
  /// Closes every connection (waits up to 1 s for the closing handshakes) and ends the thread.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fivebar::foxglove
