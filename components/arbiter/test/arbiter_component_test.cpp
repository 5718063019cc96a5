// The arbiter component with the fake-publisher harness: teleoperation increments, the path
// from the learner's topic, collaboration and takeover within one cycle, stale and NaN input
// going fully manual with the robot held, bad parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

using namespace hubot;
using namespace std::chrono_literals;

namespace {

struct Bench {
  explicit Bench(
      const std::string& params =
          "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]}")
      : h("arbiter", params, "arbiter"),
        robot(h.publisher<msg::RobotState>("robot/measured_cp")),
        masters(h.publisher<msg::MasterState>("masters/measured_cp")),
        pedals(h.publisher<msg::Pedals>("console/pedals")),
        path(h.publisher<msg::GuidingPath>("learner/guiding_path")),
        commands(h.probe<msg::RobotCommand>("robot/servo_cp")),
        states(h.probe<msg::ArbiterState>("arbiter/state")) {
    r.valid(true);
    m.valid(true);
    for (std::size_t a = 0; a < 2; ++a) {
      r.arms()[a].tip().position().x(a == 0 ? 0.0 : 0.0);
      r.arms()[a].tip().position().y(a == 0 ? 0.0 : 0.05);
      r.arms()[a].tip().position().z(-0.1);
      r.arms()[a].tip().orientation().w(1);
      r.arms()[a].grasp(0.3);
      m.masters()[a].stylus().orientation().w(1);
    }
  }
  /// One millisecond: the robot and masters as they are now.
  /// One millisecond: the masters, then the robot state (each robot state runs a cycle).
  void tick(bool send_robot = true) {
    masters.publish(m);
    if (send_robot) robot.publish(r);
    h.advance(1ms);
  }
  void press(bool takeover, bool collaborate) {
    msg::Pedals p;
    p.takeover(takeover);
    p.collaborate(collaborate);
    pedals.publish(p);
  }
  /// The path sent, the collaborate pedal pressed: true once in HAPTIC_GUIDANCE (the first
  /// surgeme).
  bool guided() {
    send_path();
    tick();
    press(false, true);
    tick();
    return states.last().mode() == msg::MODE_HAPTIC_GUIDANCE;
  }
  /// Three surgemes along x, a point per half millimetre, 20 ms apart; the middle one automated.
  /// With `with_states`, one CHMM state per surgeme; `gap` leaves point 50 out of them.
  void send_path(bool with_states = false, bool gap = false) {
    msg::GuidingPath g;
    if (with_states) {
      g.state_step(0.04);
      const unsigned spans[3][2] = {{0, 49}, {gap ? 51u : 50u, 149}, {150, 199}};
      for (const auto& span : spans) {
        msg::ProgressState q;
        q.first(span[0]);
        q.last(span[1]);
        q.stay(0.9);
        for (std::size_t a = 0; a < 2; ++a) {
          q.arms()[a].mean()[0] = 0.0005 * (span[0] + span[1]) / 2.0;
          q.arms()[a].mean()[1] = a == 0 ? 0.0 : 0.05;
          q.arms()[a].mean()[2] = -0.1;
          q.arms()[a].mean()[3] = 0.3;
          for (int d = 0; d < 4; ++d)
            q.arms()[a].covariance()[static_cast<std::size_t>(5 * d)] = 1e-4;
        }
        g.states().push_back(q);
      }
    }
    for (std::size_t a = 0; a < 2; ++a)
      for (int i = 0; i < 200; ++i) {
        msg::PathPoint p;
        const unsigned s = i < 50 ? 0 : i < 150 ? 1 : 2;
        p.surgeme(s);
        p.label(s == 1 ? msg::LABEL_AUTOMATED : msg::LABEL_MANUAL);
        p.t(0.02 * (i - (s == 0 ? 0 : s == 1 ? 50 : 150)));
        p.position().x(0.0005 * i);
        p.position().y(a == 0 ? 0.0 : 0.05);
        p.position().z(-0.1);
        p.orientation().w(1);
        p.grasp(0.3);
        g.arms()[a].points().push_back(p);
      }
    path.publish(g);
  }

