// A Foxglove WebSocket server (foxglove.websocket.v1; the protocol itself in
// foxglove_protocol.hpp) on Boost.Beast: it advertises a fixed set of
// channels, takes clients' subscriptions, and sends each published message
// to the clients subscribed to its channel. One I/O thread of its own;
// publish() only hands the message over, so a slow client never holds up
// the caller (a DDS receive thread): a client whose queue is full loses
// messages, counted, and is told once by a status message.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "amc/monitor/foxglove_protocol.hpp"

namespace amc::monitor {

class FoxgloveServer {
 public:
  struct Settings {
    std::string address = "127.0.0.1";  // where to listen: loopback unless asked
    std::uint16_t port = 8765;          // 0: one the system picks (port() tells)
    std::string name = "amc-monitor";   // serverInfo's name
    std::size_t max_queued_bytes = 16u << 20;  // per client, beyond which its messages are dropped
  };
  struct Counters {
    std::uint64_t clients_connected = 0;  // since the start
    std::uint64_t clients_refused = 0;    // not a WebSocket upgrade, or without the subprotocol
    std::uint64_t messages_sent = 0;      // Message Data frames written to a client
    std::uint64_t messages_dropped = 0;   // not sent: the client's queue was full
  };

  // Listens at once; throws std::runtime_error saying where and why it cannot.
  FoxgloveServer(Settings settings, std::vector<FoxgloveChannel> channels);
  ~FoxgloveServer();  // closes every connection and joins the I/O thread
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  std::uint16_t port() const;
  // Sends payload on channel_id, stamped time_ns, to its subscribers. Any thread; copies the payload.
  void publish(std::uint32_t channel_id, std::uint64_t time_ns, std::span<const std::uint8_t> payload);
  std::size_t clients() const;  // connected now
  Counters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amc::monitor
