// The Foxglove WebSocket protocol's server side without a socket: the texts
// it sends, the subscriptions it keeps, the binary frame, the refusals.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "amc/monitor/foxglove_protocol.hpp"

using amc::monitor::FoxgloveChannel;
using amc::monitor::FoxgloveClientState;
using nlohmann::json;

namespace {

// The status replies' levels and messages.
std::vector<std::pair<int, std::string>> statuses(const std::vector<std::string>& replies) {
  std::vector<std::pair<int, std::string>> out;
  for (const auto& r : replies) {
    const json j = json::parse(r);
    REQUIRE(j["op"] == "status");
    out.emplace_back(j["level"].get<int>(), j["message"].get<std::string>());
  }
  return out;
}

}  // namespace

TEST_CASE("foxglove protocol: the subprotocol is found in the offered list", "[monitor][foxglove]") {
  CHECK(amc::monitor::offers_foxglove_subprotocol("foxglove.websocket.v1"));
  CHECK(amc::monitor::offers_foxglove_subprotocol("x.v2, foxglove.websocket.v1"));
  CHECK(amc::monitor::offers_foxglove_subprotocol(" foxglove.websocket.v1 ,other"));
  CHECK_FALSE(amc::monitor::offers_foxglove_subprotocol(""));
  CHECK_FALSE(amc::monitor::offers_foxglove_subprotocol("foxglove.websocket.v10"));
  CHECK_FALSE(amc::monitor::offers_foxglove_subprotocol("foxglove.websocket"));
}

TEST_CASE("foxglove protocol: serverInfo and advertise as the spec names their fields", "[monitor][foxglove]") {
  const json info = json::parse(amc::monitor::foxglove_server_info("amc", "42"));
  CHECK(info["op"] == "serverInfo");
  CHECK(info["name"] == "amc");
  CHECK(info["capabilities"].empty());
  CHECK(info["sessionId"] == "42");
  const std::vector<FoxgloveChannel> channels{
      {1, "amc/state", "cdr", "amc::msg::State", "module amc { };", "omgidl"},
      {7, "amc/view/plot", "json", "amc.Plot", "{}", "jsonschema"}};
  const json ad = json::parse(amc::monitor::foxglove_advertise(channels));
  CHECK(ad["op"] == "advertise");
  REQUIRE(ad["channels"].size() == 2);
  CHECK(ad["channels"][0] == json{{"id", 1},
                                  {"topic", "amc/state"},
                                  {"encoding", "cdr"},
                                  {"schemaName", "amc::msg::State"},
                                  {"schema", "module amc { };"},
                                  {"schemaEncoding", "omgidl"}});
  CHECK(ad["channels"][1]["id"] == 7);
}

TEST_CASE("foxglove protocol: Message Data is opcode, subscription, time, payload, little-endian", "[monitor][foxglove]") {
  const std::vector<std::uint8_t> payload{0xde, 0xad, 0xbe};
  std::string frame;
  amc::monitor::foxglove_message_data(0x01020304u, 0x1122334455667788ull, payload, frame);
  REQUIRE(frame.size() == 1 + 4 + 8 + 3);
  const auto b = [&](std::size_t i) { return static_cast<std::uint8_t>(frame[i]); };
  CHECK(b(0) == 0x01);
  CHECK((b(1) == 0x04 && b(2) == 0x03 && b(3) == 0x02 && b(4) == 0x01));
  CHECK((b(5) == 0x88 && b(12) == 0x11));
  CHECK((b(13) == 0xde && b(15) == 0xbe));
  amc::monitor::foxglove_message_data(1, 2, {}, frame);  // the buffer is reused, not appended to
  CHECK(frame.size() == 13);
}

TEST_CASE("foxglove protocol: subscriptions start, end and are refused as the spec says", "[monitor][foxglove]") {
  FoxgloveClientState c({1, 2, 5});
  CHECK(c.on_text(R"({"op":"subscribe","subscriptions":[{"id":10,"channelId":1},{"id":11,"channelId":5}]})").empty());
  CHECK(c.subscription_of(1) == 10u);
  CHECK(c.subscription_of(5) == 11u);
  CHECK_FALSE(c.subscription_of(2));
  CHECK(c.subscriptions() == 2);

  // An unknown channel, a subscription id in use, a second subscription of one channel, bad ids.
  auto s = statuses(c.on_text(R"({"op":"subscribe","subscriptions":[{"id":12,"channelId":9},{"id":10,"channelId":2},
                                   {"id":13,"channelId":1},{"id":-1,"channelId":2},{"id":14}]})"));
  REQUIRE(s.size() == 5);
  CHECK(s[0].second.find("no channel 9") != std::string::npos);
  CHECK(s[1].second.find("id 10 is in use") != std::string::npos);
  CHECK(s[2].second.find("channel 1 is subscribed already") != std::string::npos);
  CHECK(s[3].first == 2);
  CHECK(s[4].first == 2);
  CHECK(c.subscriptions() == 2);

  CHECK(c.on_text(R"({"op":"unsubscribe","subscriptionIds":[10]})").empty());
  CHECK_FALSE(c.subscription_of(1));
  // After unsubscribing, the id and the channel may be used again.
  CHECK(c.on_text(R"({"op":"subscribe","subscriptions":[{"id":10,"channelId":2}]})").empty());
  CHECK(c.subscription_of(2) == 10u);
  s = statuses(c.on_text(R"({"op":"unsubscribe","subscriptionIds":[99]})"));
  REQUIRE(s.size() == 1);
  CHECK(s[0].first == 1);
}

TEST_CASE("foxglove protocol: what is not JSON or not supported is answered, never thrown", "[monitor][foxglove]") {
  FoxgloveClientState c({1});
  for (const char* text : {"", "not json", "[1,2]", R"({"op":3})", R"({"no_op":1})", R"({"op":"subscribe"})",
                           R"({"op":"subscribe","subscriptions":{}})", R"({"op":"unsubscribe","subscriptionIds":7})"}) {
    INFO(text);
    const auto s = statuses(c.on_text(text));
    REQUIRE(s.size() == 1);
    CHECK(s[0].first == 2);
  }
  for (const char* op : {"advertise", "getParameters", "setParameters", "subscribeConnectionGraph", "fetchAsset"}) {
    const auto s = statuses(c.on_text(std::string(R"({"op":")") + op + "\"}"));
    REQUIRE(s.size() == 1);
    CHECK(s[0].first == 1);
    CHECK(s[0].second.find("not supported") != std::string::npos);
  }
  CHECK(c.subscriptions() == 0);
}
