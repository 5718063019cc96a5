// A non-blocking UDP endpoint for the ITP link (plain POSIX sockets).
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <netinet/in.h>

namespace hubot::raven {

class UdpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class UdpSocket {
 public:
  /// Bound to `port` on all interfaces (0: any free port); throws UdpError naming the port.
  explicit UdpSocket(std::uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  std::uint16_t port() const { return port_; }
  /// Sends one datagram to host:port; false if the kernel refused it.
  bool send_to(const std::string& host, std::uint16_t port, std::span<const std::uint8_t> data);
  /// The next waiting datagram (its true size, even if larger than the buffer), or -1 if none.
  long receive(std::vector<std::uint8_t>& buffer);

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::string cached_host_;
  std::uint16_t cached_port_ = 0;
  sockaddr_in cached_{};
};

}  // namespace hubot::raven
