// The in-process bus (runtime/src/local_bus.hpp) keeps the DDS rules the runtime relies on:
// matching by topic, type and QoS, keep-last depth, a transient-local writer's history for a
// late reader, sequence numbers with a gap for a lost sample, the writers of a topic, and source
// times on the graph's clock. On the wall clock it carries a process's own samples while DDS
// carries those of the other processes, both ways, each sample once.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace hubot;

namespace {

constexpr const char* kType = "hubot::msg::PoseStamped";

struct Local : ::testing::Test {
  DdsSession session{0, "local-bus-test", true};
  std::int64_t now = 1000;
  void SetUp() override {
    session.use_clock([this] { return now; });
  }
  static msg::PoseStamped pose(double x) {
    msg::PoseStamped p;
    p.value().position().x(x);
    return p;
  }
};

TEST_F(Local, ASampleReachesTheMatchingReaderInsideWriteWithItsSequenceAndTheGraphsTime) {
  int notified = 0;
  auto reader =
      session.create_reader("a", kType, builtin_qos_profiles().at("sensor"), [&] { ++notified; });
  auto writer = session.create_writer("a", kType, builtin_qos_profiles().at("sensor"), "g/w");
  EXPECT_EQ(reader->matched_writers(), 1);
  EXPECT_EQ(writer->matched_readers(), 1);
  const auto p = pose(0.5);
  ASSERT_TRUE(writer->write(&p));
  EXPECT_EQ(notified, 1);  // inside write()
  msg::PoseStamped got;
  SampleInfo info;
  ASSERT_TRUE(reader->take(&got, info));
  EXPECT_EQ(got.value().position().x(), 0.5);
  EXPECT_EQ(info.sequence, 1u);
  EXPECT_EQ(info.source_time.count(), 1000);
  EXPECT_FALSE(reader->take(&got, info));
  // Another topic, another type, or a QoS it cannot serve: no match.
  auto other_topic = session.create_reader("b", kType, builtin_qos_profiles().at("sensor"), [] {});
  auto reliable = session.create_reader("a", kType, builtin_qos_profiles().at("default"), [] {});
  EXPECT_EQ(other_topic->matched_writers(), 0);
  EXPECT_EQ(reliable->matched_writers(), 0)
      << "a best-effort writer cannot serve a reliable reader";
  EXPECT_THROW(
      session.create_writer("a", "hubot::msg::RobotState", builtin_qos_profiles().at("sensor")),
      std::runtime_error);
  // The writers of the topic, with their identity.
  const auto writers = session.writers_of("a");
  ASSERT_EQ(writers.size(), 1u);
  EXPECT_EQ(writers[0].identity, "g/w");
}

TEST_F(Local, KeepLastDepthLostSamplesAndTheLatchedHistory) {
  QosProfile two = builtin_qos_profiles().at("sensor");
  two.depth = 2;
  auto reader = session.create_reader("a", kType, two, [] {});
  auto writer = session.create_writer("a", kType, builtin_qos_profiles().at("sensor"));
  for (int i = 1; i <= 3; ++i) {
    const auto p = pose(i);
    writer->write(&p);
  }
  msg::PoseStamped got;
  SampleInfo info;
  ASSERT_TRUE(reader->take(&got, info));
  EXPECT_EQ(got.value().position().x(), 2.0) << "keep last 2: the first is gone";
  ASSERT_TRUE(reader->take(&got, info));
  // A sample written to be lost: the next one taken shows the gap.
  std::vector<std::uint8_t> raw;
  const auto p = pose(4);
  writer->write(&p);
  ASSERT_TRUE(reader->take_raw(raw, info));
  writer->write_raw_lost(raw);
  writer->write_raw(raw);
  ASSERT_TRUE(reader->take(&got, info));
  EXPECT_EQ(info.sequence, 6u) << "5 was lost";
  EXPECT_FALSE(reader->take(&got, info));
  // A latched writer's last sample reaches a reader that comes later, and only one that asks.
  auto latched = session.create_writer("path", kType, builtin_qos_profiles().at("latched"));
  const auto path = pose(7);
  latched->write(&path);
  int notified = 0;
  auto late = session.create_reader("path", kType, builtin_qos_profiles().at("latched"),
                                    [&] { ++notified; });
  EXPECT_EQ(notified, 1);
  ASSERT_TRUE(late->take(&got, info));
  EXPECT_EQ(got.value().position().x(), 7.0);
  QosProfile volatile_reader = builtin_qos_profiles().at("default");
  volatile_reader.depth = 1;
  auto late_volatile = session.create_reader("path", kType, volatile_reader, [] {});
  EXPECT_FALSE(late_volatile->take(&got, info));
}

TEST_F(Local, AReaderGoneIsNotCalledAndAWriterGoneIsNoLongerAWriterOfTheTopic) {
  int notified = 0;
  auto writer = session.create_writer("a", kType, builtin_qos_profiles().at("sensor"));
  {
    auto reader =
        session.create_reader("a", kType, builtin_qos_profiles().at("sensor"), [&] { ++notified; });
  }
  const auto p = pose(1);
  EXPECT_TRUE(writer->write(&p));
  EXPECT_EQ(notified, 0);
  EXPECT_EQ(writer->matched_readers(), 0);
  std::vector<std::string> changed;
  session.on_writers_changed([&](const std::string& t) { changed.push_back(t); });
  writer.reset();
  EXPECT_TRUE(session.writers_of("a").empty());
  EXPECT_EQ(changed, std::vector<std::string>{"a"});
  session.on_writers_changed(nullptr);
}

// ---------------------------------------------------------------------------- the wall clock
// Two participants in one test program are two processes to DDS: "this" one and "another".

/// Asks `done` until it says yes (once: it may take what it checks), for up to 10 s.
bool eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 1000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

struct Wall : ::testing::Test {
  int domain = hubot::testing::isolated_domain();
  DdsSession self{domain, "bus-test-self"};
  DdsSession other{domain, "bus-test-other"};
  static msg::PoseStamped pose(double x) { return Local::pose(x); }
  static QosProfile qos(const char* name) {
    QosProfile q = builtin_qos_profiles().at(name);
    if (q.depth < 100 && q.durability == QosProfile::Durability::kVolatile) q.depth = 100;
    return q;
  }
};

TEST_F(Wall, AProcesssOwnSampleComesThroughTheBusOnceWhileAnotherProcessGetsItThroughDds) {
  std::atomic<int> notified{0};
  std::atomic<bool> on_writing_thread{true};
  const auto writing_thread = std::this_thread::get_id();
  auto mine = self.create_reader("a", kType, qos("default"), [&] {
    ++notified;
    if (std::this_thread::get_id() != writing_thread) on_writing_thread = false;
  });
  std::atomic<int> theirs_notified{0};
  auto theirs = other.create_reader("a", kType, qos("default"), [&] { ++theirs_notified; });
  auto writer = self.create_writer("a", kType, qos("default"), "g/w");
  // One reader here, one in the other process (it makes the writer write to DDS too).
  ASSERT_TRUE(eventually([&] { return writer->matched_readers() == 2; }))
      << writer->matched_readers();
  ASSERT_TRUE(eventually([&] { return theirs->matched_writers() == 1; }));
  EXPECT_EQ(mine->matched_writers(), 1) << "the writer of this process, counted once";
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    const auto p = pose(i);
    ASSERT_TRUE(writer->write(&p));
    EXPECT_GE(notified.load(), i + 1) << "delivered inside write()";
  }
  ASSERT_TRUE(writer->wait_for_acknowledgments(std::chrono::seconds(5)));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a duplicate would be here now
  const auto writers = self.writers_of("a");
  ASSERT_EQ(writers.size(), 1u);
  msg::PoseStamped got;
  SampleInfo info;
  int taken = 0;
  while (mine->take(&got, info)) {
    EXPECT_EQ(got.value().position().x(), taken);
    EXPECT_EQ(info.writer_id, writers[0].id) << "the id the single-writer rule knows it by";
    EXPECT_EQ(info.sequence, static_cast<std::uint64_t>(taken + 1));
    ++taken;
  }
  EXPECT_EQ(taken, n) << "each sample once: not again through DDS";
  EXPECT_TRUE(on_writing_thread.load());
  int remote = 0;
  while (theirs->take(&got, info)) {
    EXPECT_EQ(got.value().position().x(), remote++);
    EXPECT_EQ(info.writer_id, writers[0].id);
  }
  EXPECT_EQ(remote, n);
  EXPECT_GE(theirs_notified.load(), 1);
}

