#include "fivebar/foxglove/protocol.hpp"

#include <set>
#include <stdexcept>

namespace fivebar::foxglove {

std::string choose_subprotocol(const std::vector<std::string>& requested) {
  for (const std::string& name : requested) {
    for (std::string_view supported : kSubprotocols) {
      if (name == supported) return name;
    }
  }
  return {};
}

void Channel::validate() const {
  const auto require = [&](const std::string& value, const char* what) {
    if (value.empty()) {
      throw std::invalid_argument("channel " + std::to_string(id) + " '" + topic + "': no " + what);
    }
  };
  require(topic, "topic");
  require(encoding, "encoding");
  require(schema_name, "schema name");
  require(schema_encoding, "schema encoding");
  require(schema, "schema");
}

void validate_channels(const std::vector<Channel>& channels) {
  std::set<std::uint32_t> ids;
  std::set<std::string> topics;
  for (const Channel& channel : channels) {
    channel.validate();
    if (!ids.insert(channel.id).second) {
      throw std::invalid_argument("channel id " + std::to_string(channel.id) + " given twice");
    }
    if (!topics.insert(channel.topic).second) {
      throw std::invalid_argument("channel topic '" + channel.topic + "' given twice");
    }
  }
}

std::string server_info_message(std::string_view name, std::string_view session_id,
                                bool with_services) {
  nlohmann::json info{{"op", "serverInfo"},
                      {"name", name},
                      {"capabilities", nlohmann::json::array()},
                      {"sessionId", session_id}};
  if (with_services) {
    info["capabilities"].push_back("services");
    info["supportedEncodings"] = {"json"};
  }
  return info.dump();
}

std::string advertise_services_message(const std::vector<Service>& services) {
  nlohmann::json list = nlohmann::json::array();
  for (const Service& service : services) {
    list.push_back({{"id", service.id},
                    {"name", service.name},
                    {"type", service.type},
                    {"requestSchema", service.request_schema},
                    {"responseSchema", service.response_schema}});
  }
  return nlohmann::json{{"op", "advertiseServices"}, {"services", list}}.dump();
}

std::string service_call_failure_message(std::uint32_t service_id, std::uint32_t call_id,
                                         std::string_view message) {
  return nlohmann::json{{"op", "serviceCallFailure"},
                        {"serviceId", service_id},
                        {"callId", call_id},
                        {"message", message}}
      .dump();
}

std::string advertise_message(const std::vector<Channel>& channels) {
  nlohmann::json list = nlohmann::json::array();
  for (const Channel& channel : channels) {
    list.push_back({{"id", channel.id},
                    {"topic", channel.topic},
                    {"encoding", channel.encoding},
                    {"schemaName", channel.schema_name},
                    {"schemaEncoding", channel.schema_encoding},
                    {"schema", channel.schema}});
  }
  return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_message(StatusLevel level, std::string_view message) {
  return nlohmann::json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}
      .dump();
}

namespace {

ClientRequest refused(std::string reason) {
  ClientRequest request;
  request.reason = std::move(reason);
  return request;
}

std::uint32_t id_field(const nlohmann::json& object, const char* name) {
  const nlohmann::json& value = object.at(name);
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() > UINT32_MAX) {
    throw std::invalid_argument(std::string(name) + " is not a 32-bit unsigned integer");
  }
  return value.get<std::uint32_t>();
}

/// Appends value as 4 little-endian bytes.
void append_u32(std::string& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

/// The little-endian u32 at offset of frame (which holds at least offset + 4 bytes).
std::uint32_t read_u32(std::string_view frame, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) {
    value |= static_cast<std::uint32_t>(static_cast<unsigned char>(frame[offset + i])) << (8 * i);
  }
  return value;
}

}  // namespace

std::optional<ServiceCall> parse_service_call(std::string_view frame) {
  constexpr std::size_t kHeader = 1 + 4 + 4 + 4;
  if (frame.size() < kHeader || static_cast<std::uint8_t>(frame[0]) != kServiceCallRequestOpcode) {
    return std::nullopt;
  }
  const std::uint32_t encoding_length = read_u32(frame, 9);
  if (encoding_length > frame.size() - kHeader) return std::nullopt;
  return ServiceCall{read_u32(frame, 1), read_u32(frame, 5),
                     std::string(frame.substr(kHeader, encoding_length)),
                     std::string(frame.substr(kHeader + encoding_length))};
}

std::string frame_service_response(const ServiceCall& call, std::string_view payload) {
  std::string frame(1, static_cast<char>(kServiceCallResponseOpcode));
  append_u32(frame, call.service_id);
  append_u32(frame, call.call_id);
  append_u32(frame, static_cast<std::uint32_t>(call.encoding.size()));
  frame += call.encoding;
  frame += payload;
  return frame;
}

ClientRequest parse_client_request(std::string_view text) {
  const nlohmann::json message = nlohmann::json::parse(text, nullptr, false);
  if (message.is_discarded() || !message.is_object()) return refused("not a JSON object");
  const auto op = message.find("op");
  if (op == message.end() || !op->is_string()) return refused("no op");
  try {
    ClientRequest request;
    if (*op == "subscribe") {
      request.kind = ClientRequest::Kind::Subscribe;
      for (const nlohmann::json& entry : message.at("subscriptions")) {
        request.subscriptions.push_back({id_field(entry, "id"), id_field(entry, "channelId")});
      }
      return request;
    }
    if (*op == "unsubscribe") {
      request.kind = ClientRequest::Kind::Unsubscribe;
      for (const nlohmann::json& id : message.at("subscriptionIds")) {
        if (!id.is_number_unsigned()) throw std::invalid_argument("subscription id not unsigned");
        request.unsubscriptions.push_back(id.get<std::uint32_t>());
      }
      return request;
    }
  } catch (const std::exception& error) {
    return refused(op->get<std::string>() + ": " + error.what());
  }
  return refused("op '" + op->get<std::string>() +
                 "' is not supported (this server only streams; client publishing is off)");
}

void frame_message_data(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                        const void* payload, std::size_t size, std::string& frame) {
  frame.resize(kMessageDataHeader + size);
  frame[0] = static_cast<char>(kMessageDataOpcode);
  for (int i = 0; i < 4; ++i) frame[1 + i] = static_cast<char>((subscription_id >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) frame[5 + i] = static_cast<char>((timestamp_ns >> (8 * i)) & 0xff);
  if (size > 0) frame.replace(kMessageDataHeader, size, static_cast<const char*>(payload), size);
}

}  // namespace fivebar::foxglove
