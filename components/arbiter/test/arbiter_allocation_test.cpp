// The arbiter's 1 kHz cycle does not allocate after start-up: on the wall clock, on its own
// thread, with robot and master states at 1 kHz, the pedals, and landmarks at 30 Hz
// that move the task sites and so re-anchor the model's path (on the arbiter's slow side, the
// new path handed to the cycle) — operator new counted on the arbiter's thread for a second.
// And its rare events: the real-time guard counts inside the arbiter's real-time sections
// while a script presses the pedals, records and replays, sends a request it does not know,
// lets the robot go stale and a master fail — each logged from the cycle, through the loop log.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/core/testing/scratch.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/idl/topics.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/messages.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;

/// The surgeon's hands draw small circles: where the styluses are at millisecond `k`.
void hands_at(msg::MasterState& m, int k) {
  for (std::size_t a = 0; a < 2; ++a)
    m.masters()[a].stylus().position().x(0.01 * std::sin(0.002 * k + static_cast<double>(a)));
}

/// Both masters valid, their styluses at the origin.
msg::MasterState masters_at_rest() {
  msg::MasterState m;
  m.valid(true);
  for (auto& master : m.masters()) {
    master.valid(true);
    master.stylus().orientation().w(1);
  }
  return m;
}

std::string model_file() {
  const auto path = hubot::testing::scratch_dir() /
                    ("hubot_arbiter_alloc_" + std::to_string(::getpid()) + ".yaml");
  learning::save_task_model(learning::learn(learning::generate_peg_transfers(4)), path.string(),
                            hubot::default_rig());
  return path.string();
}

/// The arbiter on the wall clock, on `model`, with `params` besides and the masters' frames
/// the identity.
std::unique_ptr<hubot::testing::Harness> arbiter_on_wall_clock(const std::string& model,
                                                               const std::string& params) {
  return hubot::testing::Harness::on_wall_clock(
      "arbiter",
      "{model: '" + model + "', " + params +
          ", left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]}",
      "arbiter");
}

/// The arbiter with `progress` (the estimator of task progress) on the model, re-anchored.
void cycle_allocates_nothing(const std::string& progress) {
  const std::string model = model_file();
  // stale: 0.5 s: a stall of this loaded machine is no stale robot (a mode change, whose log
  // allocates).
  auto h = arbiter_on_wall_clock(model, "progress: " + progress + ", stale: 0.5");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h->publisher<msg::MasterState>("masters/measured_cp");
  auto pedals = h->publisher<msg::Pedals>("console/pedals");
  auto landmarks = h->publisher<msg::Landmarks>("vision/landmarks");
  // The robot's bridge reads the commands from another process on the rig.
  hubot::testing::RemoteReader commands(h->process().dds().domain(), topics::robot_servo_cp,
                                        builtin_qos_profiles().at("command"));

  msg::RobotState r = hubot::testing::robot_at({0.0, 0.0, -0.1}, {0.0, 0.05, -0.1}, 0.3);
  msg::MasterState m = masters_at_rest();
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
      hands_at(m, k);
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
      if (k % 100 ==
          0) {  // the pedals (none pressed: the model re-anchors only while fully manual)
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
  const std::uint64_t paths_before =
      hubot::testing::counter_value(h->process(), "guiding paths taken");
  hubot::testing::AllocationCounter allocations("arbiter");
  allocations.start();
  feed(1000ms);
  const long on_cycle = allocations.stop();
  const long anywhere = allocations.anywhere();
  const int commands_seen = commands.count() - commands_before;
  const std::uint64_t paths_taken =
      hubot::testing::counter_value(h->process(), "guiding paths taken") - paths_before;
  const std::string summary = h->process().summary();
  h->process().stop();
  std::filesystem::remove(model);

  EXPECT_GT(commands_seen, 500) << summary;
  EXPECT_GE(paths_taken, 20u) << "landmarks re-anchored the path while counting\n" << summary;
  EXPECT_GT(anywhere, 0) << "counting works: the slow side's re-anchoring allocates";
  EXPECT_EQ(on_cycle, 0) << "operator new on the arbiter's thread during 1 s of cycles\n"
                         << summary;
}

TEST(Arbiter, ItsCycleDoesNotAllocateWhileLandmarksReAnchorThePath) {
  cycle_allocates_nothing("windowed");
}

/// The arbiter's published states, as another process hears them: the modes and reasons seen.
class StateWatch {
 public:
  explicit StateWatch(int domain) : session_(domain, "state watch") {
    reader_ = session_.create_reader(std::string(topics::arbiter_state.name),
                                     std::string(type_name_of<msg::ArbiterState>),
                                     builtin_qos_profiles().at("sensor"), [this] {
                                       msg::ArbiterState s;
                                       SampleInfo i;
                                       if (DdsReader* r = ready_.load())
                                         while (r->take(&s, i)) {
                                           std::lock_guard<std::mutex> lock(mutex_);
                                           modes_.insert(static_cast<int>(s.mode()));
                                           reasons_.insert(s.reason());
                                         }
                                     });
    ready_ = reader_.get();
  }
  ~StateWatch() {
    ready_ = nullptr;
    reader_.reset();
  }
  bool saw_mode(msg::CollaborationMode m) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return modes_.count(static_cast<int>(m)) > 0;
  }
  bool saw_reason_with(const std::string& part) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& r : reasons_)
      if (r.find(part) != std::string::npos) return true;
    return false;
  }
  std::string reasons() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string all;
    for (const auto& r : reasons_) all += "  " + r + "\n";
    return all;
  }

 private:
  DdsSession session_;
  std::atomic<DdsReader*> ready_{nullptr};
  std::unique_ptr<DdsReader> reader_;
  mutable std::mutex mutex_;
  std::set<int> modes_;
  std::set<std::string> reasons_;
};

