// The live view's server on a real socket (loopback), with a websocketpp client: the handshake,
// what a new client is sent, a subscription's samples byte for byte, and a client that does not
// read losing samples, counted, while publish() goes on.
#include "hubot/live/server.hpp"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_client.hpp"

namespace {

using hubot::live::testing::TestClient;
using nlohmann::json;

hubot::live::ServerOptions any_port() {
  hubot::live::ServerOptions o;
  o.port = 0;
  o.name = "test";
  return o;
}

TEST(LiveServer, ANewClientIsToldTheServerAndItsChannelsAndGetsTheSamplesItSubscribedTo) {
  hubot::live::Server server(
      any_port(), {{1, "robot/measured_cp", "cdr", "T", "struct T { double x; };", "omgidl"}}, {});
  ASSERT_GT(server.port(), 0);
  TestClient client(server.port());
  ASSERT_TRUE(client.wait_open());
  const auto hello = client.texts(2);
  ASSERT_GE(hello.size(), 2u);
  EXPECT_EQ(json::parse(hello[0])["op"], "serverInfo");
  const json ad = json::parse(hello[1]);
  EXPECT_EQ(ad["op"], "advertise");
  EXPECT_EQ(ad["channels"][0]["topic"], "robot/measured_cp");
  server.add_channel({2, "arbiter/state", "cdr", "U", "struct U { long y; };", "omgidl"});
  EXPECT_EQ(json::parse(client.texts(3).at(2))["channels"][0]["topic"], "arbiter/state");
  client.send(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":1}]})");
  const std::uint8_t payload[] = {0, 1, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8};
  for (int i = 0; i < 50 && server.counts().sent == 0; ++i) {  // until the subscription has arrived
    server.publish(1, 1234, payload, sizeof payload);
    server.publish(2, 1234, payload, sizeof payload);  // not subscribed: not sent
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto frames = client.binaries(1);
  ASSERT_FALSE(frames.empty());
  const std::string& f = frames.front();
  ASSERT_EQ(f.size(), 13u + sizeof payload);
  EXPECT_EQ(f[0], 0x01);
  EXPECT_EQ(static_cast<unsigned char>(f[1]), 5);  // subscription id 5, little-endian
  EXPECT_EQ(static_cast<unsigned char>(f[5]), 1234 & 0xff);
  EXPECT_EQ(f.substr(13), std::string(reinterpret_cast<const char*>(payload), sizeof payload));
  server.publish_time(99);
  bool time_seen = false;
  for (const auto& b : client.binaries(frames.size() + 1))
    time_seen |= b.size() == 9 && b[0] == 0x02;
  EXPECT_TRUE(time_seen);
}

TEST(LiveServer, AClientWithoutTheSubprotocolIsRefused) {
  hubot::live::Server server(any_port(), {}, {});
  TestClient client(server.port(), "");
  EXPECT_FALSE(client.wait_open());
  EXPECT_EQ(server.counts().clients, 0u);
}

TEST(LiveServer, AnAddressThatCannotBeHeldIsAClearError) {
  hubot::live::ServerOptions o = any_port();
  o.address = "not-an-address";
  EXPECT_THROW(
      {
        try {
          hubot::live::Server s(o, {}, {});
        } catch (const std::runtime_error& e) {
          EXPECT_THAT(e.what(), ::testing::HasSubstr("'not-an-address' is not an IP address"));
          throw;
        }
      },
      std::runtime_error);
  hubot::live::Server first(any_port(), {}, {});
  o.address = "127.0.0.1";
  o.port = first.port();
  EXPECT_THROW(hubot::live::Server second(o, {}, {}), std::runtime_error);  // the port is taken
}

/// A client's opening handshake, the Foxglove subprotocol asked for.
const std::string kHandshake =
    "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
    "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";

/// A TCP connection to the server on loopback (-1 if it cannot be made); `receive_buffer` > 0
/// sets a small receive buffer first, so that the server's side fills up soon.
int connect_loopback(std::uint16_t port, int receive_buffer = 0) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (receive_buffer > 0)
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

/// A client that completes the handshake, subscribes, and then never reads its socket.
int stalled_client(std::uint16_t port) {
  const int fd = connect_loopback(port, 4096);
  if (fd < 0) return -1;
  const std::string hello = kHandshake;
  if (write(fd, hello.data(), hello.size()) != static_cast<ssize_t>(hello.size())) return -1;
  std::string reply;
  char c;
  while (reply.find("\r\n\r\n") == std::string::npos && read(fd, &c, 1) == 1) reply += c;
  // A masked text frame (clients must mask): subscribe to channel 1 as subscription 0.
  const std::string text = R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1}]})";
  std::string frame = {
      static_cast<char>(0x81), static_cast<char>(0x80 | text.size()), 0, 0, 0, 0};  // mask key 0
  frame += text;
  if (write(fd, frame.data(), frame.size()) != static_cast<ssize_t>(frame.size())) return -1;
  return fd;
}

