#pragma once

// The Foxglove WebSocket protocol v1 (foxglove/ws-protocol, docs/spec.md), server side, without
// any socket: the channel table, the JSON messages the server sends, the parsing of what clients
// send, and the binary Message Data frame. Kept C++17 so that the websocketpp server can use it.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fivebar::foxglove {

/// Subprotocol names a client may ask for; the first one of the client's list that is here wins.
inline constexpr std::string_view kSubprotocols[] = {"foxglove.websocket.v1", "foxglove.sdk.v1"};

/// The subprotocol to answer a client's requested list with; empty when none is supported.
std::string choose_subprotocol(const std::vector<std::string>& requested);

/// One channel the server advertises.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;            ///< e.g. fivebar/joint_state
  std::string encoding;         ///< message encoding: cdr, json
  std::string schema_name;      ///< e.g. fivebar::JointState
  std::string schema_encoding;  ///< omgidl, jsonschema
  std::string schema;           ///< the schema text
  /// Throws std::invalid_argument when the topic, encoding, schema name or schema is empty.
  void validate() const;
};

/// Throws std::invalid_argument when a channel is invalid or two share an id or a topic.
void validate_channels(const std::vector<Channel>& channels);

/// Status levels of the protocol's status message.
enum class StatusLevel { Info = 0, Warning = 1, Error = 2 };

/// One service the server advertises (capability "services"); requests and responses in JSON.
struct Service {
  std::uint32_t id = 0;
  std::string name;             ///< e.g. fivebar/plan
  std::string type;             ///< e.g. fivebar_bridge.Plan
  std::string request_schema;   ///< JSON schema text
  std::string response_schema;  ///< JSON schema text
};

/// The serverInfo message: capability "services" (encoding json) when with_services, none
/// otherwise (no client publishing, no parameters).
std::string server_info_message(std::string_view name, std::string_view session_id,
                                bool with_services = false);
/// The advertiseServices message.
std::string advertise_services_message(const std::vector<Service>& services);
/// The serviceCallFailure message: the call was not made or not answered (message says why).
std::string service_call_failure_message(std::uint32_t service_id, std::uint32_t call_id,
                                         std::string_view message);
/// The advertise message for channels.
std::string advertise_message(const std::vector<Channel>& channels);
/// A status message.
std::string status_message(StatusLevel level, std::string_view message);

/// One subscription asked for by a client.
struct Subscription {
  std::uint32_t id = 0;          ///< chosen by the client
  std::uint32_t channel_id = 0;  ///< an advertised channel
};

/// What a client's text message asks for.
struct ClientRequest {
  enum class Kind { Subscribe, Unsubscribe, Refused };
  Kind kind = Kind::Refused;
  std::vector<Subscription> subscriptions;     ///< subscribe
  std::vector<std::uint32_t> unsubscriptions;  ///< unsubscribe: subscription ids
  std::string reason;                          ///< refused: why, for a status message
};
/// Parses a text message of a client; anything but subscribe and unsubscribe is refused.
ClientRequest parse_client_request(std::string_view text);

/// Opcode of the binary Message Data frame.
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;
/// Bytes before the payload in a Message Data frame: opcode, subscription id, timestamp.
inline constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;
/// Writes a Message Data frame into frame (resized): opcode 0x01, subscription id (u32 LE),
/// timestamp [ns] (u64 LE), then the payload.
void frame_message_data(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                        const void* payload, std::size_t size, std::string& frame);

/// Opcodes of the binary Service Call Request (client) and Service Call Response (server).
inline constexpr std::uint8_t kServiceCallRequestOpcode = 0x02;
inline constexpr std::uint8_t kServiceCallResponseOpcode = 0x03;

/// A client's service call: service id, call id, encoding and payload (all little-endian u32).
struct ServiceCall {
  std::uint32_t service_id = 0;
  std::uint32_t call_id = 0;
  std::string encoding;
  std::string payload;
};
/// Parses a binary Service Call Request; nullopt when it is not one or is truncated.
std::optional<ServiceCall> parse_service_call(std::string_view frame);
/// The binary Service Call Response answering call with payload (in the call's encoding).
std::string frame_service_response(const ServiceCall& call, std::string_view payload);

}  // namespace fivebar::foxglove