  hubot::testing::Harness h;
  hubot::testing::FakePublisher<msg::RobotState> robot;
  hubot::testing::FakePublisher<msg::MasterState> masters;
  hubot::testing::FakePublisher<msg::Pedals> pedals;
  hubot::testing::FakePublisher<msg::GuidingPath> path;
  hubot::testing::Probe<msg::RobotCommand>& commands;
  hubot::testing::Probe<msg::ArbiterState>& states;
  msg::RobotState r;
  msg::MasterState m;
};

TEST(ArbiterComponent, FullyManualSendsTheMastersMotionAsIncrements) {
  Bench b;
  b.tick();
  b.tick();
  ASSERT_FALSE(b.states.empty());
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  b.m.masters()[0].stylus().position().x(0.01);  // 1 cm to the right: 3 mm along ITP Y = robot Y
  b.tick();
  const auto& c = b.commands.last();
  EXPECT_EQ(c.kind(), msg::COMMAND_INCREMENT);
  EXPECT_TRUE(c.arms()[0].active());
  EXPECT_NEAR(c.arms()[0].target().position().y(), 0.003, 1e-12);
  EXPECT_NEAR(c.arms()[1].target().position().y(), 0.0, 1e-12);
  EXPECT_GE(b.commands.count(), 3u);
}

TEST(ArbiterComponent, CollaborationFollowsTheLabelsAndTakeoverIsImmediate) {
  Bench b;
  b.send_path();
  b.tick();
  b.press(false, true);
  b.tick();
  b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE) << b.states.last().reason();
  EXPECT_EQ(b.states.last().reason(), "collaborate pedal: manual surgeme");
  // The robot is moved by the surgeon into the automated surgeme.
  for (int i = 0; i < 5; ++i) {
    b.r.arms()[0].tip().position().x(0.06);
    b.r.arms()[1].tip().position().x(0.06);
    b.tick();
  }
  EXPECT_EQ(b.states.last().mode(), msg::MODE_AUTOMATED) << b.states.last().reason();
  EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_ABSOLUTE);
  EXPECT_GE(b.states.last().arms()[0].path_index(), 50u);
  // Takeover: the very next cycle is fully manual and sends increments again.
  b.press(true, false);
  b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_EQ(b.states.last().reason(), "takeover pedal");
  EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_INCREMENT);
}

// `hubot param set arbiter window`: the search reaches as far as the new window from the
// next cycle on; a window outside its range, or the graph's teleoperation geometry, is refused.
TEST(ArbiterComponent, ThePathsChmmStatesAreFollowedAndStatesThatDoNotFitAreRefusedAlone) {
  Bench b;
  const auto forward = [&] {
    return hubot::testing::counter_value(b.h.process(),
                                         "of them followed by the forward algorithm");
  };
  b.send_path(true);
  for (int k = 0; k < 3; ++k) b.tick();  // the slow side takes it, the next cycle swaps it in
  EXPECT_EQ(hubot::testing::counter_value(b.h.process(), "guiding paths taken"), 1u);
  EXPECT_EQ(forward(), 1u) << "the default: the forward algorithm over the path's states";
  // States with a gap (point 50 in none): the path is taken, its states refused, the windowed
  // search follows it.
  b.send_path(true, true);
  for (int k = 0; k < 3; ++k) b.tick();
  EXPECT_EQ(hubot::testing::counter_value(b.h.process(), "guiding paths taken"), 2u);
  EXPECT_EQ(forward(), 1u);
  for (auto& arm : b.r.arms()) arm.tip().position().x(0.01);  // at point 20
  for (int k = 0; k < 5; ++k) b.tick();
  EXPECT_EQ(b.states.last().arms()[0].path_index(), 20u) << "followed all the same";
  // A path without states: the windowed search too.
  b.send_path();
  for (int k = 0; k < 3; ++k) b.tick();
  EXPECT_EQ(hubot::testing::counter_value(b.h.process(), "guiding paths taken"), 3u);
  EXPECT_EQ(forward(), 1u);
}

