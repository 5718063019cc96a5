// motion_monitor on the simulated clock, fed robot states by a fake publisher: each tip's path
// length from valid steps, an invalid or non-finite state counted and never used, a glitch
// longer than max_step not added, the longest gap between states, reported at its rate.
#include <gtest/gtest.h>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace std::chrono_literals;
namespace msg = hubot::msg;

TEST(MotionMonitor, PathLengthsFromValidStepsOnlyAndTheLongestGap) {
  hubot::testing::Harness h("motion_monitor", "{report_rate: 10, max_step: 0.05}");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto& stats = h.probe<msg::MotionStats>("monitor/motion_stats");
  msg::RobotState s;
  s.valid(true);
  for (auto& a : s.arms()) a.tip().orientation().w(1.0);
  auto send = [&](double left_x, std::chrono::milliseconds after) {
    s.arms()[0].tip().position().x(left_x);
    robot.publish(s);
    h.advance(after);
  };
  for (int i = 0; i <= 10; ++i) send(0.01 * i, 10ms);  // 10 steps of 1 cm: 0.1 m
  s.valid(false);
  send(0.5, 10ms);  // invalid: counted, not used
  s.valid(true);
  robot.nan_next("arms[1].tip.position.y");
  send(0.11, 10ms);   // non-finite on the right: counted, not used
  send(0.11, 250ms);  // 1 cm more, then a gap of 0.25 s
  send(0.31, 10ms);   // a 0.2 m glitch: not added
  send(0.32, 200ms);  // 1 cm
  ASSERT_FALSE(stats.empty());
  const auto& last = stats.last();
  EXPECT_NEAR(last.travelled()[0], 0.12, 1e-9);
  EXPECT_NEAR(last.travelled()[1], 0.0, 1e-12);
  EXPECT_EQ(last.samples(), 14u);
  EXPECT_EQ(last.rejected(), 2u);
  EXPECT_NEAR(last.max_gap_s(), 0.25, 0.011);
  EXPECT_NEAR(static_cast<double>(stats.count()), 6, 1) << "10 Hz over about 0.6 s";
  EXPECT_TRUE(h.failures().empty());
}
