// Every transition of the mode machine, the takeover within one cycle from each mode, and
// stale or invalid input sending it to FULLY_MANUAL.
#include "hubot/execution/modes.hpp"

#include <gtest/gtest.h>

namespace {

using namespace hubot::execution;

ModeInputs ok() {
  ModeInputs in;
  in.robot_ok = in.masters_ok = in.path_ok = true;
  return in;
}

/// A machine collaborating in `m`.
ModeMachine in_mode(Mode m) {
  ModeMachine s;
  ModeInputs in = ok();
  in.collaborate = true;
  in.automated = m == Mode::kAutomated;
  if (m != Mode::kFullyManual) {
    EXPECT_TRUE(s.update(in));
  }
  EXPECT_EQ(s.mode(), m);
  return s;
}

TEST(Modes, StartsFullyManualAndWaitsForTheCollaboratePedal) {
  ModeMachine s;
  EXPECT_EQ(s.mode(), Mode::kFullyManual);
  EXPECT_FALSE(s.update(ok()));
  ModeInputs in = ok();
  in.collaborate = true;
  in.path_ok = false;
  EXPECT_FALSE(s.update(in));
  EXPECT_NE(s.reason().find("no guiding path"), std::string::npos);
}

TEST(Modes, TheLabelDecidesBetweenGuidanceAndAutomated) {
  ModeMachine s = in_mode(Mode::kHapticGuidance);
  ModeInputs in = ok();
  in.automated = true;
  EXPECT_TRUE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kAutomated);
  EXPECT_EQ(s.reason(), "automated surgeme");
  in.segment_end = true;
  EXPECT_TRUE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kHapticGuidance);
  EXPECT_EQ(s.reason(), "end of the automated segment");
  EXPECT_FALSE(s.update(in)) << "the finished segment does not start again";
  in = ok();
  in.automated = true;
  s.update(in);
  ASSERT_EQ(s.mode(), Mode::kAutomated);
  in.automated = false;
  EXPECT_TRUE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kHapticGuidance);
  EXPECT_EQ(s.reason(), "manual surgeme");
}

TEST(Modes, AutomatedNeverStartsWhileAToolIsNear) {
  ModeMachine s = in_mode(Mode::kHapticGuidance);
  ModeInputs in = ok();
  in.automated = true;
  in.tool_near = true;
  EXPECT_FALSE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kHapticGuidance);
  in.tool_near = false;
  EXPECT_TRUE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kAutomated);
  // Nor when collaboration starts on an automated surgeme with a tool near.
  ModeMachine f;
  in.collaborate = true;
  in.tool_near = true;
  EXPECT_TRUE(f.update(in));
  EXPECT_EQ(f.mode(), Mode::kHapticGuidance);
}

TEST(Modes, TakeoverFromEveryModeInOneCycle) {
  for (Mode m : {Mode::kFullyManual, Mode::kHapticGuidance, Mode::kAutomated}) {
    ModeMachine s = in_mode(m);
    ModeInputs in = ok();
    in.takeover = true;
    in.automated = true;
    s.update(in);
    EXPECT_EQ(s.mode(), Mode::kFullyManual) << mode_name(m);
    EXPECT_FALSE(s.collaborating());
    if (m != Mode::kFullyManual) {
      EXPECT_EQ(s.reason(), "takeover pedal");
    }
    // And it stays there without the collaborate pedal.
    in.takeover = false;
    EXPECT_FALSE(s.update(in));
    EXPECT_EQ(s.mode(), Mode::kFullyManual);
    // The collaborate pedal returns to collaboration.
    in.collaborate = true;
    EXPECT_TRUE(s.update(in));
    EXPECT_EQ(s.mode(), Mode::kAutomated);
  }
}

TEST(Modes, StaleOrInvalidInputGoesFullyManualAndSaysWhy) {
  for (int which = 0; which < 3; ++which)
    for (Mode m : {Mode::kHapticGuidance, Mode::kAutomated}) {
      ModeMachine s = in_mode(m);
      ModeInputs in = ok();
      in.automated = m == Mode::kAutomated;
      if (which == 0) in.robot_ok = false;
      if (which == 1) in.masters_ok = false;
      if (which == 2) in.path_ok = false;
      EXPECT_TRUE(s.update(in));
      EXPECT_EQ(s.mode(), Mode::kFullyManual);
      const char* why[] = {"robot state", "master state", "guiding path lost"};
      EXPECT_NE(s.reason().find(why[which]), std::string::npos) << s.reason();
      // Coming back does not resume collaboration by itself.
      EXPECT_FALSE(s.update(ok()));
      EXPECT_EQ(s.mode(), Mode::kFullyManual);
    }
}

TEST(Modes, TheReasonFollowsTheCauseAsItIsNow) {
  // Once: the reason "second writer ..." stayed 41 s after that writer had gone, and a link lost
  // meanwhile was never shown.
  ModeMachine s = in_mode(Mode::kHapticGuidance);
  ModeInputs in = ok();
  in.alarm = "second writer of robot/servo_cp: 'intruder'";
  EXPECT_TRUE(s.update(in));
  EXPECT_EQ(s.reason(), "second writer of robot/servo_cp: 'intruder'");
  in.alarm = {};
  in.robot_ok = false;  // the writer gone, the link lost
  EXPECT_FALSE(s.update(in));
  EXPECT_NE(s.reason().find("link lost"), std::string::npos) << s.reason();
  in.robot_ok = true;
  in.alarm = "the pedals not heard for 0.5 s";
  s.update(in);
  EXPECT_EQ(s.reason(), "the pedals not heard for 0.5 s");
  EXPECT_FALSE(s.update(ok()));
  EXPECT_EQ(s.mode(), Mode::kFullyManual);
  EXPECT_NE(s.reason().find("is over: fully manual until the collaborate pedal"), std::string::npos)
      << s.reason();
  // The takeover pedal's reason is not a cause that goes by itself: it stays.
  ModeMachine t = in_mode(Mode::kHapticGuidance);
  ModeInputs take = ok();
  take.takeover = true;
  t.update(take);
  t.update(ok());
  EXPECT_EQ(t.reason(), "takeover pedal");
}

TEST(Modes, StaleInputWinsOverTheCollaboratePedal) {
  ModeMachine s;
  ModeInputs in = ok();
  in.collaborate = true;
  in.robot_ok = false;
  EXPECT_FALSE(s.update(in));
  EXPECT_EQ(s.mode(), Mode::kFullyManual);
  EXPECT_FALSE(s.collaborating());
}

}  // namespace
