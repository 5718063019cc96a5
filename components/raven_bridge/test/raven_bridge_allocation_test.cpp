// The bridge's 1 kHz work does not allocate after start-up: on the wall clock, on its own
// thread, over real UDP to a Raven played by this test (the simulated Raven's library on the
// test's thread), with commands at 1 kHz, and refused datagrams among the states — too short,
// from a stranger's port, with a non-unit quaternion — operator new counted on the bridge's
// thread for a second. Then its rare events under the real-time guard (allocations, frees and
// locks inside the bridge's real-time sections, each event logged from the loop): the link
// lost and back, increments instead of targets, the commands timing out.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/idl/topics.hpp"
#include "hubot/raven/sim.hpp"
#include "hubot/raven/udp.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

namespace {

using namespace hubot;
using namespace hubot::raven;
using namespace std::chrono_literals;

using hubot::testing::counter_value;

TEST(RavenBridge, ItsLoopNeitherAllocatesNorLocksThroughRefusalsALinkLossAndATimeout) {
  UdpSocket raven_socket(0);  // the Raven: commands in, its state out from the same port
  UdpSocket stranger(0);      // someone else on the network
  const std::uint16_t state_port = UdpSocket(0).port();
  // Timeouts of 0.5 s: a stall of this loaded machine is no link loss (whose log allocates).
  auto h = hubot::testing::Harness::on_wall_clock(
      "raven_bridge",
      "{raven_host: 127.0.0.1, raven_port: " + std::to_string(raven_socket.port()) +
          ", state_port: " + std::to_string(state_port) +
          ", state_source_port: " + std::to_string(raven_socket.port()) +
          ", use_pedal: false, link_timeout: 0.5, command_timeout: 0.5}",
      "bridge");
  auto commands = h->publisher<msg::RobotCommand>("robot/servo_cp");
  // The arbiter and the recorder read the robot state from other processes on the rig.
  hubot::testing::RemoteReader states_heard(h->process().dds().domain(), topics::robot_measured_cp,
                                            builtin_qos_profiles().at("sensor"));
  SimulatedRaven raven;
  std::vector<std::uint8_t> buffer(2048);
  msg::RobotCommand c;
  c.kind(msg::COMMAND_ABSOLUTE);
  int k = 0;
  bool raven_silent = false, commanding = true;
  auto feed = [&](std::chrono::milliseconds d) {
    hubot::testing::every_millisecond(d, [&] {
      ++k;
      const double t = 0.001 * k;
      for (long n; (n = raven_socket.receive(buffer)) >= 0;)
        raven.receive(std::span(buffer).first(
                          std::min<std::size_t>(static_cast<std::size_t>(n), buffer.size())),
                      t);
      raven.step(0.001, t);
      if (raven_silent) return;  // the link cut
      const Packet state = raven.state_packet();
      raven_socket.send_to(Sender{kLoopback, state_port}, encode(state));
      if (k % 10 == 0) {  // refused: too short, from a stranger, not a unit quaternion
        const std::vector<std::uint8_t> junk(60, 0xAB);
        raven_socket.send_to(Sender{kLoopback, state_port}, junk);
        stranger.send_to(Sender{kLoopback, state_port}, encode(state));
        Packet bad = state;
        bad.sequence += 1;
        bad.qw[0] += 0.4;  // off the unit sphere, whatever the arm's orientation
        raven_socket.send_to(Sender{kLoopback, state_port}, encode(sealed(bad)));
      }
      // The gold arm on a 1 cm circle around its home, the green one still.
      const SimOptions home;
      for (std::size_t a = 0; a < 2; ++a) {
        auto& arm = c.arms()[a];
        arm.active(true);
        const Eigen::Vector3d p =
            home.home[a].position +
            (a == 0 ? 0.01 : 0.0) * Eigen::Vector3d(std::cos(t), std::sin(t), 0);
        arm.target().position().x(p.x());
        arm.target().position().y(p.y());
        arm.target().position().z(p.z());
        arm.target().orientation().w(1);
        arm.grasp(0.3);
      }
      set_stamp(c.header(), h->now());
      if (commanding) commands.publish(c);
    });
  };
  h->process().start();
  // Start-up: until the other process hears the outputs (discovery may be slow on a loaded
  // machine), then a second more for the rings, histories and first paths to warm.
  for (int i = 0; i < 100 && !(states_heard.count() > 0); ++i) feed(100ms);
  feed(1000ms);
  const std::uint64_t states_before = counter_value(h->process(), "states");
  const int heard_before = states_heard.count();
  hubot::testing::AllocationCounter allocations("bridge");
  hubot::testing::RealtimeGuard guard;
  allocations.start();
  feed(1000ms);
  const long on_loop = allocations.stop();
  const int heard = states_heard.count() - heard_before;
  // The rare events.
  const std::uint64_t losses_before = counter_value(h->process(), "link losses");
  raven_silent = true;
  feed(700ms);  // beyond the link timeout: lost, held, said
  raven_silent = false;
  feed(300ms);  // back
  c.kind(msg::COMMAND_INCREMENT);
  feed(300ms);
  commanding = false;
  feed(700ms);  // the commands time out: held
  commanding = true;
  feed(100ms);
  const long allocations_in = guard.allocations(), frees_in = guard.frees(),
             locks_in = guard.locks();
  const std::string report = guard.report();
  h->process().stop();
  const std::string summary = h->process().summary();

  EXPECT_GT(raven.counters().applied, 1000u) << "the Raven applied the bridge's packets\n"
                                             << summary;
  EXPECT_GT(counter_value(h->process(), "states") - states_before, 500u) << summary;
  EXPECT_GT(heard, 500) << "the robot state reached the other process\n" << summary;
  EXPECT_GT(counter_value(h->process(), "rejected wrong size"), 100u) << summary;
  EXPECT_GT(counter_value(h->process(), "rejected not from the Raven"), 100u) << summary;
  EXPECT_GT(counter_value(h->process(), "rejected not a unit quaternion"), 100u) << summary;
  EXPECT_EQ(on_loop, 0) << "operator new on the bridge's thread during 1 s of the link\n"
                        << summary;
  EXPECT_GT(counter_value(h->process(), "link losses"), losses_before) << summary;
  EXPECT_EQ(allocations_in, 0) << report << summary;
  EXPECT_EQ(frees_in, 0) << report;
  EXPECT_EQ(locks_in, 0) << report;
}

}  // namespace
