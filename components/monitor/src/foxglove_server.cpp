// Boost.Beast's WebSocket server, as its examples build one: an acceptor,
// one session per connection reading the HTTP upgrade itself (to check the
// subprotocol before accepting), an asynchronous read loop and a write
// queue. Everything of a session runs on the one I/O thread; publish()
// reaches it through post().
#include "amc/monitor/foxglove_server.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "amc/common/log.hpp"

namespace amc::monitor {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

struct Outgoing {
  std::string data;
  bool binary = false;
};

}  // namespace

struct FoxgloveServer::Impl {
  class Session;

  Settings settings;
  std::vector<FoxgloveChannel> channels;
  std::vector<std::uint32_t> channel_ids;
  std::string server_info, advertise;
  net::io_context io;
  tcp::acceptor acceptor{io};
  std::set<std::shared_ptr<Session>> sessions;  // the I/O thread's
  std::atomic<std::size_t> connected{0};  // sessions past the handshake
  std::atomic<std::size_t> live{0};       // sessions, handshake or not
  std::atomic<std::uint64_t> clients_connected{0}, clients_refused{0}, messages_sent{0}, messages_dropped{0};
  std::thread thread;

  void accept();
  void deliver(std::uint32_t channel_id, std::uint64_t time_ns, const std::vector<std::uint8_t>& payload);
};

class FoxgloveServer::Impl::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Impl& server, tcp::socket socket)
      : server_(server), ws_(std::move(socket)), state_(server.channel_ids) {}

  void start() {
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));  // for the upgrade request
    http::async_read(ws_.next_layer(), buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
  }

  void close() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  // A message of a channel, if this client subscribed to it.
  void deliver(std::uint32_t channel_id, std::uint64_t time_ns, const std::vector<std::uint8_t>& payload) {
    if (!open_) return;
    const auto subscription = state_.subscription_of(channel_id);
    if (!subscription) return;
    if (queued_bytes_ + payload.size() + 13 > server_.settings.max_queued_bytes) {
      ++server_.messages_dropped;
      if (!told_dropping_) {
        told_dropping_ = true;
        queue(foxglove_status(1, "messages dropped: this client reads slower than they come"));
      }
      return;
    }
    Outgoing o;
    o.binary = true;
    foxglove_message_data(*subscription, time_ns, payload, o.data);
    push(std::move(o));
    ++server_.messages_sent;
  }

 private:
  void on_request(beast::error_code ec) {
    if (ec) return finish();
    const auto offered = request_[http::field::sec_websocket_protocol];
    if (!websocket::is_upgrade(request_) || !offers_foxglove_subprotocol(std::string_view(offered.data(), offered.size()))) {
      ++server_.clients_refused;
      auto response = std::make_shared<http::response<http::string_body>>(http::status::bad_request, request_.version());
      response->set(http::field::server, server_.settings.name);
      response->set(http::field::content_type, "text/plain");
      response->body() = "amc-monitor serve speaks the Foxglove WebSocket protocol: a WebSocket upgrade with "
                         "subprotocol foxglove.websocket.v1\n";
      response->prepare_payload();
      response->keep_alive(false);
      http::async_write(ws_.next_layer(), *response,
                        [self = shared_from_this(), response](beast::error_code, std::size_t) { self->finish(); });
      return;
    }
    beast::get_lowest_layer(ws_).expires_never();  // the WebSocket's own timeouts from here
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    const std::string name = server_.settings.name;
    ws_.set_option(websocket::stream_base::decorator([name](websocket::response_type& response) {
      response.set(http::field::server, name);
      response.set(http::field::sec_websocket_protocol, std::string(kFoxgloveSubprotocol));
    }));
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return finish();
    open_ = true;
    ++server_.clients_connected;
    ++server_.connected;
    queue(server_.server_info);
    queue(server_.advertise);
    read();
  }

  void read() {
    buffer_.clear();
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) return finish();
    if (ws_.got_text()) {
      const std::string text = beast::buffers_to_string(buffer_.data());
      for (std::string& reply : state_.on_text(text)) queue(std::move(reply));
    } else {
      queue(foxglove_status(1, "binary client messages are not supported (no clientPublish, no services)"));
    }
    read();
  }

  // A text of the protocol: always queued (they are small and few).
  void queue(std::string text) {
    Outgoing o;
    o.data = std::move(text);
    push(std::move(o));
  }

  void push(Outgoing o) {
    queued_bytes_ += o.data.size();
    queue_.push_back(std::move(o));
    if (!writing_) write();
  }

  void write() {
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (ec) return finish();
    queued_bytes_ -= queue_.front().data.size();
    queue_.pop_front();
    if (!queue_.empty()) write();
  }

  // The connection ended (or never became one): forget it.
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (open_) --server_.connected;
    open_ = false;  // the queue stays until the session goes: a write may still use its front
    server_.sessions.erase(shared_from_this());
    server_.live = server_.sessions.size();
  }

  Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  FoxgloveClientState state_;
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  bool open_ = false, writing_ = false, finished_ = false, told_dropping_ = false;
};

void FoxgloveServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      auto session = std::make_shared<Session>(*this, std::move(socket));
      sessions.insert(session);
      live = sessions.size();
      session->start();
    }
    accept();
  });
}

void FoxgloveServer::Impl::deliver(std::uint32_t channel_id, std::uint64_t time_ns,
                                   const std::vector<std::uint8_t>& payload) {
  // A copy: a session that ends while being served leaves the set.
  const auto now = sessions;
  for (const auto& s : now) s->deliver(channel_id, time_ns, payload);
}

FoxgloveServer::FoxgloveServer(Settings settings, std::vector<FoxgloveChannel> channels)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.settings = std::move(settings);
  s.channels = std::move(channels);
  for (const auto& c : s.channels) s.channel_ids.push_back(c.id);
  s.server_info = foxglove_server_info(
      s.settings.name, std::to_string(std::chrono::system_clock::now().time_since_epoch().count()));
  s.advertise = foxglove_advertise(s.channels);
  const std::string where = s.settings.address + ":" + std::to_string(s.settings.port);
  beast::error_code ec;
  const auto address = net::ip::make_address(s.settings.address, ec);
  if (ec) throw std::runtime_error("serve: '" + s.settings.address + "' is not an IP address");
  const tcp::endpoint endpoint(address, s.settings.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("serve: cannot listen on " + where + ": " + ec.message());
  s.accept();
  s.thread = std::thread([&s] {
    try {
      s.io.run();
    } catch (const std::exception& e) {  // a handler threw: the server stops, the monitor says why
      log::error("serve: the WebSocket server stopped: ", e.what());
    }
  });
}

FoxgloveServer::~FoxgloveServer() {
  Impl& s = *impl_;
  net::post(s.io, [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
    for (const auto& session : s.sessions) session->close();
  });
  // The sessions' handlers end with the closed sockets; stop() bounds the wait.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (s.live.load() != 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s.io.stop();
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t FoxgloveServer::port() const {
  beast::error_code ec;
  const auto endpoint = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

void FoxgloveServer::publish(std::uint32_t channel_id, std::uint64_t time_ns, std::span<const std::uint8_t> payload) {
  if (impl_->connected.load() == 0) return;  // nobody to send it to
  auto data = std::make_shared<const std::vector<std::uint8_t>>(payload.begin(), payload.end());
  net::post(impl_->io, [impl = impl_.get(), channel_id, time_ns, data] { impl->deliver(channel_id, time_ns, *data); });
}

std::size_t FoxgloveServer::clients() const { return impl_->connected.load(); }

FoxgloveServer::Counters FoxgloveServer::counters() const {
  return {impl_->clients_connected.load(), impl_->clients_refused.load(), impl_->messages_sent.load(),
          impl_->messages_dropped.load()};
}

}  // namespace amc::monitor
