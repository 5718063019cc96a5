// sim_raven over real UDP on loopback under the wall clock: packets in on the command port,
// absolute state out on the state port.
#include <gtest/gtest.h>

#include <thread>

#include "hubot/raven/itp.hpp"
#include "hubot/raven/udp.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using namespace hubot;
using namespace hubot::raven;
using namespace std::chrono_literals;

std::uint16_t free_port() { return UdpSocket(0).port(); }

TEST(SimRavenComponent, FollowsPacketsOverUdpAndSendsItsState) {
  const std::uint16_t command = free_port();
  UdpSocket master(0);  // the bridge's side: sends commands, receives the state
  const std::string yaml =
      "graph: raven\ncomponents:\n  - {name: raven, type: sim_raven, params: {command_port: " +
      std::to_string(command) + ", state_port: " + std::to_string(master.port()) + "}}\n";
  const Catalog catalog = Catalog::load();
  const auto g = check_graph_text(yaml, "raven.yaml", {}, catalog);
  ASSERT_TRUE(g.ok()) << g.problems[0].str();
  Process p(ProcessOptions{
      hubot::testing::isolated_domain(), ClockKind::kWall, "raven-test", {}, {}, {}, {}});
  p.add(g.components.front());
  p.start();
  std::vector<std::uint8_t> buf(2048);
  auto latest = [&] {
    std::optional<Packet> s;
    for (long n; (n = master.receive(buf)) >= 0;)
      if (auto d = decode(std::span(buf).first(static_cast<std::size_t>(n))); d.packet)
        s = d.packet;
    return s;
  };
  std::this_thread::sleep_for(50ms);
  const auto first = latest();
  ASSERT_TRUE(first) << "no state packet";
  EXPECT_EQ(first->surgeon_mode, static_cast<int>(RunLevel::kPedalUp));
  const std::int32_t y0 = first->dely[kGold];
  // 20 packets of 1 mm along ITP X, pedal down; and a datagram of the wrong size, ignored.
  const std::vector<std::uint8_t> junk(100, 7);
  master.send_to(Sender{kLoopback, command}, junk);
  for (std::uint32_t s = 1; s <= 20; ++s) {
    Packet m;
    m.sequence = s;
    m.surgeon_mode = 1;
    m.delx = {1000, 1000};
    m.qw = {1, 1};
    ASSERT_TRUE(master.send_to(Sender{kLoopback, command}, encode(sealed(m))));
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(100ms);
  const auto after = latest();
  p.stop();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->surgeon_mode, static_cast<int>(RunLevel::kPedalDown));
  EXPECT_GT(after->sequence, first->sequence + 50);  // about 1 kHz
  EXPECT_NEAR(after->dely[kGold] - y0, -20000, 50);  // ITP X is −Y of the gold arm [µm]
}

TEST(SimRavenComponent, ABusyPortIsAClearStartError) {
  UdpSocket taken(0);
  const std::string yaml =
      "graph: raven\ncomponents:\n  - {name: raven, type: sim_raven, params: {command_port: " +
      std::to_string(taken.port()) + "}}\n";
  const Catalog catalog = Catalog::load();
  const auto g = check_graph_text(yaml, "raven.yaml", {}, catalog);
  ASSERT_TRUE(g.ok());
  Process p(ProcessOptions{
      hubot::testing::isolated_domain(), ClockKind::kWall, "raven-test", {}, {}, {}, {}});
  try {
    p.add(g.components.front());
    FAIL() << "a taken port was bound again";
  } catch (const StartError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind UDP port " + std::to_string(taken.port()) +
                                         ": Address already in use"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
