// The fake-publisher harness: faults reach the component as promised.
#include "hubot/runtime/testing/harness.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "hubot/idl/msgs.hpp"

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

msg::RobotState state_at(double x) {
  msg::RobotState s;
  s.valid(true);
  s.arms()[0].tip().position().x(x);
  s.arms()[1].tip().position().x(-x);
  s.arms()[0].tip().orientation().w(1);
  s.arms()[1].tip().orientation().w(1);
  return s;
}

struct MonitorTest : ::testing::Test {
  hubot::testing::Harness h{"motion_monitor", "{report_rate: 1000, max_step: 0.05}"};
  hubot::testing::FakePublisher<msg::RobotState> robot =
      h.publisher<msg::RobotState>("robot/measured_cp");
  hubot::testing::Probe<msg::MotionStats>& stats =
      h.probe<msg::MotionStats>("monitor/motion_stats");

  void feed(int n, double step) {
    for (int i = 0; i < n; ++i) {
      robot.publish(state_at(x_));
      x_ += step;
      h.advance(1ms);
    }
  }
  double x_ = 0;
};

TEST_F(MonitorTest, MeasuresPathLength) {
  feed(11, 0.001);  // 10 steps of 1 mm per arm
  ASSERT_FALSE(stats.empty());
  EXPECT_NEAR(stats.last().travelled()[0], 0.010, 1e-12);
  EXPECT_NEAR(stats.last().travelled()[1], 0.010, 1e-12);
  EXPECT_EQ(stats.last().samples(), 11u);
}

TEST_F(MonitorTest, NanValuesAreRejectedNotUsed) {
  feed(2, 0.001);
  robot.nan_next("arms[1].tip.position.y");
  feed(1, 0.001);
  robot.set_field_next("arms[0].grasp", "-.inf");
  feed(1, 0.001);
  feed(1, 0.001);
  EXPECT_EQ(stats.last().rejected(), 2u);
  EXPECT_EQ(stats.last().samples(), 3u);
  EXPECT_TRUE(std::isfinite(stats.last().travelled()[0]));
}

TEST_F(MonitorTest, OutOfRangeJumpIsNotTravel) {
  feed(2, 0.001);
  robot.set_field_next("arms[0].tip.position.x", "5.0");  // a 5 m glitch
  feed(1, 0.001);
  EXPECT_EQ(stats.last().samples(), 3u);
  EXPECT_NEAR(stats.last().travelled()[0], 0.001, 1e-12);  // neither jump counted
}

TEST_F(MonitorTest, DroppedSamplesShowAsAGap) {
  feed(3, 0.001);
  robot.drop_next(5);
  feed(6, 0.001);
  EXPECT_EQ(robot.dropped(), 5u);
  EXPECT_EQ(stats.last().samples(), 4u);
  EXPECT_NEAR(stats.last().max_gap_s(), 0.006, 1e-9);
}

TEST_F(MonitorTest, DuplicatesArriveTwice) {
  feed(2, 0.001);
  robot.duplicate_next();
  feed(1, 0.001);
  EXPECT_EQ(robot.sent(), 4u);
  EXPECT_EQ(stats.last().samples(), 4u);
  EXPECT_NEAR(stats.last().travelled()[0], 0.002, 1e-12);
}

TEST_F(MonitorTest, DelayedSamplesArriveLater) {
  robot.delay(10ms);
  robot.publish(state_at(0));
  h.advance(9ms);
  const auto before = stats.last().samples();
  h.advance(2ms);
  EXPECT_EQ(before, 0u);
  EXPECT_EQ(stats.last().samples(), 1u);
}

TEST(Harness, ProbesRecordReceiveTimes) {
  hubot::testing::Harness h("motion_generator", "{rate: 100}");
  auto& out = h.probe<msg::RobotState>("robot/measured_cp");
  h.advance(50ms);
  ASSERT_EQ(out.count(), 5u);
  EXPECT_EQ(out.infos()[0].receive_time, 10ms);
  EXPECT_EQ(out.infos()[4].receive_time, 50ms);
  EXPECT_TRUE(out.last().valid());
}

TEST(Harness, MisuseIsAClearError) {
  hubot::testing::Harness h("motion_monitor");
  EXPECT_THROW(h.publisher<msg::RobotState>("robot/nowhere"), std::invalid_argument);
  EXPECT_THROW(h.publisher<msg::Pedals>("robot/measured_cp"), std::invalid_argument);
  auto p = h.publisher<msg::RobotState>("robot/measured_cp");
  p.set_field_next("arms[7].grasp", "1");
  EXPECT_THROW(p.publish(msg::RobotState()), std::invalid_argument);
  EXPECT_THROW(hubot::testing::Harness("no_such_component"), std::invalid_argument);
}

TEST(Harness, IsolatedDomainsDoNotCollide) {
  const int d = hubot::testing::isolated_domain();
  EXPECT_GE(d, 100);
  EXPECT_LE(d, 232);
  EXPECT_EQ(d, hubot::testing::isolated_domain());
}

}  // namespace