TEST(ArbiterComponent, ItsSearchWindowChangesWhileRunning) {
  Bench b;
  ASSERT_TRUE(b.guided());
  const auto narrow = b.h.set_parameter("window", "5", "arbiter");
  ASSERT_TRUE(narrow.accepted) << narrow.reason;
  for (auto& arm : b.r.arms())
    arm.tip().position().x(0.02);  // at point 40, 2 cm on (not lost to the window)
  b.tick();
  // 5 points ahead, then through the next 1 cm (still_m, 20 points here) and one.
  EXPECT_GE(b.states.last().arms()[0].path_index(), 25u);
  EXPECT_LE(b.states.last().arms()[0].path_index(), 26u);
  ASSERT_TRUE(b.h.set_parameter("window", "100", "arbiter").accepted);
  b.tick();
  EXPECT_EQ(b.states.last().arms()[0].path_index(), 40u);
  EXPECT_EQ(std::get<std::int64_t>(b.h.process().parameters("arbiter").at("window")), 100);
  const auto zero = b.h.set_parameter("window", "0", "arbiter");
  EXPECT_FALSE(zero.accepted);
  EXPECT_THAT(zero.reason, ::testing::HasSubstr("outside the allowed range [1, 10000]"));
  const auto text = b.h.set_parameter("window", "wide", "arbiter");
  EXPECT_FALSE(text.accepted);
  const auto scale = b.h.set_parameter("scale", "0.5", "arbiter");
  EXPECT_FALSE(scale.accepted);
  EXPECT_THAT(scale.reason, ::testing::HasSubstr("the graph's own (its 'teleoperation:' section)"));
  EXPECT_EQ(b.h.set_parameter("window", "7", "nobody").reason,
            "no component 'nobody' in this process");
}

/// Both sites as vision publishes them, stamped at capture (`stamp`).
msg::Landmarks sites(float confidence, std::chrono::nanoseconds stamp) {
  msg::Landmarks l;
  set_stamp(l.header(), stamp);
  for (std::uint32_t id = 2; id < 4; ++id) {
    msg::Landmark m;
    m.id(id);
    m.position().x(0.05);
    m.position().y(id == 2 ? 0.06 : -0.04);
    m.position().z(-0.12);
    m.confidence(confidence);
    l.items().push_back(m);
  }
  return l;
}

TEST(ArbiterComponent, ASiteLostLongerThanItsTimeoutMakesItFullyManual) {
  Bench b(
      "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], "
      "site_timeout: 0.5}");
  auto landmarks = b.h.publisher<msg::Landmarks>("vision/landmarks");
  landmarks.publish(sites(0.9f, b.h.now()));
  ASSERT_TRUE(b.guided()) << b.states.last().reason();
  // The vision goes on publishing, the sites lost (confidence 0): guided until the timeout.
  for (int i = 0; i < 400; ++i) {
    if (i % 33 == 0) landmarks.publish(sites(0.0f, b.h.now()));
    b.tick();
  }
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE) << b.states.last().reason();
  for (int i = 0; i < 150; ++i) b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_EQ(b.states.last().reason(),
            "site landmark 2 not seen for 0.5 s (the path is anchored on it)");
  // Seen again: still fully manual until the surgeon collaborates again.
  landmarks.publish(sites(0.9f, b.h.now()));
  for (int i = 0; i < 10; ++i) b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  b.press(false, false);
  b.tick();
  b.press(false, true);
  b.tick();
  b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE) << b.states.last().reason();
  // No vision at all any more (the vision machine is gone): the same.
  for (int i = 0; i < 600; ++i) b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
}

