// The in-process bus of a simulated-clock graph (runtime/src/local_bus.hpp) keeps the DDS rules
// the runtime relies on: matching by topic, type and QoS, keep-last depth, a transient-local
// writer's history for a late reader, sequence numbers with a gap for a lost sample, the writers
// of a topic, and source times on the graph's clock.
#include <gtest/gtest.h>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/dds.hpp"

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

}  // namespace
