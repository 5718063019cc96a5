// The pedals component on the wall clock, fed `input_event` records through a named pipe as a
// USB foot pedal's evdev device gives them: debounced pedals, autorepeat ignored, the device
// closed (unplugged) → takeover until it is back, a missing device reported.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/input.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "hubot/idl/msgs.hpp"
#include "hubot/idl/topics.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace std::chrono_literals;
namespace msg = hubot::msg;

namespace {

/// console/pedals as another process of the rig (the arbiter) hears it.
class PedalsHeard {
 public:
  explicit PedalsHeard(int domain) : session_(domain, "arbiter side") {
    reader_ = session_.create_reader("console/pedals", "hubot::msg::Pedals",
                                     hubot::builtin_qos_profiles().at("default"), [this] {
                                       std::lock_guard<std::mutex> lock(mutex_);
                                       if (!ready_) return;
                                       msg::Pedals p;
                                       hubot::SampleInfo info;
                                       while (reader_->take(&p, info)) samples_.push_back(p);
                                     });
    std::lock_guard<std::mutex> lock(mutex_);
    ready_ = true;
  }
  ~PedalsHeard() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_ = false;
    }
    reader_.reset();
  }
  std::vector<msg::Pedals> samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.clear();
  }
  /// Waits up to `timeout` for a sample that satisfies `pred`.
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::milliseconds timeout = 2000ms) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& s : samples())
        if (pred(s)) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }

 private:
  hubot::DdsSession session_;
  mutable std::mutex mutex_;
  bool ready_ = false;
  std::unique_ptr<hubot::DdsReader> reader_;
  std::vector<msg::Pedals> samples_;
};

std::string fifo_path() {
  char tmpl[] = "/tmp/hubot_pedals_test.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string path = dir + "/event0";
  if (mkfifo(path.c_str(), 0600) != 0) throw std::runtime_error("mkfifo");
  return path;
}

/// The device's side: a bridge that writes key events as the kernel gives them (each followed
/// by a SYN_REPORT) into a named pipe (`kind: pipe`), and announces itself with one SYN_REPORT.
class Device {
 public:
  explicit Device(const std::string& path) : fd_(open(path.c_str(), O_WRONLY)) {
    input_event syn{};
    syn.type = EV_SYN;
    syn.code = SYN_REPORT;
    if (fd_ >= 0 && write(fd_, &syn, sizeof syn) != static_cast<ssize_t>(sizeof syn)) unplug();
  }
  ~Device() { unplug(); }
  void key(int code, int value) {
    input_event ev[2] = {};
    ev[0].type = EV_KEY;
    ev[0].code = static_cast<std::uint16_t>(code);
    ev[0].value = value;
    ev[1].type = EV_SYN;
    ev[1].code = SYN_REPORT;
    ASSERT_EQ(write(fd_, ev, sizeof ev), static_cast<ssize_t>(sizeof ev));
  }
  void unplug() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }
  bool open_ok() const { return fd_ >= 0; }

 private:
  int fd_;
};

std::uint64_t counter(hubot::Process& p, const std::string& name) {
  for (const auto& c : p.counters())
    if (c.name == name) return c.value;
  return 0;
}

TEST(Pedals, KeysBecomeDebouncedPedalsAndAnUnpluggedDeviceReadsAsTakeoverUntilItIsBack) {
  const std::string dev = fifo_path();
  auto h = hubot::testing::Harness::on_wall_clock(
      "pedals", "{devices: [" + dev + "], kind: pipe, debounce: 0.02, rate: 20}", "pedals");
  PedalsHeard heard(h->process().dds().domain());
  std::thread run([&] { h->advance(5s); });
  {
    Device pedal(dev);  // plugged in
    ASSERT_TRUE(pedal.open_ok());
    std::this_thread::sleep_for(300ms);
    // The collaborate pedal pressed (KEY_B), and held.
    pedal.key(KEY_B, 1);
    EXPECT_TRUE(
        heard.wait_for([](const msg::Pedals& p) { return p.collaborate() && !p.takeover(); }));
    // A bounce of the takeover pedal: down and up again within 5 ms, never a takeover.
    heard.clear();
    pedal.key(KEY_A, 1);
    std::this_thread::sleep_for(5ms);
    pedal.key(KEY_A, 0);
    pedal.key(KEY_B, 2);  // the collaborate key's autorepeat: no change
    std::this_thread::sleep_for(200ms);
    for (const auto& p : heard.samples()) {
      EXPECT_FALSE(p.takeover()) << "a 5 ms bounce is not a press";
      EXPECT_TRUE(p.collaborate()) << "autorepeat is not a release";
    }
    EXPECT_GE(heard.samples().size(), 3u) << "repeated at 20 Hz";
    // Engage (KEY_D) down: the Raven follows.
    pedal.key(KEY_D, 1);
    EXPECT_TRUE(heard.wait_for([](const msg::Pedals& p) { return p.engage(); }));
    heard.clear();
  }  // unplugged
  EXPECT_TRUE(heard.wait_for([](const msg::Pedals& p) {
    return p.takeover() && !p.engage() && !p.collaborate();
  })) << "a lost device reads as takeover, the Raven disengaged";
  // Plugged in again: found within a second, the pedals up.
  std::this_thread::sleep_for(1200ms);
  {
    Device pedal(dev);
    ASSERT_TRUE(pedal.open_ok());
    heard.clear();
    EXPECT_TRUE(heard.wait_for([](const msg::Pedals& p) { return !p.takeover(); }))
        << "back: no takeover";
    pedal.key(KEY_C, 1);
    EXPECT_TRUE(heard.wait_for([](const msg::Pedals& p) { return p.step_back(); }));
  }
  run.join();
  h->process().stop();
  EXPECT_EQ(counter(h->process(), "device lost"), 2u) << h->process().summary();  // unplugged twice
  EXPECT_TRUE(h->failures().empty());
}

