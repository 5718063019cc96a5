// The simulated surgeon with the fake-publisher harness: its trial report under injected input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace hubot;
using namespace std::chrono_literals;

namespace {

TEST(SimOperator, ATrialReportNeverSaysNanOrInfUnderInjectedInput) {
  // Master states with a NaN and a 1e308 coordinate once printed "master distance left nan m
  // right inf m": such samples are not measured, and what cannot be computed says so.
  char dir[] = "/tmp/hubot_sim_operator_test.XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string report = std::string(dir) + "/trial.yaml";
  hubot::testing::Harness h("sim_operator", "{stop_when_done: false, report: " + report + "}",
                            "surgeon");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h.publisher<msg::MasterState>("masters/measured_cp");
  msg::RobotState r;
  r.valid(true);
  for (std::size_t a = 0; a < 2; ++a) {
    r.arms()[a].tip().position().x(0.02);
    r.arms()[a].tip().position().y(a == 0 ? 0.09 : -0.07);
    r.arms()[a].tip().position().z(-0.06);
    r.arms()[a].tip().orientation().w(1);
  }
  msg::MasterState m;
  m.valid(true);
  for (int i = 0; i < 300; ++i) {
    m.masters()[0].stylus().position().x(0.0001 * i);
    m.masters()[1].stylus().position().x(-0.0001 * i);
    if (i == 100) masters.nan_next("masters[0].stylus.position.y");
    if (i == 150) masters.set_field_next("masters[1].stylus.position.z", "1e308");
    masters.publish(m);
    robot.publish(r);
    h.advance(1ms);
  }
  h.process().stop();
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_FALSE(text.str().empty()) << "no report written";
  EXPECT_THAT(text.str(), ::testing::Not(::testing::HasSubstr("nan")));
  EXPECT_THAT(text.str(), ::testing::Not(::testing::HasSubstr("inf")));
  EXPECT_THAT(text.str(), ::testing::HasSubstr("master_distance_m: [0."));
}

}  // namespace
