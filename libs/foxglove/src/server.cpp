#include "fivebar/foxglove/server.hpp"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

namespace fivebar::foxglove {
namespace {

using Endpoint = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

/// Content-Type of a file served over HTTP, by its extension.
std::string content_type(const std::string& path) {
  const std::pair<const char*, const char*> types[] = {{".html", "text/html; charset=utf-8"},
                                                       {".js", "text/javascript; charset=utf-8"},
                                                       {".css", "text/css; charset=utf-8"},
                                                       {".json", "application/json"},
                                                       {".svg", "image/svg+xml"},
                                                       {".png", "image/png"}};
  for (const auto& [extension, type] : types) {
    const std::string ending(extension);
    if (path.size() >= ending.size() &&
        path.compare(path.size() - ending.size(), ending.size(), ending) == 0) {
      return type;
    }
  }
  return "application/octet-stream";
}

/// A client's state, touched only under Server::Impl::mutex.
struct Client {
  ClientStats stats;
  std::map<std::uint32_t, std::uint32_t> by_channel;       ///< channel id -> subscription id
  std::map<std::uint32_t, std::uint32_t> by_subscription;  ///< subscription id -> channel id
};

}  // namespace

void ServerOptions::validate() const {
  if (bind.empty()) throw std::invalid_argument("no address to bind to");
  if (client_queue_bytes < 1024 || client_queue_bytes > (1u << 30)) {
    throw std::invalid_argument("client queue outside [1 KiB, 1 GiB]");
  }
  if (backlog_bytes < client_queue_bytes) {
    throw std::invalid_argument("server backlog under one client's queue");
  }
}

struct Server::Impl {
  Impl(ServerOptions server_options, std::vector<Channel> channel_table,
       std::shared_ptr<spdlog::logger> log, ServiceTable service_table)
      : options(std::move(server_options)),
        channels(std::move(channel_table)),
        logger(std::move(log)),
        services(std::move(service_table)),
        advertise(advertise_message(channels)),
        session_id(std::to_string(std::chrono::system_clock::now().time_since_epoch().count())),
        subscriber_counts(new std::atomic<std::uint32_t>[channels.size()]) {
    options.validate();
    validate_channels(channels);
    for (std::size_t i = 0; i < channels.size(); ++i) {
      channel_index[channels[i].id] = i;
      subscriber_counts[i] = 0;
    }
    endpoint.clear_access_channels(websocketpp::log::alevel::all);
    endpoint.clear_error_channels(websocketpp::log::elevel::all);
    endpoint.init_asio();
    endpoint.set_reuse_addr(true);
    // The kernel's send buffer of a client is bounded like its queue (Linux caps it at
    // net.core.wmem_max): a client that stops reading holds at most about twice that.
    endpoint.set_tcp_pre_init_handler([this](Handle handle) {
      asio::error_code ignored;
      auto& socket = endpoint.get_con_from_hdl(handle)->get_raw_socket();
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
      socket.set_option(
          asio::socket_base::send_buffer_size(static_cast<int>(options.client_queue_bytes)),
          ignored);
    });
    endpoint.set_validate_handler([this](Handle handle) { return validate(handle); });
    endpoint.set_open_handler([this](Handle handle) { open(handle); });
    endpoint.set_close_handler([this](Handle handle) { close(handle); });
    endpoint.set_fail_handler([this](Handle handle) { fail(handle); });
    endpoint.set_message_handler(
        [this](Handle handle, Endpoint::message_ptr message) { receive(handle, message); });
    endpoint.set_http_handler([this](Handle handle) { serve_file(handle); });
    listen();
    thread = std::thread([this] { run(); });
  }

  void listen() {
    const std::string where = options.bind + ":" + std::to_string(options.port);
    websocketpp::lib::error_code ec;
    endpoint.listen(options.bind, std::to_string(options.port), ec);
    if (ec) throw ListenError("cannot listen on " + where + ": " + ec.message());
    endpoint.start_accept(ec);
    if (ec) throw ListenError("cannot accept on " + where + ": " + ec.message());
    asio::error_code local_ec;
    port = endpoint.get_local_endpoint(local_ec).port();
    if (local_ec) throw ListenError("no local endpoint on " + where + ": " + local_ec.message());
  }

