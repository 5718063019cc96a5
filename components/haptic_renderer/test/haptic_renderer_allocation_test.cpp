// The renderer's 1 kHz loop does not allocate after start-up: on the wall clock, with its own
// thread, real-time publishers and readers of both outputs in another participant, the
// allocations made on the renderer's thread are counted (operator new is replaced in this
// program) while it guides both masters for a second. And its rare events, under the real-time
// guard (allocations, frees and locks inside the renderer's real-time sections): the mode
// changing, the arbiter and the robot going stale, the surgeon leaving the console, a stylus
// out of reach, the buttons, a new path.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <thread>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/idl/topics.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;

/// The renderer on the wall clock with its own thread, guiding both masters (haptic guidance,
/// the left tool 15 mm off the path, the surgeon at the console), fed one input per millisecond
/// from this thread while it runs on its own; the arbiter and the recorder read its outputs
/// from another participant, as on the rig.
struct Guided {
  explicit Guided(const std::string& more_params = "")
      : h(hubot::testing::Harness::on_wall_clock(
            "haptic_renderer",
            "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]" +
                more_params + "}",
            "renderer")),
        arbiter(h->publisher<msg::ArbiterState>("arbiter/state")),
        robot(h->publisher<msg::RobotState>("robot/measured_cp")),
        hands(h->publisher<msg::SimulatedHands>("sim/hands")),
        pedals(h->publisher<msg::Pedals>("console/pedals")),
        masters(h->process().dds().domain(), topics::masters_measured_cp,
                builtin_qos_profiles().at("sensor")),
        forces(h->process().dds().domain(), topics::masters_servo_cf,
               builtin_qos_profiles().at("command")) {
    engaged.engage(true);  // the surgeon at the console: forces are rendered
    a.mode(msg::MODE_HAPTIC_GUIDANCE);
    a.arms()[0].target().y(0.015);  // 15 mm off the path: a force on the left master
    a.arms()[1].target().x(0.008);
    r.valid(true);
    for (std::size_t k = 0; k < 2; ++k) {  // tools and path inside the Raven's workspace
      r.arms()[k].tip().orientation().w(1);
      r.arms()[k].tip().position().z(-0.1);
      a.arms()[k].target().z(-0.1);
    }
    for (auto& hand : hd.hands()) hand.stylus().orientation().w(1);
  }
  /// The inputs for `d`, and `also` after each millisecond's.
  void feed(std::chrono::milliseconds d, const std::function<void()>& also = {}) {
    hubot::testing::every_millisecond(d, [&] {
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      set_stamp(r.header(), stamp);
      set_stamp(a.header(), stamp);
      robot.publish(r);
      arbiter.publish(a);
      hands.publish(hd);
      pedals.publish(engaged);
      if (also) also();
    });
  }

  std::unique_ptr<hubot::testing::Harness> h;
  hubot::testing::FakePublisher<msg::ArbiterState> arbiter;
  hubot::testing::FakePublisher<msg::RobotState> robot;
  hubot::testing::FakePublisher<msg::SimulatedHands> hands;
  hubot::testing::FakePublisher<msg::Pedals> pedals;
  hubot::testing::RemoteReader<msg::MasterState> masters;
  hubot::testing::RemoteReader<msg::HapticForce> forces;
  msg::Pedals engaged;
  msg::ArbiterState a;
  msg::RobotState r;
  msg::SimulatedHands hd;
};

TEST(HapticRenderer, ItsLoopDoesNotAllocateAfterStartUp) {
  Guided g;
  auto& h = g.h;
  auto& masters = g.masters;
  auto& forces = g.forces;
  h->process().start();
  // Start-up: until the other process hears the outputs (discovery may be slow on a loaded
  // machine), then a second more for the rings, histories and first paths to warm.
  for (int i = 0; i < 100 && !(masters.count() > 0 && forces.count() > 0); ++i) g.feed(100ms);
  g.feed(1000ms);
  const int masters_before = masters.count(), forces_before = forces.count();
  hubot::testing::AllocationCounter counter(
      "renderer");  // own threads carry their component's name
  counter.start();
  g.feed(1000ms);
  const long allocations = counter.stop();
  EXPECT_GT(counter.anywhere(), 0) << "counting works: the DDS writes of this thread allocate";
  const int masters_seen = masters.count() - masters_before,
            forces_seen = forces.count() - forces_before;
  const std::string summary = h->process().summary();
  h->process().stop();
  const auto& left = forces.last().force()[0];

  // The loop ran and guided through the counted second: more than half its master states and
  // forces reached the other participant (how many more depends on the machine's load).
  EXPECT_GT(masters_seen, 500) << summary;
  EXPECT_GT(forces_seen, 500) << summary;
  EXPECT_GT(std::hypot(left.x(), left.y(), left.z()), 1.0) << "the left master was guided";
  EXPECT_EQ(allocations, 0) << "operator new on the renderer's thread during 1 s of guidance\n"
                            << summary;
  // A control loop: its thread is real-time whenever this process may have one.
  if (hubot::testing::realtime_scheduling_allowed()) {
    EXPECT_NE(summary.find("[own thread, SCHED_FIFO]"), std::string::npos) << summary;
  }
}

