// The Foxglove WebSocket server's transport: websocketpp on standalone asio, one thread.
#include "hubot/live/server.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace hubot::live {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

struct Server::Impl {
  ServerOptions options;
  std::vector<Channel> channels;
  std::vector<Parameter> parameters;
  WsServer ws;
  std::thread thread;
  std::atomic<bool> stopped{false};
  std::uint16_t port = 0;

  // Every call into websocketpp happens on the server's thread (websocketpp reads its send
  // queue's size without a lock). Other threads queue frames here and post a drain.
  struct Client {
    WsServer::connection_ptr connection;
    Session session;
    std::deque<std::pair<std::string, websocketpp::frame::opcode::value>> pending;
    std::uint64_t pending_bytes = 0;
    std::uint64_t buffered = 0;  // websocketpp's send queue, as last read on the server's thread
  };
  mutable std::mutex mutex;  // clients, each client's session and queue, drain_posted
  std::map<Handle, Client, std::owner_less<Handle>> clients;
  bool drain_posted = false;
  std::uint64_t sent_gone = 0, dropped_gone = 0;  // of clients that have left
  std::size_t served = 0, refused = 0;

  static void send_now(const WsServer::connection_ptr& c, const std::string& data,
                       websocketpp::frame::opcode::value op) {
    c->send(data, op);  // returns an error for a connection closing meanwhile: nothing to do
  }

  /// Queues a frame for a client (under `mutex`) and makes sure a drain is posted.
  void queue(Client& c, std::string frame, websocketpp::frame::opcode::value op) {
    c.pending_bytes += frame.size();
    c.pending.emplace_back(std::move(frame), op);
    if (!drain_posted) {
      drain_posted = true;
      asio::post(ws.get_io_service(), [this] { drain(); });
    }
  }

  /// On the server's thread: hands every queued frame to websocketpp.
  void drain() {
    std::vector<std::pair<WsServer::connection_ptr, decltype(Client::pending)>> out;
    {
      std::lock_guard<std::mutex> lock(mutex);
      drain_posted = false;
      for (auto& [h, c] : clients) {
        // websocketpp hands its whole queue to one write, whose bytes it no longer counts: a
        // client whose queue is not empty gets nothing more until it is, and what waits here
        // stays within the bound (admit).
        if (c.pending.empty() || c.connection->get_buffered_amount() > 0) continue;
        out.emplace_back(c.connection, std::move(c.pending));
        c.pending.clear();
        c.pending_bytes = 0;
      }
    }
    for (const auto& [connection, frames] : out)
      for (const auto& [frame, op] : frames) send_now(connection, frame, op);
    std::lock_guard<std::mutex> lock(mutex);
    for (auto& [h, c] : clients) c.buffered = c.connection->get_buffered_amount();
  }

  void on_open(Handle h) {
    websocketpp::lib::error_code ec;
    const auto c = ws.get_con_from_hdl(h, ec);
    if (ec) return;
    send_now(
        c,
        server_info(options.name, {"time", "parameters"}, options.metadata,
                    std::to_string(std::chrono::system_clock::now().time_since_epoch().count())),
        websocketpp::frame::opcode::text);
    std::lock_guard<std::mutex> lock(mutex);
    send_now(c, advertise(channels), websocketpp::frame::opcode::text);
    clients.emplace(h, Client{c, Session(&channels, &parameters), {}, 0, 0});
    ++served;
  }

  void on_close(Handle h) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = clients.find(h);
    if (it == clients.end()) return;
    sent_gone += it->second.session.sent();
    dropped_gone += it->second.session.dropped();
    clients.erase(it);
  }

  void on_message(Handle h, WsServer::message_ptr m) {
    std::vector<std::string> replies;
    WsServer::connection_ptr c;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = clients.find(h);
      if (it == clients.end()) return;
      c = it->second.connection;
      const std::string& data = m->get_payload();
      replies = m->get_opcode() == websocketpp::frame::opcode::text
                    ? it->second.session.handle(data)
                    : it->second.session.handle_binary(
                          reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
    }
    for (const auto& r : replies) send_now(c, r, websocketpp::frame::opcode::text);
  }

  /// Only clients that speak the protocol: the subprotocol is chosen, or the handshake refused.
  bool validate(Handle h) {
    websocketpp::lib::error_code ec;
    const auto c = ws.get_con_from_hdl(h, ec);
    if (ec) return false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (clients.size() >= options.max_clients) {
        ++refused;
        c->set_status(websocketpp::http::status_code::service_unavailable);
        return false;
      }
    }
    for (const auto& p : c->get_requested_subprotocols())
      if (p == kSubprotocol) {
        c->select_subprotocol(kSubprotocol, ec);
        return !ec;
      }
    return false;
  }
};