TEST(ArbiterComponent, AutomatedMotionStopsWithinHalfASecondOfVisionFallingSilent) {
  // Once, with vision dead an automated surgeme drove the tools on for the 3 s of a site's
  // timeout. A site hidden still comes in every landmarks message; a dead vision sends none.
  Bench b;  // site_timeout 3 s, landmarks_timeout 0.5 s: the defaults
  auto landmarks = b.h.publisher<msg::Landmarks>("vision/landmarks");
  landmarks.publish(sites(0.9f, b.h.now()));
  ASSERT_TRUE(b.guided()) << b.states.last().reason();
  for (int i = 0; i < 5; ++i) {
    b.r.arms()[0].tip().position().x(0.06);
    b.r.arms()[1].tip().position().x(0.06);
    landmarks.publish(sites(0.9f, b.h.now()));
    b.tick();
  }
  ASSERT_EQ(b.states.last().mode(), msg::MODE_AUTOMATED) << b.states.last().reason();
  // Vision goes silent: automated for at most half a second more, then fully manual.
  int automated_ms = 0;
  for (int i = 0; i < 3000 && b.states.last().mode() == msg::MODE_AUTOMATED; ++i, ++automated_ms)
    b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_LE(automated_ms, 502);
  EXPECT_GE(automated_ms, 450) << "a few frames missing is no dead vision";
  EXPECT_EQ(b.states.last().reason(),
            "no landmarks for 0.5 s (vision gone?): no automated motion without them");
  EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_INCREMENT) << "the surgeon's again";
}

TEST(ArbiterComponent, LandmarksThatArriveLateAreStaleAndRefused) {
  // The vision host's clock 20 minutes ahead of the console's: only delays matter, not stamps.
  Bench b(
      "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], "
      "site_timeout: 0.5}");
  auto landmarks = b.h.publisher<msg::Landmarks>("vision/landmarks");
  const auto ahead = 1200s;
  landmarks.publish(sites(0.9f, b.h.now() + ahead));
  ASSERT_TRUE(b.guided()) << b.states.last().reason();
  for (int i = 0; i < 400; ++i) {
    if (i % 33 == 0) landmarks.publish(sites(0.9f, b.h.now() + ahead - (i == 99 ? 50ms : 0ms)));
    b.tick();
  }
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE)
      << "fresh, one 50 ms late: " << b.states.last().reason();
  // A backlog: samples captured a second before they arrive, as a stalled link delivers them.
  for (int i = 0; i < 700; ++i) {
    if (i % 33 == 0) landmarks.publish(sites(0.9f, b.h.now() + ahead - 1s));
    b.tick();
  }
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL) << "stale landmarks are not sites seen";
  EXPECT_EQ(b.states.last().reason(),
            "no landmarks for 0.5 s (vision gone?): no automated motion without them")
      << "stale landmarks are not landmarks heard either";
  b.h.process().stop();
  EXPECT_THAT(b.h.process().summary(),
              ::testing::HasSubstr("landmarks refused (stale: arrived late) 22"));
}

TEST(ArbiterComponent, LandmarksInTheCamerasFrameAreRefused) {
  Bench b(
      "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], "
      "site_timeout: 0.5}");
  auto landmarks = b.h.publisher<msg::Landmarks>("vision/landmarks");
  msg::Landmarks l = sites(0.9f, b.h.now());
  l.header().frame_id("left_camera");
  landmarks.publish(l);
  ASSERT_TRUE(b.guided()) << b.states.last().reason();
  // Not taken as sites: no site to lose, guided on.
  for (int i = 0; i < 700; ++i) b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE) << b.states.last().reason();
  b.h.process().stop();
  EXPECT_THAT(b.h.process().summary(),
              ::testing::HasSubstr("landmarks refused (not in the task frame) 1"));
}