  void run() {
    try {
      endpoint.run();
    } catch (const std::exception& error) {
      if (logger) logger->error("WebSocket server thread ended: {}", error.what());
    }
  }

  bool validate(Handle handle) {
    const auto connection = endpoint.get_con_from_hdl(handle);
    const std::string chosen = choose_subprotocol(connection->get_requested_subprotocols());
    if (chosen.empty()) {
      if (logger) {
        logger->warn(
            "refused {}: it asks for none of the subprotocols foxglove.websocket.v1, "
            "foxglove.sdk.v1",
            connection->get_remote_endpoint());
      }
      return false;
    }
    connection->select_subprotocol(chosen);
    return true;
  }

  void open(Handle handle) {
    const auto connection = endpoint.get_con_from_hdl(handle);
    ClientStats stats;
    {
      std::scoped_lock lock(mutex);
      stats.id = ++last_client_id;
      stats.address = connection->get_remote_endpoint();
      stats.subprotocol = connection->get_subprotocol();
      clients[handle].stats = stats;
    }
    if (logger) {
      logger->info("client {} connected from {} ({})", stats.id, stats.address, stats.subprotocol);
    }
    connection->send(server_info_message(options.name, session_id, !services.services.empty()),
                     websocketpp::frame::opcode::text);
    connection->send(advertise, websocketpp::frame::opcode::text);
    if (!services.services.empty()) {
      connection->send(advertise_services_message(services.services),
                       websocketpp::frame::opcode::text);
    }
  }

  /// A plain HTTP request: a GET of a file under http_root, nothing else.
  void serve_file(Handle handle) {
    const auto connection = endpoint.get_con_from_hdl(handle);
    std::string path = connection->get_resource();
    path = path.substr(0, path.find('?'));
    if (path == "/") path = "/index.html";
    std::string body;
    const bool allowed = !options.http_root.empty() && path.find("..") == std::string::npos &&
                         connection->get_request().get_method() == "GET";
    std::ifstream file;
    if (allowed) file.open(options.http_root + path, std::ios::binary);
    if (!file) {
      connection->set_status(websocketpp::http::status_code::not_found);
      connection->append_header("Content-Type", "text/plain; charset=utf-8");
      connection->set_body(options.http_root.empty()
                               ? "no page here: a Foxglove WebSocket server (ws://)\n"
                               : "not found: " + path + "\n");
      return;
    }
    body.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    connection->set_status(websocketpp::http::status_code::ok);
    connection->append_header("Content-Type", content_type(path));
    connection->append_header("Cache-Control", "no-store");
    connection->set_body(std::move(body));
  }

  void close(Handle handle) {
    std::scoped_lock lock(mutex);
    const auto found = clients.find(handle);
    if (found == clients.end()) return;
    for (const auto& [channel, subscription] : found->second.by_channel) count(channel, -1);
    if (logger) {
      const ClientStats& stats = found->second.stats;
      logger->info("client {} left: {} messages sent, {} dropped", stats.id, stats.sent,
                   stats.dropped);
    }
    clients.erase(found);
  }

  void fail(Handle handle) {
    if (!logger || stopping) return;
    const auto connection = endpoint.get_con_from_hdl(handle);
    logger->info("connection from {} failed: {}", connection->get_remote_endpoint(),
                 connection->get_ec().message());
  }

  void count(std::uint32_t channel, int change) {
    const auto index = channel_index.find(channel);
    if (index == channel_index.end()) return;
    if (change > 0) {
      ++subscriber_counts[index->second];
    } else {
      --subscriber_counts[index->second];
    }
  }

  void send_status(Handle handle, StatusLevel level, const std::string& text) {
    websocketpp::lib::error_code ec;
    endpoint.send(handle, status_message(level, text), websocketpp::frame::opcode::text, ec);
  }

