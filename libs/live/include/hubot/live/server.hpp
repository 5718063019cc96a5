// A Foxglove WebSocket server (protocol.hpp) on a TCP address, serving the channels it is given
// to every client that connects, on its own thread. publish() may be called from any thread:
// it never waits for a client — a client that reads too slowly loses samples beyond
// `max_buffered_bytes`, and they are counted. What a client may hold in the rig's process is
// bounded (its queue here, websocketpp's, and the one write in flight: three times the bound),
// so is the number of clients, and a handshake not finished in time is closed.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hubot/live/protocol.hpp"

namespace hubot::live {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< localhost by default; "0.0.0.0" opens it to the network
  std::uint16_t port = 8765;          ///< 0: any free port (see Server::port())
  std::string name = "hubot";
  std::map<std::string, std::string> metadata;
  std::uint64_t max_buffered_bytes = 4 * 1024 * 1024;  ///< per client, before samples are dropped
  std::size_t max_clients = 16;                        ///< more are refused (HTTP 503)
  int handshake_timeout_ms = 5000;  ///< a connection not a client by then is closed
};

/// What the server has done, per client and in all.
struct ServerCounts {
  std::size_t clients = 0;  ///< connected now
  std::size_t served = 0;   ///< connected since the start
  std::size_t refused = 0;  ///< turned away: max_clients were connected
  std::uint64_t sent = 0, dropped = 0;
  std::uint64_t buffered =
      0;  ///< bytes waiting for the clients connected now (ours and websocketpp's queues)
};

class Server {
 public:
  /// Listens at once; throws std::runtime_error naming the address and why it cannot.
  Server(const ServerOptions& options, std::vector<Channel> channels,
         std::vector<Parameter> parameters);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  /// A channel more (a topic that appeared), advertised to the clients connected now and later.
  void add_channel(Channel channel);
  /// A sample of a channel, to every client subscribed to it.
  void publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, const std::uint8_t* payload,
               std::size_t size);
  /// The server's time (the graph's clock), to every client.
  void publish_time(std::uint64_t time_ns);
  ServerCounts counts() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hubot::live
