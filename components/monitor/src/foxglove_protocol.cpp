#include "amc/monitor/foxglove_protocol.hpp"

#include <algorithm>
#include <utility>

#include "amc/monitor/json.hpp"

namespace amc::monitor {

namespace {

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// A subscription or channel id: a JSON number that is an unsigned 32-bit integer.
std::optional<std::uint32_t> id_of(const Json& j) {
  if (!j.is_number_unsigned() && !j.is_number_integer()) return std::nullopt;
  if (j.is_number_integer() && j.get<std::int64_t>() < 0) return std::nullopt;
  const std::uint64_t v = j.get<std::uint64_t>();
  if (v > 0xffffffffull) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}

}  // namespace

bool offers_foxglove_subprotocol(std::string_view header) {
  std::size_t start = 0;
  while (start <= header.size()) {
    const std::size_t comma = std::min(header.find(',', start), header.size());
    std::string_view item = header.substr(start, comma - start);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (item == kFoxgloveSubprotocol) return true;
    start = comma + 1;
  }
  return false;
}

std::string foxglove_server_info(std::string_view name, std::string_view session_id) {
  return dump(Json{{"op", "serverInfo"},
                   {"name", name},
                   {"capabilities", Json::array()},
                   {"metadata", Json::object()},
                   {"sessionId", session_id}});
}

std::string foxglove_advertise(std::span<const FoxgloveChannel> channels) {
  Json list = Json::array();
  for (const FoxgloveChannel& c : channels) {
    list.push_back(Json{{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", c.encoding},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", c.schema_encoding}});
  }
  return dump(Json{{"op", "advertise"}, {"channels", std::move(list)}});
}

std::string foxglove_status(int level, std::string_view message) {
  return dump(Json{{"op", "status"}, {"level", level}, {"message", message}});
}

void foxglove_message_data(std::uint32_t subscription_id, std::uint64_t time_ns, std::span<const std::uint8_t> payload,
                           std::string& frame) {
  frame.clear();
  frame.reserve(13 + payload.size());
  frame.push_back(0x01);
  put_le(frame, subscription_id, 4);
  put_le(frame, time_ns, 8);
  frame.append(reinterpret_cast<const char*>(payload.data()), payload.size());
}

FoxgloveClientState::FoxgloveClientState(std::vector<std::uint32_t> channel_ids) : channel_ids_(std::move(channel_ids)) {}

std::optional<std::uint32_t> FoxgloveClientState::subscription_of(std::uint32_t channel_id) const {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> FoxgloveClientState::on_text(std::string_view text) {
  std::vector<std::string> replies;
  const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
    replies.push_back(foxglove_status(2, "not a JSON object with a string \"op\""));
    return replies;
  }
  const std::string op = j["op"].get<std::string>();
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      replies.push_back(foxglove_status(2, "subscribe: no \"subscriptions\" array"));
      return replies;
    }
    for (const Json& s : j["subscriptions"]) {
      const auto id = s.is_object() && s.contains("id") ? id_of(s["id"]) : std::nullopt;
      const auto channel = s.is_object() && s.contains("channelId") ? id_of(s["channelId"]) : std::nullopt;
      if (!id || !channel) {
        replies.push_back(foxglove_status(2, "subscribe: each subscription needs an \"id\" and a \"channelId\" (uint32)"));
      } else if (std::find(channel_ids_.begin(), channel_ids_.end(), *channel) == channel_ids_.end()) {
        replies.push_back(foxglove_status(2, "subscribe: no channel " + std::to_string(*channel)));
      } else if (by_subscription_.count(*id) != 0) {
        replies.push_back(foxglove_status(2, "subscribe: subscription id " + std::to_string(*id) + " is in use"));
      } else if (by_channel_.count(*channel) != 0) {
        replies.push_back(foxglove_status(2, "subscribe: channel " + std::to_string(*channel) +
                                                 " is subscribed already (one subscription per channel)"));
      } else {
        by_subscription_[*id] = *channel;
        by_channel_[*channel] = *id;
      }
    }
  } else if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      replies.push_back(foxglove_status(2, "unsubscribe: no \"subscriptionIds\" array"));
      return replies;
    }
    for (const Json& s : j["subscriptionIds"]) {
      const auto id = id_of(s);
      const auto it = id ? by_subscription_.find(*id) : by_subscription_.end();
      if (it == by_subscription_.end()) {
        replies.push_back(foxglove_status(1, "unsubscribe: no subscription " + (id ? std::to_string(*id) : s.dump())));
        continue;
      }
      by_channel_.erase(it->second);
      by_subscription_.erase(it);
    }
  } else {
    // Client publishing, parameters, services, the connection graph and
    // assets: serverInfo announced none of them.
    replies.push_back(foxglove_status(1, "'" + op + "' is not supported by this server (it only streams)"));
  }
  return replies;
}

}  // namespace amc::monitor
