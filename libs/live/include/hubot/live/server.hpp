// A Foxglove WebSocket server (protocol.hpp) on a TCP address, serving the channels it is given
// to every client that connects, on its own thread. publish() may be called from any thread:
// it never waits for a client — a client that reads too slowly loses samples beyond
// `max_buffered_bytes`, and they are counted.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <map>
#include <string>
#include <vector>

#include "hubot/live/protocol.hpp"

namespace hubot::live {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< localhost by default; "0.0.0.0" opens it to the network
  std::uint16_t port = 8765;           ///< 0: any free port (see Server::port())
  std::string name = "hubot";
  std::map<std::string, std::string> metadata;
  std::uint64_t max_buffered_bytes = 4 * 1024 * 1024;  ///< per client, before samples are dropped
};

/// What the server has done, per client and in all.
struct ServerCounts {
  std::size_t clients = 0;  ///< connected now
  std::size_t served = 0;   ///< connected since the start
  std::uint64_t sent = 0, dropped = 0;
};

class Server {
 public:
  /// Listens at once; throws std::runtime_error naming the address and why it cannot.
  Server(const ServerOptions& options, std::vector<Channel> channels, std::vector<Parameter> parameters);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  /// A channel more (a topic that appeared), advertised to the clients connected now and later.
  void add_channel(Channel channel);
  /// A sample of a channel, to every client subscribed to it.
  void publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, const std::uint8_t* payload, std::size_t size);
  /// The server's time (the graph's clock), to every client.
  void publish_time(std::uint64_t time_ns);
  ServerCounts counts() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hubot::live