// The three-pedal unit and the Raven's engage pedal as two devices: the pedals are the two
// together, and either gone is the safe state.
TEST(Pedals, PedalsOnTwoDevicesAreOneBoardAndEitherGoneIsTakeover) {
  const std::string unit = fifo_path(), engage = fifo_path();
  auto h = hubot::testing::Harness::on_wall_clock(
      "pedals", "{devices: [" + unit + ", " + engage + "], kind: pipe, debounce: 0.01}", "pedals");
  PedalsHeard heard(h->process().dds().domain());
  std::thread run([&] { h->advance(4s); });
  Device a(unit);
  ASSERT_TRUE(a.open_ok());
  std::this_thread::sleep_for(300ms);
  a.key(KEY_B, 1);
  std::this_thread::sleep_for(200ms);
  for (const auto& p : heard.samples())
    EXPECT_TRUE(p.takeover() && !p.collaborate()) << "the engage pedal's device is not there yet";
  {
    Device b(engage);
    ASSERT_TRUE(b.open_ok());
    EXPECT_TRUE(heard.wait_for(
        [](const msg::Pedals& p) { return !p.takeover() && p.collaborate() && !p.engage(); }));
    b.key(KEY_D, 1);
    EXPECT_TRUE(heard.wait_for([](const msg::Pedals& p) { return p.collaborate() && p.engage(); }));
    heard.clear();
  }  // the engage pedal unplugged
  EXPECT_TRUE(heard.wait_for(
      [](const msg::Pedals& p) { return p.takeover() && !p.engage() && !p.collaborate(); }));
  run.join();
  h->process().stop();
  EXPECT_EQ(counter(h->process(), "device lost"), 1u) << h->process().summary();
}

TEST(Pedals, TwiceTheSameDeviceOrNoneIsAClearStartError) {
  for (const auto& [params, says] : std::vector<std::pair<std::string, std::string>>{
           {"{devices: [/dev/input/event3, /dev/input/event3]}",
            "parameter 'devices': /dev/input/event3 is given twice"},
           {"{devices: []}", "parameter 'devices' is empty"}}) {
    try {
      auto h = hubot::testing::Harness::on_wall_clock("pedals", params, "pedals");
      h->advance(10ms);
      ADD_FAILURE() << "started: " << params;
    } catch (const std::exception& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(says));
    }
  }
}

TEST(Pedals, AMissingDeviceIsReportedAndReadsAsTakeover) {
  auto h = hubot::testing::Harness::on_wall_clock("pedals", "{devices: [/nonexistent/event9]}",
                                                  "pedals");
  PedalsHeard heard(h->process().dds().domain());
  h->advance(600ms);
  const auto s = heard.samples();
  ASSERT_GE(s.size(), 5u) << "repeated while the device is missing";
  for (const auto& p : s) EXPECT_TRUE(p.takeover() && !p.engage());
}

TEST(Pedals, WhatIsNoInputDeviceReadsAsTakeoverAndIsNamed) {
  // A named pipe (no one writing), a regular file and /dev/zero as the device: the pipe once
  // read as "takeover: false", the others gave only "epoll: Operation not permitted".
  const std::string pipe = fifo_path();
  const std::string file = pipe + ".file";
  std::ofstream(file) << "not a device";
  struct Case {
    std::string params, says;
  };
  for (const Case& c : std::vector<Case>{
           {"{devices: [" + pipe + "]}", "is a named pipe that is not an evdev input device"},
           {"{devices: [" + file + "]}", "is a regular file that is not an evdev input device"},
           {"{devices: [/dev/zero]}", "is a character device that is not an evdev input device"},
           {"{devices: [" + file + "], kind: pipe}",
            "is a regular file, not the named pipe 'kind: pipe' reads"},
           {"{devices: [" + pipe + "], kind: pipe}", ""}}) {  // a pipe no one writes into: no pedal
    ::testing::internal::CaptureStderr();
    auto h = hubot::testing::Harness::on_wall_clock("pedals", c.params, "pedals");
    PedalsHeard heard(h->process().dds().domain());
    h->advance(600ms);
    h->process().stop();
    const std::string log = ::testing::internal::GetCapturedStderr();
    const auto s = heard.samples();
    ASSERT_GE(s.size(), 5u) << c.params;
    for (const auto& p : s)
      EXPECT_TRUE(p.takeover() && !p.engage() && !p.collaborate()) << c.params;
    if (!c.says.empty()) {
      EXPECT_THAT(log, ::testing::HasSubstr(c.says)) << c.params;
    }
  }
}

TEST(Pedals, TwoPedalsOnOneKeyAreAClearStartError) {
  try {
    auto h = hubot::testing::Harness::on_wall_clock(
        "pedals", "{devices: [/dev/null], takeover_key: 48}", "pedals");
    h->advance(10ms);
    FAIL() << "started";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("two pedals on key 48: takeover and collaborate"));
  }
}

}  // namespace
