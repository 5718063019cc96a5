// motion_generator on the simulated clock: both tips trace the figure-eight about their homes
// (the left at its widest a quarter cycle in, both home again after a whole one, the right
// mirrored), every sample valid, pedal down, in sequence, at the rate asked.
#include <gtest/gtest.h>

#include <cmath>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace std::chrono_literals;
namespace msg = hubot::msg;

TEST(MotionGenerator, BothTipsTraceTheFigureEightAboutTheirHomesAtTheRate) {
  hubot::testing::Harness h("motion_generator",
                            "{rate: 100, amplitude: 0.02, cycle: 4, left_home: [0.05, 0.02, -0.1], "
                            "right_home: [0.05, -0.02, -0.1]}");
  auto& states = h.probe<msg::RobotState>("robot/measured_cp");
  h.advance(1s);
  ASSERT_NEAR(static_cast<double>(states.count()), 100, 1) << "100 Hz";
  const auto& quarter = states.last();
  EXPECT_NEAR(quarter.arms()[0].tip().position().x(), 0.07, 1e-3)
      << "a quarter cycle in: the widest";
  EXPECT_NEAR(quarter.arms()[1].tip().position().x(), 0.07, 1e-3);
  h.advance(3s);
  const auto& whole = states.last();
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(whole.arms()[static_cast<std::size_t>(a)].tip().position().x(), 0.05, 1e-3)
        << "home after a whole cycle";
    EXPECT_NEAR(whole.arms()[static_cast<std::size_t>(a)].tip().position().z(), -0.1, 1e-12);
  }
  std::uint32_t seq = 0;
  for (std::size_t i = 0; i < states.count(); ++i) {
    const auto& s = states.samples()[i];
    EXPECT_TRUE(s.valid());
    EXPECT_EQ(s.run_level(), msg::RUN_LEVEL_PEDAL_DOWN);
    EXPECT_GT(s.header().seq(), seq);
    seq = s.header().seq();
    const auto& l = s.arms()[0].tip().position();
    const auto& r = s.arms()[1].tip().position();
    EXPECT_LE(std::abs(l.x() - 0.05), 0.02 + 1e-12) << "within the amplitude";
    EXPECT_NEAR(l.x(), r.x(), 1e-12) << "the same x";
    EXPECT_NEAR(l.y() - 0.02, -(r.y() + 0.02), 1e-12) << "the right mirrored in y";
    EXPECT_GE(s.arms()[0].grasp(), 0.1 - 1e-12);
    EXPECT_LE(s.arms()[0].grasp(), 0.7 + 1e-12);
  }
}
