// Datagram endpoints for the ITP link: one interface, two ways to carry it. Over UDP between
// processes and machines (the rig, the wall clock), and inside one process (LocalSocket) for
// graphs on the deterministic simulated clock, where a send is delivered at once and the
// receiver is told, so that a simulated trial is a function of its graph alone.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hubot::raven {

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a datagram came from: an IPv4 address (host byte order) and a port.
struct Sender {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  bool operator==(const Sender&) const = default;
};

/// "10.0.0.5:36000"
std::string to_string(const Sender& s);

/// 127.0.0.1, host byte order.
inline constexpr std::uint32_t kLoopback = 0x7F000001;

class DatagramSocket {
 public:
  virtual ~DatagramSocket() = default;
  virtual std::uint16_t port() const = 0;
  /// Sends one datagram to `to` (resolved beforehand: resolve_ipv4); false if it could not be
  /// sent (no receiver, full queue). Never throws: the control loop's way out.
  virtual bool send_to(const Sender& to, std::span<const std::uint8_t> data) noexcept = 0;
  /// The next waiting datagram (its true size, even if larger than the buffer), or -1 if none;
  /// `from` (if given) is where it came from.
  virtual long receive(std::vector<std::uint8_t>& buffer, Sender* from = nullptr) = 0;
};

/// An endpoint bound to a port number inside this process. A datagram sent to a port that no
/// LocalSocket holds is dropped (send_to returns false), as UDP would; the address is ignored.
class LocalSocket final : public DatagramSocket {
 public:
  /// Throws LinkError if another LocalSocket holds `port` (0 is refused: no free-port search).
  explicit LocalSocket(std::uint16_t port);
  ~LocalSocket() override;
  LocalSocket(const LocalSocket&) = delete;
  LocalSocket& operator=(const LocalSocket&) = delete;

  std::uint16_t port() const override { return port_; }
  bool send_to(const Sender& to, std::span<const std::uint8_t> data) noexcept override;
  /// In-process datagrams come from 127.0.0.1 and the sending LocalSocket's port.
  long receive(std::vector<std::uint8_t>& buffer, Sender* from = nullptr) override;
  /// Called after each datagram is queued for this socket (on the sender's thread).
  void on_arrival(std::function<void()> callback);

  static constexpr std::size_t kQueueLimit = 4096;  ///< datagrams held before new ones are dropped
  struct Impl;                                      ///< the queue (opaque)

 private:
  std::uint16_t port_;
  Impl* impl_;
};

}  // namespace hubot::raven
