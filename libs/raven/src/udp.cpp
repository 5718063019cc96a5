#include "hubot/raven/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hubot::raven {

UdpSocket::UdpSocket(std::uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw LinkError(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw LinkError("cannot bind UDP port " + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpSocket::send_to(const Sender& to, std::span<const std::uint8_t> data) noexcept {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(to.address);
  a.sin_port = htons(to.port);
  const ssize_t n =
      ::sendto(fd_, data.data(), data.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  return n == static_cast<ssize_t>(data.size());
}

long UdpSocket::receive(std::vector<std::uint8_t>& buffer, Sender* from) {
  // MSG_TRUNC: the datagram's real size, so that an oversized one is seen as such.
  sockaddr_in a{};
  socklen_t len = sizeof a;
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&a), &len);
  if (n < 0) return -1;
  if (from) *from = Sender{ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
  return static_cast<long>(n);
}

std::unique_ptr<DatagramSocket> open_datagram_socket(std::uint16_t port, bool in_process,
                                                     std::function<void()> arrived,
                                                     const std::function<void(int fd)>& watch) {
  if (in_process) {
    auto local = std::make_unique<LocalSocket>(port);
    local->on_arrival(std::move(arrived));
    return local;
  }
  auto udp = std::make_unique<UdpSocket>(port);
  watch(udp->fd());
  return udp;
}

std::uint32_t resolve_ipv4(const std::string& host) {
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res)
    throw LinkError("cannot resolve host '" + host + "'");
  const std::uint32_t a = ntohl(reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr.s_addr);
  ::freeaddrinfo(res);
  return a;
}

std::string to_string(const Sender& s) {
  return std::to_string(s.address >> 24) + "." + std::to_string((s.address >> 16) & 255) + "." +
         std::to_string((s.address >> 8) & 255) + "." + std::to_string(s.address & 255) + ":" +
         std::to_string(s.port);
}

}  // namespace hubot::raven
