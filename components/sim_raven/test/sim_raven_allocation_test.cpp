// The simulated Raven's 1 kHz work does not allocate after start-up: on the wall clock, on its
// own thread, over real UDP to a bridge played by this test (the bridge's library on the test's
// thread), with refused datagrams among the commands — too short, a sequence gone back —
// operator new counted on the simulated Raven's thread for a second.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/raven/bridge.hpp"
#include "hubot/raven/udp.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

namespace {

using namespace hubot;
using namespace hubot::raven;
using namespace std::chrono_literals;

using hubot::testing::counter_value;

TEST(SimulatedRaven, ItsLoopDoesNotAllocateWhileRefusingDatagrams) {
  UdpSocket bridge_socket(0);  // the bridge: states in, commands out
  const std::uint16_t command_port = UdpSocket(0).port();
  auto h = hubot::testing::Harness::on_wall_clock(
      "sim_raven",
      "{command_port: " + std::to_string(command_port) +
          ", state_port: " + std::to_string(bridge_socket.port()) + "}",
      "raven");
  RavenCommander bridge;
  bridge.set_pedal(true);
  std::vector<std::uint8_t> buffer(2048);
  int k = 0;
  auto feed = [&](std::chrono::milliseconds d) {
    hubot::testing::every_millisecond(d, [&] {
      ++k;
      const double t = 0.001 * k;
      for (long n; (n = bridge_socket.receive(buffer)) >= 0;)
        bridge.receive_state(std::span(buffer).first(
                                 std::min<std::size_t>(static_cast<std::size_t>(n), buffer.size())),
                             t);
      std::array<std::optional<ArmPose>, 2> targets;
      if (bridge.link_up(t)) {
        for (std::size_t a = 0; a < 2; ++a) targets[a] = bridge.measured().arms[a];
        targets[0]->position.x() += 0.001 * std::sin(t);
      }
      bridge.command_absolute(targets, t);
      const Packet p = bridge.next_packet(t);
      bridge_socket.send_to(Sender{kLoopback, command_port}, encode(p));
      if (k % 10 == 0) {  // refused: too short, the packet again (a duplicate), a NaN in it
        const std::vector<std::uint8_t> junk(60, 0xAB);
        bridge_socket.send_to(Sender{kLoopback, command_port}, junk);
        bridge_socket.send_to(Sender{kLoopback, command_port}, encode(p));
        Packet nan = p;
        nan.qx[1] = std::nan("");
        bridge_socket.send_to(Sender{kLoopback, command_port}, encode(nan));
      }
    });
  };
  h->process().start();
  feed(1500ms);  // start-up
  hubot::testing::AllocationCounter allocations("raven");
  allocations.start();
  feed(1000ms);
  const long on_loop = allocations.stop();
  h->process().stop();
  const std::string summary = h->process().summary();

  EXPECT_GT(bridge.states(), 1000u) << summary;
  EXPECT_GT(counter_value(h->process(), "applied"), 1000u) << summary;
  EXPECT_GT(counter_value(h->process(), "rejected wrong size"), 100u) << summary;
  EXPECT_GT(counter_value(h->process(), "rejected duplicate"), 100u) << summary;
  EXPECT_GT(counter_value(h->process(), "rejected non-finite quaternion"), 100u) << summary;
  EXPECT_EQ(on_loop, 0) << "operator new on the simulated Raven's thread during 1 s\n" << summary;
}

}  // namespace
