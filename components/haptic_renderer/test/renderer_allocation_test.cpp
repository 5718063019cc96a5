// The renderer's 1 kHz loop does not allocate after start-up: on the wall clock, with its own
// thread, real-time publishers and readers of both outputs in another participant, the
// allocations made on the renderer's thread are counted (operator new is replaced in this
// program) while it guides both masters for a second.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "hubot/msgs.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/testing/allocations.hpp"
#include "hubot/testing/harness.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;

std::uint64_t published(const std::string& summary, const std::string& component) {
  const auto at = summary.find(component);
  if (at == std::string::npos) return 0;
  const auto p = summary.find("published", at);
  return std::strtoull(summary.c_str() + p + std::strlen("published"), nullptr, 10);
}

TEST(HapticRenderer, ItsLoopDoesNotAllocateAfterStartUp) {
  auto h = hubot::testing::Harness::on_wall_clock(
      "haptic_renderer", "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]}",
      "renderer");
  auto arbiter = h->publisher<msg::ArbiterState>("arbiter/state");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto hands = h->publisher<msg::SimulatedHands>("sim/hands");
  // The arbiter and the recorder read the outputs from other processes on the rig.
  DdsSession other(h->process().dds().domain(), "readers");
  std::atomic<int> masters{0}, forces{0};
  msg::MasterState m;
  msg::HapticForce f;
  double strongest = 0;
  SampleInfo mi, fi;
  std::atomic<DdsReader*> rm_ready{nullptr}, rf_ready{nullptr};
  auto rm = other.create_reader("masters/measured_cp", "hubot::msg::MasterState", builtin_qos_profiles().at("sensor"), [&] {
    if (DdsReader* r = rm_ready.load())
      while (r->take(&m, mi)) ++masters;
  });
  auto rf = other.create_reader("masters/servo_cf", "hubot::msg::HapticForce", builtin_qos_profiles().at("command"), [&] {
    if (DdsReader* r = rf_ready.load())
      while (r->take(&f, fi)) {
        ++forces;
        strongest = std::max(strongest, std::hypot(f.force()[0].x(), f.force()[0].y(), f.force()[0].z()));
      }
  });
  rm_ready = rm.get();
  rf_ready = rf.get();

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
    const auto end = std::chrono::steady_clock::now() + d;
    auto next = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < end) {
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      r.header().stamp_ns(stamp);
      a.header().stamp_ns(stamp);
      robot.publish(r);
      arbiter.publish(a);
      hands.publish(hd);
      next += 1ms;
      std::this_thread::sleep_until(next);
    }
  };
  h->process().start();
  // Start-up: until the other process hears the outputs (discovery may be slow on a loaded
  // machine), then a second more for the rings, histories and first paths to warm.
  for (int i = 0; i < 100 && !(masters > 0 && forces > 0); ++i) feed(100ms);
  feed(1000ms);
  const int masters_before = masters, forces_before = forces;
  hubot::testing::AllocationCounter counter("renderer");  // own threads carry their component's name
  counter.start();
  feed(1000ms);
  const long allocations = counter.stop();
  EXPECT_GT(counter.anywhere(), 0) << "counting works: the DDS writes of this thread allocate";
  const int masters_seen = masters - masters_before, forces_seen = forces - forces_before;
  const std::string summary = h->process().summary();
  h->process().stop();
  rm_ready = nullptr;
  rf_ready = nullptr;
  rm.reset();
  rf.reset();

  // The loop ran and guided: master states at ~1 kHz and forces reached the other participant.
  EXPECT_GT(masters_seen, 500) << summary;
  EXPECT_GT(forces_seen, 500) << summary;
  EXPECT_GT(strongest, 1.0) << "the left master was guided";
  EXPECT_GT(published(summary, "renderer"), 4000u) << summary;
  EXPECT_EQ(allocations, 0) << "operator new on the renderer's thread during 1 s of guidance\n" << summary;
  // A control loop: its thread is real-time whenever this process may have one.
  if (hubot::testing::realtime_scheduling_allowed()) {
    EXPECT_NE(summary.find("[own thread, SCHED_FIFO]"), std::string::npos) << summary;
  }
}

}  // namespace