TEST(LiveServer, AClientThatDoesNotReadLosesSamplesCountedAndPublishGoesOn) {
  hubot::live::ServerOptions o = any_port();
  o.max_buffered_bytes = 1 << 20;
  hubot::live::Server server(
      o, {{1, "camera/stereo", "cdr", "T", "struct T { double x; };", "omgidl"}}, {});
  const int fd = stalled_client(server.port());
  ASSERT_GE(fd, 0);
  const std::vector<std::uint8_t> image(100000, 7);
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t published = 0;
  while (server.counts().dropped == 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(20)) {
    server.publish(1, published, image.data(), image.size());
    ++published;
    if (published % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto n = server.counts();
  EXPECT_GT(n.dropped, 0u) << published << " published";
  EXPECT_GT(n.sent, 0u);
  EXPECT_LE(n.sent + n.dropped, published);  // those before the subscription arrived: neither
  // What waits for the client stays about the bound, not everything published.
  EXPECT_LT(n.sent * image.size(), 64u << 20);
  close(fd);
}

#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr std::uint64_t kShadowFactor = 4;
#else
constexpr std::uint64_t kShadowFactor = 1;
#endif

/// The resident memory of this process [bytes].
std::uint64_t resident_bytes() {
  std::ifstream f("/proc/self/statm");
  std::uint64_t pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

TEST(LiveServer, ManyClientsThatNeverReadHoldABoundedTotalAndTheRestAreTurnedAway) {
  // 150 clients that subscribed and never read took the rig's process from 158 MB to 4.1 GB.
  hubot::live::ServerOptions o = any_port();
  o.max_buffered_bytes = 1 << 20;
  o.max_clients = 4;
  hubot::live::Server server(
      o, {{1, "camera/stereo", "cdr", "T", "struct T { double x; };", "omgidl"}}, {});
  std::vector<int> fds;
  for (int i = 0; i < 4; ++i) {
    fds.push_back(stalled_client(server.port()));
    ASSERT_GE(fds.back(), 0);
  }
  // The fifth is turned away at its handshake.
  const int fifth = connect_loopback(server.port());
  ASSERT_GE(fifth, 0);
  const std::string hello = kHandshake;
  ASSERT_EQ(write(fifth, hello.data(), hello.size()), static_cast<ssize_t>(hello.size()));
  std::string reply;
  char c;
  while (reply.find("\r\n") == std::string::npos && read(fifth, &c, 1) == 1) reply += c;
  EXPECT_THAT(reply, ::testing::HasSubstr("503"));
  close(fifth);
  // 400 MB published to them, each frame 100 KB, with the time at 20 Hz's pace.
  const std::uint64_t before = resident_bytes();
  const std::vector<std::uint8_t> image(100000, 7);
  for (int i = 0; i < 4000; ++i) {
    server.publish(1, static_cast<std::uint64_t>(i), image.data(), image.size());
    if (i % 50 == 0) {
      server.publish_time(static_cast<std::uint64_t>(i));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto n = server.counts();
  const std::uint64_t grown = resident_bytes() > before ? resident_bytes() - before : 0;
  EXPECT_EQ(n.clients, 4u);
  EXPECT_EQ(n.refused, 1u);
  EXPECT_GT(n.dropped, 4u * 3000u) << "most of what was published was dropped";
  // Counted: ours (the bound and the one message that crossed it) and websocketpp's queue (what
  // one drain handed it, as much), each client.
  EXPECT_LE(n.buffered, 4u * 2u * (o.max_buffered_bytes + image.size())) << "what waits, counted";
  // Each client's queue here, websocketpp's, and one write in flight: at most three bounds each
  // (a sanitizer's shadow memory grows with them, up to four times: 400 MB were published).
  EXPECT_LT(grown, kShadowFactor * (4u * 3u * o.max_buffered_bytes + (16u << 20)))
      << grown << " bytes more resident";
  for (const int fd : fds) close(fd);
}

TEST(LiveServer, AConnectionThatNeverFinishesItsHandshakeIsClosed) {
  // A slowloris: connections that say nothing once held the server.
  hubot::live::ServerOptions o = any_port();
  o.handshake_timeout_ms = 300;
  hubot::live::Server server(o, {}, {});
  const int fd = connect_loopback(server.port());
  ASSERT_GE(fd, 0);
  ASSERT_EQ(write(fd, "GET / HTTP/1.1\r\n", 16), 16);  // and nothing more
  timeval limit{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  const auto start = std::chrono::steady_clock::now();
  char buffer[512];
  while (read(fd, buffer, sizeof buffer) > 0) {
  }
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(waited, 4.0) << "the server never closed a half-made handshake";
  close(fd);
  // And a whole client still connects.
  TestClient client(server.port());
  EXPECT_TRUE(client.wait_open());
}

}  // namespace