TEST_F(Wall, AnotherProcesssSamplesReachAReaderHereBesideThoseOfThisProcess) {
  auto mine = self.create_reader("a", kType, qos("default"), [] {});
  auto local_writer = self.create_writer("a", kType, qos("default"), "g/here");
  auto remote_writer = other.create_writer("a", kType, qos("default"), "g/there");
  ASSERT_TRUE(eventually([&] { return mine->matched_writers() == 2; })) << mine->matched_writers();
  ASSERT_TRUE(eventually([&] { return remote_writer->matched_readers() == 1; }));
  EXPECT_EQ(local_writer->matched_readers(), 1) << "no reader in the other process";
  const auto here = pose(1), there = pose(2);
  ASSERT_TRUE(remote_writer->write(&there));
  ASSERT_TRUE(local_writer->write(&here));
  msg::PoseStamped got;
  SampleInfo info;
  std::vector<double> seen;
  ASSERT_TRUE(eventually([&] {
    while (mine->take(&got, info)) seen.push_back(got.value().position().x());
    return seen.size() >= 2;
  }));
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<double>{1, 2}));
  EXPECT_EQ(self.writers_of("a").size(), 2u);
}

TEST_F(Wall, ALatchedSampleWrittenBeforeAnyoneListensReachesALateReaderOfAnotherProcess) {
  auto writer = self.create_writer("path", kType, qos("latched"), "g/learner");
  const auto p = pose(7);
  ASSERT_TRUE(writer->write(&p)) << "no reader anywhere yet";
  auto late = other.create_reader("path", kType, qos("latched"), [] {});
  auto late_here = self.create_reader("path", kType, qos("latched"), [] {});
  msg::PoseStamped got;
  SampleInfo info;
  EXPECT_TRUE(eventually([&] { return late->take(&got, info); }))
      << "the history of a transient-local writer goes to DDS even with no reader there";
  EXPECT_EQ(got.value().position().x(), 7);
  int here = 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  while (late_here->take(&got, info)) ++here;
  EXPECT_EQ(here, 1) << "the late reader of this process: the bus's history, not DDS's again";
}

}  // namespace
