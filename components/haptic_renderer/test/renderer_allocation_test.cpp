// The renderer's 1 kHz loop does not allocate after start-up: on the wall clock, with its own
// thread, real-time publishers and readers of both outputs in another participant, the
// allocations made on the renderer's thread are counted (operator new is replaced in this
// program) while it guides both masters for a second.
#include <atomic>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "hubot/msgs.hpp"
#include "hubot/testing/allocations.hpp"
#include "hubot/testing/harness.hpp"
#include "hubot/testing/wall_clock.hpp"
#include "hubot/topics.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;

TEST(HapticRenderer, ItsLoopDoesNotAllocateAfterStartUp) {
  auto h = hubot::testing::Harness::on_wall_clock(
      "haptic_renderer", "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]}",
      "renderer");
  auto arbiter = h->publisher<msg::ArbiterState>("arbiter/state");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto hands = h->publisher<msg::SimulatedHands>("sim/hands");
  auto pedals = h->publisher<msg::Pedals>("console/pedals");
  msg::Pedals engaged;
  engaged.engage(true);  // the surgeon at the console: forces are rendered
  // The arbiter and the recorder read the outputs from other processes on the rig.
  const int domain = h->process().dds().domain();
  hubot::testing::RemoteReader masters(domain, topics::masters_measured_cp, builtin_qos_profiles().at("sensor"));
  hubot::testing::RemoteReader forces(domain, topics::masters_servo_cf, builtin_qos_profiles().at("command"));

  msg::ArbiterState a;
  a.mode(msg::MODE_HAPTIC_GUIDANCE);
  a.arms()[0].target().y(0.015);  // 15 mm off the path: a force on the left master
  a.arms()[1].target().x(0.008);
  msg::RobotState r;
  r.valid(true);
  for (std::size_t k = 0; k < 2; ++k) {  // tools and path inside the Raven's workspace
    r.arms()[k].tip().orientation().w(1);
    r.arms()[k].tip().position().z(-0.1);
    a.arms()[k].target().z(-0.1);
  }
  msg::SimulatedHands hd;
  for (auto& hand : hd.hands()) hand.stylus().orientation().w(1);

  // One input per millisecond from this thread while the renderer runs on its own.
  auto feed = [&](std::chrono::milliseconds d) {
    hubot::testing::every_millisecond(d, [&] {
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      set_stamp(r.header(), stamp);
      set_stamp(a.header(), stamp);
      robot.publish(r);
      arbiter.publish(a);
      hands.publish(hd);
      pedals.publish(engaged);
    });
  };
  h->process().start();
  // Start-up: until the other process hears the outputs (discovery may be slow on a loaded
  // machine), then a second more for the rings, histories and first paths to warm.
  for (int i = 0; i < 100 && !(masters.count() > 0 && forces.count() > 0); ++i) feed(100ms);
  feed(1000ms);
  const int masters_before = masters.count(), forces_before = forces.count();
  hubot::testing::AllocationCounter counter("renderer");  // own threads carry their component's name
  counter.start();
  feed(1000ms);
  const long allocations = counter.stop();
  EXPECT_GT(counter.anywhere(), 0) << "counting works: the DDS writes of this thread allocate";
  const int masters_seen = masters.count() - masters_before, forces_seen = forces.count() - forces_before;
  const std::string summary = h->process().summary();
  h->process().stop();
  const auto& left = forces.last().force()[0];

  // The loop ran and guided through the counted second: more than half its master states and
  // forces reached the other participant (how many more depends on the machine's load).
  EXPECT_GT(masters_seen, 500) << summary;
  EXPECT_GT(forces_seen, 500) << summary;
  EXPECT_GT(std::hypot(left.x(), left.y(), left.z()), 1.0) << "the left master was guided";
  EXPECT_EQ(allocations, 0) << "operator new on the renderer's thread during 1 s of guidance\n" << summary;
  // A control loop: its thread is real-time whenever this process may have one.
  if (hubot::testing::realtime_scheduling_allowed()) {
    EXPECT_NE(summary.find("[own thread, SCHED_FIFO]"), std::string::npos) << summary;
  }
}

// A new guiding path while the renderer guides (the learner re-anchored it on the sites): its
// covariances are made off the loop and handed over, so the loop still does not allocate.
// Before, the renderer copied them point by point on its loop thread.
TEST(HapticRenderer, ANewPathWhileItGuidesIsNotMadeOnItsLoop) {
  auto h = hubot::testing::Harness::on_wall_clock(
      "haptic_renderer",
      "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], ellipsoid: true}", "renderer");
  auto arbiter = h->publisher<msg::ArbiterState>("arbiter/state");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto hands = h->publisher<msg::SimulatedHands>("sim/hands");
  auto pedals = h->publisher<msg::Pedals>("console/pedals");
  auto paths = h->publisher<msg::GuidingPath>("learner/guiding_path");
  const int domain = h->process().dds().domain();
  hubot::testing::RemoteReader forces(domain, topics::masters_servo_cf, builtin_qos_profiles().at("command"));
  msg::Pedals engaged;
  engaged.engage(true);
  msg::ArbiterState a;
  a.mode(msg::MODE_HAPTIC_GUIDANCE);
  a.arms()[0].target().y(0.015);
  msg::RobotState r;
  r.valid(true);
  for (std::size_t k = 0; k < 2; ++k) {
    r.arms()[k].tip().orientation().w(1);
    r.arms()[k].tip().position().z(-0.1);
    a.arms()[k].target().z(-0.1);
  }
  msg::SimulatedHands hd;
  for (auto& hand : hd.hands()) hand.stylus().orientation().w(1);
  msg::GuidingPath path;  // each new path longer than the last (a surgeme added), each point with its covariance
  auto grow = [&] {
    for (auto& arm : path.arms()) {
      arm.points().resize(arm.points().size() + 100);
      for (auto& p : arm.points())
        for (int i = 0; i < 3; ++i) p.position_covariance()[static_cast<std::size_t>(4 * i)] = 1e-4;
    }
  };
  int tick = 0;
  auto feed = [&](std::chrono::milliseconds d, bool new_paths) {
    hubot::testing::every_millisecond(d, [&] {
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      set_stamp(r.header(), stamp);
      set_stamp(a.header(), stamp);
      robot.publish(r);
      arbiter.publish(a);
      hands.publish(hd);
      pedals.publish(engaged);
      if (new_paths && ++tick % 100 == 0) {  // ten new paths a second
        grow();
        paths.publish(path);
      }
    });
  };
  h->process().start();
  for (int i = 0; i < 100 && forces.count() == 0; ++i) feed(100ms, false);
  feed(500ms, true);  // the first paths: the hand-over's memory is made
  hubot::testing::AllocationCounter counter("renderer");
  counter.start();
  feed(1000ms, true);
  const long allocations = counter.stop();
  const std::string summary = h->process().summary();
  h->process().stop();
  EXPECT_GT(counter.anywhere(), 0) << "counting works";
  EXPECT_GT(forces.count(), 500) << summary;
  EXPECT_EQ(allocations, 0) << "operator new on the renderer's thread during 1 s of guidance with ten new paths\n" << summary;
}

}  // namespace
