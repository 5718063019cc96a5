// A non-blocking UDP endpoint for the ITP link (plain POSIX sockets).
#pragma once

#include <functional>
#include <memory>

#include "hubot/raven/datagram.hpp"

namespace hubot::raven {

/// The IPv4 address of `host` (a name or dotted quad), host byte order; throws LinkError naming it.
std::uint32_t resolve_ipv4(const std::string& host);

/// The link's socket on `port`: in-process under the simulated clock (`in_process`), where
/// each arrival calls `arrived`; UDP otherwise, whose descriptor is handed to `watch` (to be
/// waited on: the runtime's on_readable). Throws LinkError naming the port.
std::unique_ptr<DatagramSocket> open_datagram_socket(std::uint16_t port, bool in_process,
                                                     std::function<void()> arrived,
                                                     const std::function<void(int fd)>& watch);

class UdpSocket final : public DatagramSocket {
 public:
  /// Bound to `port` on all interfaces (0: any free port); throws LinkError naming the port.
  explicit UdpSocket(std::uint16_t port);
  ~UdpSocket() override;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  std::uint16_t port() const override { return port_; }
  bool send_to(const Sender& to, std::span<const std::uint8_t> data) noexcept override;
  long receive(std::vector<std::uint8_t>& buffer, Sender* from = nullptr) override;
  /// The descriptor, to wait on (non-blocking).
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace hubot::raven
