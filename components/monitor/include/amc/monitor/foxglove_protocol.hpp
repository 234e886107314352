// The server's side of the Foxglove WebSocket protocol (subprotocol
// foxglove.websocket.v1, github.com/foxglove/ws-protocol docs/spec.md) for
// one client, without I/O: what to send when it connects (serverInfo,
// advertise), what its text messages ask (subscribe, unsubscribe), and the
// binary Message Data frame. The server (foxglove_server.hpp) carries the
// texts and frames; this says what they are.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace amc::monitor {

inline constexpr std::string_view kFoxgloveSubprotocol = "foxglove.websocket.v1";

struct FoxgloveChannel {
  std::uint32_t id = 0;
  std::string topic;            // "amc/state"
  std::string encoding;         // of the messages: "cdr", "json"
  std::string schema_name;      // "amc::msg::State", "foxglove.SceneUpdate"
  std::string schema;           // its text
  std::string schema_encoding;  // "omgidl", "jsonschema"
};

// Whether a Sec-WebSocket-Protocol header value (a comma-separated list) offers the subprotocol.
bool offers_foxglove_subprotocol(std::string_view header);

// The serverInfo text: name, no optional capability (the server only streams).
std::string foxglove_server_info(std::string_view name, std::string_view session_id);
// The advertise text of these channels.
std::string foxglove_advertise(std::span<const FoxgloveChannel> channels);
// A status text; level 0 info, 1 warning, 2 error.
std::string foxglove_status(int level, std::string_view message);
// A Message Data frame: opcode 0x01, the subscription id, the time (ns), the payload.
void foxglove_message_data(std::uint32_t subscription_id, std::uint64_t time_ns, std::span<const std::uint8_t> payload,
                           std::string& frame);

class FoxgloveClientState {
 public:
  explicit FoxgloveClientState(std::vector<std::uint32_t> channel_ids);

  // A text message from the client. Subscriptions to known channels start,
  // unsubscriptions end; anything the protocol does not allow or this server
  // does not do is answered with a status text (returned), never thrown.
  std::vector<std::string> on_text(std::string_view text);
  // The client's subscription to a channel, if it has one.
  std::optional<std::uint32_t> subscription_of(std::uint32_t channel_id) const;
  std::size_t subscriptions() const { return by_subscription_.size(); }

 private:
  std::vector<std::uint32_t> channel_ids_;
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> by_channel_;       // channel id -> subscription id
};

}  // namespace amc::monitor
