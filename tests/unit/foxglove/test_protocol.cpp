// The Foxglove WebSocket protocol's messages (libs/foxglove) and the inlined IDL schema texts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fivebar/foxglove/idl_schemas.hpp"
#include "fivebar/foxglove/protocol.hpp"

namespace fivebar::foxglove {
namespace {

TEST(FoxgloveProtocol, MessageDataFrameIsOpcodeSubscriptionTimestampPayload) {
  const std::string payload("\x00\x01\x02\x03", 4);
  std::string frame;
  frame_message_data(0x04030201u, 0x0c0b0a0908070605ull, payload.data(), 4, frame);
  const std::string expected("\x01\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b\x0c", 13);
  EXPECT_EQ(frame, expected + payload);
}

TEST(FoxgloveProtocol, BothSubprotocolNamesAreAccepted) {
  EXPECT_EQ(choose_subprotocol({"foxglove.websocket.v1"}), "foxglove.websocket.v1");
  EXPECT_EQ(choose_subprotocol({"x", "foxglove.sdk.v1", "foxglove.websocket.v1"}),
            "foxglove.sdk.v1");
  EXPECT_EQ(choose_subprotocol({"chat", "foxglove.websocket.v2"}), "");
}

TEST(FoxgloveProtocol, SubscribeAndUnsubscribeAreParsedOtherOpsRefused) {
  const ClientRequest subscribe = parse_client_request(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})");
  ASSERT_EQ(subscribe.kind, ClientRequest::Kind::Subscribe);
  ASSERT_EQ(subscribe.subscriptions.size(), 2u);
  EXPECT_EQ(subscribe.subscriptions[1].id, 1u);
  EXPECT_EQ(subscribe.subscriptions[1].channel_id, 5u);
  const ClientRequest unsubscribe =
      parse_client_request(R"({"op":"unsubscribe","subscriptionIds":[0,1]})");
  ASSERT_EQ(unsubscribe.kind, ClientRequest::Kind::Unsubscribe);
  EXPECT_EQ(unsubscribe.unsubscriptions, (std::vector<std::uint32_t>{0, 1}));
  for (const char* bad : {"nonsense", "[]", R"({"op":"advertise","channels":[]})",
                          R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":3}]})",
                          R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":3}]})",
                          R"({"op":"subscribe"})"}) {
    const ClientRequest request = parse_client_request(bad);
    EXPECT_EQ(request.kind, ClientRequest::Kind::Refused) << bad;
    EXPECT_FALSE(request.reason.empty()) << bad;
  }
}

TEST(FoxgloveProtocol, AdvertiseListsEveryChannelField) {
  const std::vector<Channel> channels{
      {7, "fivebar/joint_state", "cdr", "fivebar::JointState", "omgidl", "struct X {};"}};
  const auto message = nlohmann::json::parse(advertise_message(channels));
  EXPECT_EQ(message["op"], "advertise");
  EXPECT_EQ(message["channels"][0], (nlohmann::json{{"id", 7},
                                                    {"topic", "fivebar/joint_state"},
                                                    {"encoding", "cdr"},
                                                    {"schemaName", "fivebar::JointState"},
                                                    {"schemaEncoding", "omgidl"},
                                                    {"schema", "struct X {};"}}));
  EXPECT_THROW(validate_channels({channels[0], channels[0]}), std::invalid_argument);
  Channel no_schema = channels[0];
  no_schema.schema.clear();
  EXPECT_THROW(no_schema.validate(), std::invalid_argument);
  const auto info = nlohmann::json::parse(server_info_message("fivebar-bridge", "1"));
  EXPECT_TRUE(info["capabilities"].empty()) << "no client publishing";
}

TEST(FoxgloveProtocol, ServiceCallIsParsedAndAnsweredWithItsIdsAndEncoding) {
  // opcode 2, service 0x04030201, call 7, encoding "json", payload {}
  const std::string request("\x02\x01\x02\x03\x04\x07\x00\x00\x00\x04\x00\x00\x00json{}", 19);
  const auto call = parse_service_call(request);
  ASSERT_TRUE(call.has_value());
  EXPECT_EQ(call->service_id, 0x04030201u);
  EXPECT_EQ(call->call_id, 7u);
  EXPECT_EQ(call->encoding, "json");
  EXPECT_EQ(call->payload, "{}");
  EXPECT_EQ(frame_service_response(*call, "[1]"),
            std::string("\x03\x01\x02\x03\x04\x07\x00\x00\x00\x04\x00\x00\x00json[1]", 20));
  EXPECT_FALSE(parse_service_call(request.substr(0, 12)).has_value()) << "truncated header";
  EXPECT_FALSE(parse_service_call(request.substr(0, 15)).has_value()) << "truncated encoding";
  EXPECT_FALSE(parse_service_call("\x01" + request.substr(1)).has_value()) << "not a call";
  const auto failure = nlohmann::json::parse(service_call_failure_message(3, 9, "no planner"));
  EXPECT_EQ(failure, (nlohmann::json{{"op", "serviceCallFailure"},
                                     {"serviceId", 3},
                                     {"callId", 9},
                                     {"message", "no planner"}}));
  const auto info = nlohmann::json::parse(server_info_message("fivebar-bridge", "1", true));
  EXPECT_EQ(info["capabilities"], nlohmann::json::array({"services"}));
  EXPECT_EQ(info["supportedEncodings"], nlohmann::json::array({"json"}));
  const auto advertised = nlohmann::json::parse(
      advertise_services_message({{1, "fivebar/plan", "fivebar_bridge.Plan", "{}", "{}"}}));
  EXPECT_EQ(advertised["op"], "advertiseServices");
  EXPECT_EQ(advertised["services"][0]["name"], "fivebar/plan");
  EXPECT_EQ(advertised["services"][0]["requestSchema"], "{}");
}

TEST(IdlSchemas, EachTextIsSelfContained) {
  const std::string_view joint_state = idl_schema("fivebar::JointState");
  EXPECT_EQ(joint_state.find("#include"), std::string_view::npos);
  EXPECT_NE(joint_state.find("struct JointState"), std::string_view::npos);
  // execution.idl uses WorkingMode of plan.idl: inlined, once.
  const auto first = joint_state.find("enum WorkingMode");
  ASSERT_NE(first, std::string_view::npos);
  EXPECT_EQ(joint_state.find("enum WorkingMode", first + 1), std::string_view::npos);
  EXPECT_EQ(idl_schema("fivebar::PlanRequest"), idl_schema("fivebar::PlanResponse"));
  EXPECT_TRUE(idl_schema("fivebar::NoSuchType").empty());
}

}  // namespace
}  // namespace fivebar::foxglove