TEST(ArbiterComponent, StaleOrNanRobotStateHoldsTheRobotFullyManual) {
  Bench b;
  ASSERT_TRUE(b.guided());
  for (int i = 0; i < 30; ++i) b.tick(false);  // 20 ms without a robot state
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_THAT(b.states.last().reason(), ::testing::HasSubstr("robot state"));
  EXPECT_FALSE(b.commands.last().arms()[0].active());
  EXPECT_FALSE(b.commands.last().arms()[1].active());
  // NaN: at once.
  Bench n;
  ASSERT_TRUE(n.guided());
  n.robot.nan_next("arms[1].tip.position.y");
  n.tick();
  EXPECT_EQ(n.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_FALSE(n.commands.last().arms()[0].active());
}

TEST(ArbiterComponent, AMasterThatSaysWhatIsWrongWithItHoldsTheRobotAndTheSurgeonIsToldWhich) {
  Bench b;
  ASSERT_TRUE(b.guided());
  b.m.valid(false);
  b.m.masters()[1].valid(false);
  b.m.masters()[1].fault(msg::MASTER_NOT_CALIBRATED);
  b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  EXPECT_EQ(b.states.last().reason(),
            "right master: not calibrated (put its stylus in the inkwell): robot held");
  EXPECT_FALSE(b.commands.last().arms()[0].active());
  // A master state that says nothing of why: the general reason.
  b.m.masters()[1].fault(msg::MASTER_OK);
  b.tick();
  EXPECT_EQ(b.states.last().reason(), "master state stale or invalid: robot held");
}

TEST(ArbiterComponent, AFrameThatIsNotARotationIsAClearStartError) {
  try {
    hubot::testing::Harness h("arbiter", "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,0.5]}", "arbiter");
    h.advance(1ms);
    FAIL() << "no error";
  } catch (const StartError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr(
                    "component 'arbiter' failed to start: left_itp_to_robot is not a rotation"));
  }
}

}  // namespace

namespace {

TEST(ArbiterComponent, RecordsAndReplaysOnRequestInFullyManual) {
  Bench b;
  auto requests = b.h.publisher<msg::ArbiterRequest>("arbiter/request");
  auto ask = [&](msg::ArbiterAction a) {
    msg::ArbiterRequest r;
    r.action(a);
    requests.publish(r);
  };
  b.tick();
  ask(msg::ARBITER_RECORD_START);
  for (int i = 0; i < 50; ++i) {
    b.m.masters()[0].stylus().position().x(0.0002 * i);
    b.r.arms()[0].tip().position().y(0.3 * 0.0002 * i);  // the robot follows
    b.tick();
  }
  ask(msg::ARBITER_RECORD_STOP);
  b.tick();
  ask(msg::ARBITER_REPLAY);
  b.tick();
  b.tick();
  EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_ABSOLUTE) << "replaying";
  EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
  ask(msg::ARBITER_REPLAY_STOP);
  b.tick();
  EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_INCREMENT);
}

}  // namespace

namespace {

TEST(ArbiterComponent, ASecondWriterOfTheRobotsCommandsIsAnAlarmThatHoldsFullyManual) {
  Bench b;
  ASSERT_TRUE(b.guided());
  {
    auto intruder =
        b.h.foreign_publisher<msg::RobotCommand>("robot/servo_cp", "hubot topic pub (pid 1)");
    b.tick();
    EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
    EXPECT_EQ(
        b.states.last().reason(),
        "second writer of robot/servo_cp: 'hubot topic pub (pid 1)' (its commands are refused)");
    // The surgeon keeps the robot (teleoperation goes on) but cannot hand it to Hubot.
    EXPECT_EQ(b.commands.last().kind(), msg::COMMAND_INCREMENT);
    b.press(false, false);
    b.tick();
    b.press(false, true);
    b.tick();
    EXPECT_EQ(b.states.last().mode(), msg::MODE_FULLY_MANUAL);
    EXPECT_THAT(b.states.last().reason(), ::testing::HasSubstr("second writer"));
  }
  // The other writer gone: collaboration when the surgeon asks again.
  b.tick();
  b.press(false, false);
  b.tick();
  b.press(false, true);
  b.tick();
  EXPECT_EQ(b.states.last().mode(), msg::MODE_HAPTIC_GUIDANCE) << b.states.last().reason();
  EXPECT_TRUE(b.h.failures().empty());
}

}  // namespace
