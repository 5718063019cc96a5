// The arbiter's 1 kHz cycle does not allocate after start-up: on the wall clock, on its own
// thread, with robot and master states at 1 kHz, the pedals, and landmarks at 30 Hz
// that move the task sites and so re-anchor the model's path (on the arbiter's slow side, the
// new path handed to the cycle) — operator new counted on the arbiter's thread for a second.
#include <cmath>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"
#include "hubot/msgs.hpp"
#include "hubot/testing/allocations.hpp"
#include "hubot/testing/harness.hpp"
#include "hubot/testing/wall_clock.hpp"
#include "hubot/topics.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;

std::string model_file() {
  const auto path = std::filesystem::temp_directory_path() / ("hubot_arbiter_alloc_" + std::to_string(::getpid()) + ".yaml");
  learning::save_task_model(learning::learn(learning::generate_peg_transfers(4)), path.string(), hubot::default_rig());
  return path.string();
}

/// The arbiter with `progress` (the estimator of task progress) on the model, re-anchored.
void cycle_allocates_nothing(const std::string& progress) {
  const std::string model = model_file();
  // stale: 0.5 s: a stall of this loaded machine is no stale robot (a mode change, whose log allocates).
  auto h = hubot::testing::Harness::on_wall_clock(
      "arbiter", "{model: '" + model + "', progress: " + progress + ", stale: 0.5, left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]}",
      "arbiter");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h->publisher<msg::MasterState>("masters/measured_cp");
  auto pedals = h->publisher<msg::Pedals>("console/pedals");
  auto landmarks = h->publisher<msg::Landmarks>("vision/landmarks");
  // The robot's bridge reads the commands from another process on the rig.
  hubot::testing::RemoteReader commands(h->process().dds().domain(), topics::robot_servo_cp,
                                        builtin_qos_profiles().at("command"));

  msg::RobotState r;
  r.valid(true);
  msg::MasterState m;
  m.valid(true);
  for (std::size_t a = 0; a < 2; ++a) {
    r.arms()[a].tip().orientation().w(1);
    r.arms()[a].tip().position().y(a == 0 ? 0.0 : 0.05);
    r.arms()[a].tip().position().z(-0.1);
    r.arms()[a].grasp(0.3);
    m.masters()[a].stylus().orientation().w(1);
  }
  msg::Landmarks l;
  l.items().resize(2);
  for (std::size_t i = 0; i < 2; ++i) {
    l.items()[i].id(static_cast<std::uint32_t>(2 + i));
    l.items()[i].confidence(1.0f);
  }
  int k = 0;
  auto feed = [&](std::chrono::milliseconds d) {
    hubot::testing::every_millisecond(d, [&] {
      ++k;
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      for (std::size_t a = 0; a < 2; ++a)  // the surgeon's hands draw small circles
        m.masters()[a].stylus().position().x(0.01 * std::sin(0.002 * k + static_cast<double>(a)));
      set_stamp(m.header(), stamp);
      set_stamp(r.header(), stamp);
      masters.publish(m);
      robot.publish(r);
      if (k % 33 == 0) {  // 30 Hz, the sites 2 mm apart from one message to the next
        const double jitter = (k / 33) % 2 ? 0.002 : 0.0;
        l.items()[0].position().x(0.05 + jitter);
        l.items()[0].position().y(0.06);
        l.items()[0].position().z(-0.12);
        l.items()[1].position().x(0.05 - jitter);
        l.items()[1].position().y(-0.04);
        l.items()[1].position().z(-0.12);
        set_stamp(l.header(), stamp);
        landmarks.publish(l);
      }
      if (k % 100 == 0) {  // the pedals (none pressed: the model re-anchors only while fully manual)
        msg::Pedals p;
        set_stamp(p.header(), stamp);
        pedals.publish(p);
      }
    });
  };
  h->process().start();
  // Start-up: until the other process hears the outputs (discovery may be slow on a loaded
  // machine), then a second more for the rings, histories and first paths to warm.
  for (int i = 0; i < 100 && !(commands.count() > 0); ++i) feed(100ms);
  feed(1000ms);
  const int commands_before = commands.count();
  const std::uint64_t paths_before = hubot::testing::counter_value(h->process(), "guiding paths taken");
  hubot::testing::AllocationCounter allocations("arbiter");
  allocations.start();
  feed(1000ms);
  const long on_cycle = allocations.stop();
  const long anywhere = allocations.anywhere();
  const int commands_seen = commands.count() - commands_before;
  const std::uint64_t paths_taken = hubot::testing::counter_value(h->process(), "guiding paths taken") - paths_before;
  const std::string summary = h->process().summary();
  h->process().stop();
  std::filesystem::remove(model);

  EXPECT_GT(commands_seen, 500) << summary;
  EXPECT_GE(paths_taken, 20u) << "landmarks re-anchored the path while counting\n" << summary;
  EXPECT_GT(anywhere, 0) << "counting works: the slow side's re-anchoring allocates";
  EXPECT_EQ(on_cycle, 0) << "operator new on the arbiter's thread during 1 s of cycles\n" << summary;
}

TEST(Arbiter, ItsCycleDoesNotAllocateWhileLandmarksReAnchorThePath) { cycle_allocates_nothing("windowed"); }

TEST(Arbiter, ItsCycleDoesNotAllocateWithTheForwardAlgorithmEither) {
  // The CHMM states come with each re-anchored path and are swapped in with it.
  cycle_allocates_nothing("forward");
}

}  // namespace