  /// A binary message: a service call (the only binary message a client may send here).
  void receive_call(Handle handle, const std::string& request) {
    const std::optional<ServiceCall> call = parse_service_call(request);
    if (!call || services.services.empty()) {
      send_status(handle, StatusLevel::Error,
                  services.services.empty()
                      ? "client publishing and services are off: binary message ignored"
                      : "not a service call request: binary message ignored");
      return;
    }
    const bool known =
        std::any_of(services.services.begin(), services.services.end(),
                    [&](const Service& service) { return service.id == call->service_id; });
    std::uint64_t client_id = 0;
    {
      std::scoped_lock lock(mutex);
      const auto found = clients.find(handle);
      if (found == clients.end()) return;
      client_id = found->second.stats.id;
    }
    if (!known || call->encoding != "json") {
      websocketpp::lib::error_code ec;
      endpoint.send(handle,
                    service_call_failure_message(
                        call->service_id, call->call_id,
                        known ? "encoding '" + call->encoding + "' not supported: json only"
                              : "no service " + std::to_string(call->service_id)),
                    websocketpp::frame::opcode::text, ec);
      return;
    }
    services.on_call(client_id, *call);
  }

  /// Sends a text or binary message to the client with this id, on the server thread.
  void send_to(std::uint64_t client_id, std::string message, websocketpp::frame::opcode::value op) {
    asio::post(endpoint.get_io_service(), [this, client_id, message = std::move(message), op] {
      std::scoped_lock lock(mutex);
      for (const auto& [handle, client] : clients) {
        if (client.stats.id != client_id) continue;
        websocketpp::lib::error_code ec;
        endpoint.send(handle, message, op, ec);
        return;
      }
    });
  }

  void receive(Handle handle, const Endpoint::message_ptr& message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      receive_call(handle, message->get_payload());
      return;
    }
    const ClientRequest request = parse_client_request(message->get_payload());
    std::vector<std::string> problems;
    if (request.kind == ClientRequest::Kind::Refused) problems.push_back(request.reason);
    {
      std::scoped_lock lock(mutex);
      const auto found = clients.find(handle);
      if (found == clients.end()) return;
      Client& client = found->second;
      for (const Subscription& subscription : request.subscriptions) {
        if (!channel_index.count(subscription.channel_id)) {
          problems.push_back("no channel " + std::to_string(subscription.channel_id));
        } else if (client.by_subscription.count(subscription.id)) {
          problems.push_back("subscription id " + std::to_string(subscription.id) + " in use");
        } else if (client.by_channel.count(subscription.channel_id)) {
          problems.push_back("already subscribed to channel " +
                             std::to_string(subscription.channel_id));
        } else {
          client.by_channel[subscription.channel_id] = subscription.id;
          client.by_subscription[subscription.id] = subscription.channel_id;
          count(subscription.channel_id, +1);
        }
      }
      for (std::uint32_t id : request.unsubscriptions) {
        const auto subscription = client.by_subscription.find(id);
        if (subscription == client.by_subscription.end()) {
          problems.push_back("no subscription " + std::to_string(id));
          continue;
        }
        count(subscription->second, -1);
        client.by_channel.erase(subscription->second);
        client.by_subscription.erase(subscription);
      }
      client.stats.subscriptions = client.by_channel.size();
    }
    for (const std::string& problem : problems) send_status(handle, StatusLevel::Warning, problem);
  }