Server::Server(const ServerOptions& options, std::vector<Channel> channels,
               std::vector<Parameter> parameters)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  s.channels = std::move(channels);
  s.parameters = std::move(parameters);
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  websocketpp::lib::error_code ec;
  s.ws.init_asio(ec);
  if (ec) throw std::runtime_error("live view: " + ec.message());
  s.ws.set_reuse_addr(true);
  s.ws.set_open_handshake_timeout(options.handshake_timeout_ms);
  s.ws.set_close_handshake_timeout(options.handshake_timeout_ms);
  s.ws.set_validate_handler([&s](Handle h) { return s.validate(h); });
  s.ws.set_open_handler([&s](Handle h) { s.on_open(h); });
  s.ws.set_close_handler([&s](Handle h) { s.on_close(h); });
  s.ws.set_fail_handler([&s](Handle h) { s.on_close(h); });
  s.ws.set_message_handler([&s](Handle h, WsServer::message_ptr m) { s.on_message(h, m); });
  asio::error_code aec;
  const auto address = asio::ip::make_address(options.address, aec);
  if (aec) throw std::runtime_error("live view: '" + options.address + "' is not an IP address");
  s.ws.listen(asio::ip::tcp::endpoint(address, options.port), ec);
  if (ec)
    throw std::runtime_error("live view: cannot listen on " + options.address + ":" +
                             std::to_string(options.port) + ": " + ec.message());
  s.ws.start_accept(ec);
  if (ec) throw std::runtime_error("live view: " + ec.message());
  asio::error_code lec;
  s.port = s.ws.get_local_endpoint(lec).port();
  s.thread = std::thread([&s] {
    s.ws.run();
    s.stopped = true;
  });
}

Server::~Server() {
  Impl& s = *impl_;
  // On the server's thread: no new clients, and each one told the graph stops.
  asio::post(s.ws.get_io_service(), [&s] {
    websocketpp::lib::error_code ec;
    s.ws.stop_listening(ec);
    std::lock_guard<std::mutex> lock(s.mutex);
    for (auto& [h, c] : s.clients)
      c.connection->close(websocketpp::close::status::going_away, "the graph stops", ec);
  });
  // The thread ends when the last connection has closed; a client that does not answer the
  // close is not waited for beyond a second.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (!s.stopped && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  s.ws.stop();
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t Server::port() const { return impl_->port; }

void Server::add_channel(Channel channel) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  const std::string text = advertise({channel});
  s.channels.push_back(std::move(channel));
  for (auto& [h, c] : s.clients) s.queue(c, text, websocketpp::frame::opcode::text);
}

void Server::publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                     const std::uint8_t* payload, std::size_t size) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  for (auto& [h, c] : s.clients) {
    const auto sub = c.session.subscription_of(channel_id);
    if (!sub || !c.session.admit(c.pending_bytes + c.buffered, s.options.max_buffered_bytes))
      continue;
    std::string frame;
    message_data(*sub, receive_time_ns, payload, size, frame);
    s.queue(c, std::move(frame), websocketpp::frame::opcode::binary);
  }
}

void Server::publish_time(std::uint64_t time_ns) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  // What was held back for a client that had not taken the last is handed over once it has.
  if (!s.drain_posted) {
    s.drain_posted = true;
    asio::post(s.ws.get_io_service(), [&s] { s.drain(); });
  }
  for (auto& [h, c] : s.clients) {
    if (c.pending_bytes + c.buffered > s.options.max_buffered_bytes)
      continue;  // a slow client: the next one
    std::string frame;
    time_data(time_ns, frame);
    s.queue(c, std::move(frame), websocketpp::frame::opcode::binary);
  }
}

ServerCounts Server::counts() const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  ServerCounts n{s.clients.size(), s.served, s.refused, s.sent_gone, s.dropped_gone, 0};
  for (const auto& [h, c] : s.clients) {
    n.sent += c.session.sent();
    n.dropped += c.session.dropped();
    n.buffered += c.pending_bytes + c.buffered;
  }
  return n;
}

}  // namespace hubot::live