TEST(Arbiter, NoEventAllocatesFreesOrLocksOnItsCycle) {
  const std::string model = model_file();
  auto h = arbiter_on_wall_clock(model, "stale: 0.05");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h->publisher<msg::MasterState>("masters/measured_cp");
  auto pedals = h->publisher<msg::Pedals>("console/pedals");
  auto requests = h->publisher<msg::ArbiterRequest>("arbiter/request");
  StateWatch states(h->process().dds().domain());

  // On the model's first automated surgeme: the collaborate pedal starts it.
  msg::RobotState r = hubot::testing::robot_at({0.05, 0.0, -0.1}, {0.05, 0.05, -0.1}, 0.3);
  msg::MasterState m = masters_at_rest();
  int k = 0;
  // The script, by the millisecond: what is pressed, asked, lost.
  auto at = [&](int from, int to) { return k >= from && k < to; };
  auto request = [&](msg::ArbiterAction a) {
    msg::ArbiterRequest q;
    q.action(a);
    set_stamp(q.header(), static_cast<std::uint64_t>(h->now().count()));
    requests.publish(q);
  };
  auto feed = [&](std::chrono::milliseconds d) {
    hubot::testing::every_millisecond(d, [&] {
      ++k;
      const auto stamp = static_cast<std::uint64_t>(h->now().count());
      hands_at(m, k);
      const bool failed = at(2200, 2260);  // the left master loses its calibration
      m.valid(!failed);
      m.masters()[0].valid(!failed);
      m.masters()[0].fault(failed ? msg::MASTER_NOT_CALIBRATED : msg::MASTER_OK);
      set_stamp(m.header(), stamp);
      masters.publish(m);
      if (!at(2000, 2080)) {  // the robot's link silent for 80 ms
        set_stamp(r.header(), stamp);
        robot.publish(r);
      }
      if (k % 10 == 0) {
        msg::Pedals p;
        p.collaborate(at(100, 150) || at(2400, 2450));
        p.takeover(at(600, 650) || at(2800, 2850));
        p.step_back(at(2600, 2650));
        set_stamp(p.header(), stamp);
        pedals.publish(p);
      }
      if (k == 800) request(msg::ARBITER_RECORD_START);
      if (k == 1200) request(msg::ARBITER_RECORD_STOP);
      if (k == 1300) request(msg::ARBITER_REPLAY);
      if (k == 1900) request(msg::ARBITER_REPLAY_STOP);
      if (k == 1950) request(static_cast<msg::ArbiterAction>(99));  // not known
    });
  };
  h->process().start();
  for (int i = 0; i < 100 && !states.saw_mode(msg::MODE_FULLY_MANUAL); ++i) feed(100ms);
  k = 0;
  hubot::testing::RealtimeGuard guard;
  feed(3000ms);
  const long allocations = guard.allocations(), frees = guard.frees(), locks = guard.locks();
  const std::string report = guard.report();
  std::this_thread::sleep_for(100ms);  // the last states heard
  const std::string summary = h->process().summary();
  h->process().stop();
  std::filesystem::remove(model);

  EXPECT_TRUE(states.saw_mode(msg::MODE_HAPTIC_GUIDANCE) || states.saw_mode(msg::MODE_AUTOMATED))
      << states.reasons();
  EXPECT_TRUE(states.saw_reason_with("takeover pedal")) << states.reasons();
  EXPECT_TRUE(states.saw_reason_with("robot state")) << states.reasons();
  EXPECT_TRUE(states.saw_reason_with("left master: not calibrated")) << states.reasons();
  EXPECT_EQ(allocations, 0) << report << summary;
  EXPECT_EQ(frees, 0) << report;
  EXPECT_EQ(locks, 0) << report;
}

TEST(Arbiter, ItsCycleDoesNotAllocateWithTheForwardAlgorithmEither) {
  // The CHMM states come with each re-anchored path and are swapped in with it.
  cycle_allocates_nothing("forward");
}

}  // namespace