  void deliver(std::uint32_t channel, std::uint64_t timestamp_ns,
               const std::shared_ptr<const std::string>& payload) {
    backlog -= payload->size();
    std::scoped_lock lock(mutex);
    for (auto& [handle, client] : clients) {
      const auto subscription = client.by_channel.find(channel);
      if (subscription == client.by_channel.end()) continue;
      websocketpp::lib::error_code ec;
      const auto connection = endpoint.get_con_from_hdl(handle, ec);
      if (ec) continue;
      client.stats.queued_bytes = connection->get_buffered_amount();
      if (client.stats.queued_bytes + kMessageDataHeader + payload->size() >
          options.client_queue_bytes) {
        ++client.stats.dropped;
        continue;
      }
      frame_message_data(subscription->second, timestamp_ns, payload->data(), payload->size(),
                         frame);
      if (connection->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary)) {
        ++client.stats.dropped;
      } else {
        ++client.stats.sent;
      }
    }
  }

  void stop() {
    if (stopping.exchange(true)) return;
    asio::post(endpoint.get_io_service(), [this] {
      websocketpp::lib::error_code ec;
      endpoint.stop_listening(ec);
      std::scoped_lock lock(mutex);
      for (const auto& [handle, client] : clients) {
        endpoint.close(handle, websocketpp::close::status::going_away, "server stopping", ec);
      }
    });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::scoped_lock lock(mutex);
        if (clients.empty()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    endpoint.stop();
    if (thread.joinable()) thread.join();
  }

  ServerOptions options;
  std::vector<Channel> channels;
  std::shared_ptr<spdlog::logger> logger;
  ServiceTable services;
  const std::string advertise;
  const std::string session_id;
  std::unordered_map<std::uint32_t, std::size_t> channel_index;     ///< channel id -> index
  std::unique_ptr<std::atomic<std::uint32_t>[]> subscriber_counts;  ///< per channel index
  std::atomic<std::size_t> backlog{0};  ///< bytes published, not yet delivered
  std::atomic<std::uint64_t> overflow{0};
  std::atomic<bool> stopping{false};
  Endpoint endpoint;
  std::uint16_t port = 0;
  mutable std::mutex mutex;  ///< guards clients, last_client_id
  std::map<Handle, Client, std::owner_less<Handle>> clients;
  std::uint64_t last_client_id = 0;
  std::string frame;  ///< scratch of the server thread
  std::thread thread;
};

Server::Server(ServerOptions options, std::vector<Channel> channels,
               std::shared_ptr<spdlog::logger> logger, ServiceTable services)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(channels), std::move(logger),
                                   std::move(services))) {}

Server::~Server() {
  stop();
}

std::uint16_t Server::port() const noexcept {
  return impl_->port;
}

bool Server::subscribed(std::uint32_t channel_id) const noexcept {
  const auto index = impl_->channel_index.find(channel_id);
  return index != impl_->channel_index.end() && impl_->subscriber_counts[index->second] > 0;
}

void Server::publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, const void* data,
                     std::size_t size) {
  if (!subscribed(channel_id) || impl_->stopping) return;
  if (impl_->backlog + size > impl_->options.backlog_bytes) {
    ++impl_->overflow;
    return;
  }
  impl_->backlog += size;
  auto payload = std::make_shared<const std::string>(static_cast<const char*>(data), size);
  asio::post(impl_->endpoint.get_io_service(),
             [impl = impl_.get(), channel_id, timestamp_ns, payload = std::move(payload)] {
               impl->deliver(channel_id, timestamp_ns, payload);
             });
}

void Server::respond(std::uint64_t client_id, const ServiceCall& call, std::string payload) {
  impl_->send_to(client_id, frame_service_response(call, payload),
                 websocketpp::frame::opcode::binary);
}

void Server::fail_call(std::uint64_t client_id, const ServiceCall& call, std::string message) {
  impl_->send_to(client_id, service_call_failure_message(call.service_id, call.call_id, message),
                 websocketpp::frame::opcode::text);
}

std::vector<ClientStats> Server::clients() const {
  std::scoped_lock lock(impl_->mutex);
  std::vector<ClientStats> stats;
  for (const auto& [handle, client] : impl_->clients) stats.push_back(client.stats);
  std::sort(stats.begin(), stats.end(),
            [](const ClientStats& a, const ClientStats& b) { return a.id < b.id; });
  return stats;
}

std::uint64_t Server::overflow() const noexcept {
  return impl_->overflow;
}

void Server::stop() {
  impl_->stop();
}

}  // namespace fivebar::foxglove