// A new guiding path while the renderer guides (the learner re-anchored it on the sites): its
// covariances are made off the loop and handed over, so the loop still does not allocate.
// Before, the renderer copied them point by point on its loop thread.
TEST(HapticRenderer, ANewPathWhileItGuidesIsNotMadeOnItsLoop) {
  Guided g(", ellipsoid: true");
  auto& h = g.h;
  auto& forces = g.forces;
  auto paths = h->publisher<msg::GuidingPath>("learner/guiding_path");
  msg::GuidingPath
      path;  // each new path longer than the last (a surgeme added), each point with its covariance
  int tick = 0;
  auto new_paths = [&] {
    if (++tick % 100 != 0) return;  // ten new paths a second
    for (auto& arm : path.arms()) {
      arm.points().resize(arm.points().size() + 100);
      for (auto& p : arm.points())
        for (int i = 0; i < 3; ++i) p.position_covariance()[static_cast<std::size_t>(4 * i)] = 1e-4;
    }
    paths.publish(path);
  };
  h->process().start();
  for (int i = 0; i < 100 && forces.count() == 0; ++i) g.feed(100ms);
  g.feed(500ms, new_paths);  // the first paths: the hand-over's memory is made
  hubot::testing::AllocationCounter counter("renderer");
  counter.start();
  g.feed(1000ms, new_paths);
  const long allocations = counter.stop();
  const std::string summary = h->process().summary();
  h->process().stop();
  EXPECT_GT(counter.anywhere(), 0) << "counting works";
  EXPECT_GT(forces.count(), 500) << summary;
  EXPECT_EQ(allocations, 0)
      << "operator new on the renderer's thread during 1 s of guidance with ten new paths\n"
      << summary;
}

TEST(HapticRenderer, NoEventAllocatesFreesOrLocksOnItsLoop) {
  // A simulated device roomier than any Touch, so that a hand can take a stylus out of reach.
  Guided g(", ellipsoid: true, device_params: ['workspace=[0.5, 0.5, 0.5]']");
  auto& h = g.h;
  auto paths = h->publisher<msg::GuidingPath>("learner/guiding_path");
  msg::GuidingPath path;
  for (auto& arm : path.arms()) arm.points().resize(200);
  h->process().start();
  for (int i = 0; i < 100 && g.forces.count() == 0; ++i) g.feed(100ms);
  paths.publish(path);  // the first path: the hand-over's memory is made
  g.feed(200ms);
  int k = 0;
  auto at = [&](int from, int to) { return k >= from && k < to; };
  // The script, by the millisecond.
  auto script = [&] {
    ++k;
    g.a.mode(at(100, 200)   ? msg::MODE_FULLY_MANUAL
             : at(200, 300) ? msg::MODE_AUTOMATED
                            : msg::MODE_HAPTIC_GUIDANCE);
    g.engaged.engage(!at(400, 450));                                  // the surgeon looks up
    g.r.valid(!at(500, 550));                                         // the robot's state invalid
    g.hd.hands()[1].stylus().position().x(at(600, 650) ? 0.4 : 0.0);  // a stylus out of reach
    g.hd.hands()[0].button1(at(700, 750));                            // clutch
    g.hd.hands()[0].button2(at(800, 900));                            // the jaw
    if (k == 950) paths.publish(path);                                // a new path
  };
  const int forces_before = g.forces.count();
  hubot::testing::RealtimeGuard guard;
  g.feed(1000ms, script);
  // The arbiter silent (stale): the servo tick renders alone, ramping down.
  hubot::testing::every_millisecond(100ms, [&] {
    set_stamp(g.r.header(), static_cast<std::uint64_t>(h->now().count()));
    g.robot.publish(g.r);
    g.hands.publish(g.hd);
  });
  const long allocations = guard.allocations(), frees = guard.frees(), locks = guard.locks();
  const std::string report = guard.report();
  const std::string summary = h->process().summary();
  h->process().stop();
  EXPECT_GT(
      hubot::testing::counter_value(h->process(), "device readings refused (outside the reach)"),
      0u)
      << summary;
  EXPECT_GT(hubot::testing::counter_value(h->process(), "right master faults"), 0u) << summary;
  EXPECT_GT(g.forces.count() - forces_before, 500) << "it rendered through the events\n" << summary;
  EXPECT_EQ(allocations, 0) << report << summary;
  EXPECT_EQ(frees, 0) << report;
  EXPECT_EQ(locks, 0) << report;
}

}  // namespace
