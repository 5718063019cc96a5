// The foxglove_bridge component on the wall clock: a topic another participant writes is
// advertised to a Foxglove WebSocket client with its type's self-contained IDL, and once
// subscribed the client gets each sample's CDR payload byte for byte as it travelled; the
// graph's parameters are offered read-only. The client here speaks the protocol over a plain
// socket (RFC 6455 framing, the foxglove.websocket.v1 subprotocol), as a viewer does.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hubot/idl/msgs.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/qos.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using ::testing::HasSubstr;

/// A free TCP port of the loopback (bound, read, closed).
std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// A WebSocket client over a blocking socket with a receive timeout.
class Viewer {
 public:
  explicit Viewer(std::uint16_t port) {
    for (int i = 0; i < 50 && fd_ < 0; ++i) {  // until the bridge listens
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(port);
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
        fd_ = fd;
      } else {
        ::close(fd);
        std::this_thread::sleep_for(100ms);
      }
    }
    if (fd_ < 0) return;
    timeval tv{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const std::string hello =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
    ::send(fd_, hello.data(), hello.size(), 0);
    while (response_.find("\r\n\r\n") == std::string::npos) {
      char c;
      if (::recv(fd_, &c, 1, 0) != 1) break;
      response_ += c;
    }
  }
  ~Viewer() {
    if (fd_ >= 0) ::close(fd_);
  }
  const std::string& response() const { return response_; }

  struct Frame {
    int opcode = 0;
    std::string payload;
  };
  /// The next data frame (text 1, binary 2), or nullopt on timeout.
  std::optional<Frame> next() {
    for (;;) {
      unsigned char h[2];
      if (!read(h, 2)) return std::nullopt;
      std::uint64_t n = h[1] & 0x7F;
      if (n == 126) {
        unsigned char l[2];
        if (!read(l, 2)) return std::nullopt;
        n = (std::uint64_t{l[0]} << 8) | l[1];
      } else if (n == 127) {
        unsigned char l[8];
        if (!read(l, 8)) return std::nullopt;
        n = 0;
        for (unsigned char b : l) n = (n << 8) | b;
      }
      Frame f;
      f.opcode = h[0] & 0x0F;
      f.payload.resize(n);
      if (n > 0 && !read(f.payload.data(), n)) return std::nullopt;
      if (f.opcode == 1 || f.opcode == 2) return f;  // pings and the like are not data
    }
  }
  /// A text frame, masked as a client's must be.
  void send_text(const std::string& text) {
    std::string f;
    f += static_cast<char>(0x81);
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    if (text.size() < 126) {
      f += static_cast<char>(0x80 | text.size());
    } else {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>((text.size() >> 8) & 0xFF);
      f += static_cast<char>(text.size() & 0xFF);
    }
    for (unsigned char m : mask) f += static_cast<char>(m);
    for (std::size_t i = 0; i < text.size(); ++i) f += static_cast<char>(text[i] ^ mask[i % 4]);
    ::send(fd_, f.data(), f.size(), 0);
  }

 private:
  bool read(void* out, std::size_t n) {
    auto* p = static_cast<char*>(out);
    while (n > 0) {
      const ssize_t r = ::recv(fd_, p, n, 0);
      if (r <= 0) return false;
      p += r;
      n -= static_cast<std::size_t>(r);
    }
    return true;
  }
  int fd_ = -1;
  std::string response_;
};

TEST(FoxgloveBridge, AViewerIsAdvertisedAnotherParticipantsTopicAndGetsItsPayloadsByteForByte) {
  const std::uint16_t port = free_port();
  auto h = hubot::testing::Harness::on_wall_clock(
      "foxglove_bridge", "{port: " + std::to_string(port) + ", discovery_period: 0.1}", "bridge");
  // The pedals, written by another participant on the domain (the console's process).
  hubot::DdsSession console(h->process().dds().domain(), "console");
  auto writer =
      console.create_writer("console/pedals", std::string(hubot::type_name_of<hubot::msg::Pedals>),
                            hubot::builtin_qos_profiles().at("default"));
  hubot::msg::Pedals pedals;
  pedals.takeover(true);
  pedals.header().seq(7);
  const std::vector<std::uint8_t> bytes =
      hubot::testing::detail::serialize("hubot::msg::Pedals", &pedals);
  h->process().start();

  Viewer viewer(port);
  ASSERT_THAT(viewer.response(), HasSubstr("101 Switching Protocols")) << viewer.response();
  ASSERT_THAT(viewer.response(), HasSubstr("foxglove.websocket.v1"));
  // serverInfo, then channels as topics are found: write until the pedals are advertised.
  std::optional<std::uint32_t> channel;
  std::string schema;
  for (int i = 0; i < 50 && !channel; ++i) {
    writer->write_raw(bytes);
    while (auto f = viewer.next()) {
      if (f->opcode != 1) continue;
      const json m = json::parse(f->payload);
      if (m["op"] == "advertise")
        for (const auto& c : m["channels"])
          if (c["topic"] == "console/pedals") {
            channel = c["id"].get<std::uint32_t>();
            schema = c["schema"].get<std::string>();
            EXPECT_EQ(c["encoding"], "cdr");
            EXPECT_EQ(c["schemaEncoding"], "omgidl");
            EXPECT_EQ(c["schemaName"], "hubot::msg::Pedals");
          }
      if (channel) break;
    }
  }
  ASSERT_TRUE(channel) << "console/pedals advertised";
  EXPECT_THAT(schema, HasSubstr("struct Pedals"));
  viewer.send_text(json{{"op", "subscribe"},
                        {"subscriptions", json::array({{{"id", 42}, {"channelId", *channel}}})}}
                       .dump());
  // Binary frames are message data (opcode 1) and the graph's time (opcode 2, 20 Hz).
  std::optional<std::string> data;
  for (int i = 0; i < 200 && !data; ++i) {
    if (i % 10 == 0) writer->write_raw(bytes);
    if (auto f = viewer.next(); f && f->opcode == 2 && !f->payload.empty() && f->payload[0] == 1)
      data = f->payload;
  }
  h->process().stop();
  ASSERT_TRUE(data) << "a message data frame";
  // opcode 1, subscription id (u32 LE), receive time (u64 LE), then the payload as it travelled.
  ASSERT_GE(data->size(), 13u);
  EXPECT_EQ(static_cast<unsigned char>((*data)[0]), 1);
  std::uint32_t subscription = 0;
  std::memcpy(&subscription, data->data() + 1, 4);
  EXPECT_EQ(subscription, 42u);
  EXPECT_EQ(std::vector<std::uint8_t>(data->begin() + 13, data->end()), bytes);
}

}  // namespace
