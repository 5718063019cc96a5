// The arbiter's cycle with an ideal robot (it is where it is commanded): manual teleoperation,
// entering AUTOMATED from off the path without a jump, the end of the automated segment,
// takeover within one cycle, stale input, stepping back.
#include "hubot/execution/arbiter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "arbiter_rig.hpp"
#include "hubot/execution/arrival.hpp"

namespace {

using namespace hubot::execution;
using namespace hubot::execution::testing;

TEST(Arbiter, ManualModesSendTheSurgeonsMotion) {
  Rig r;
  r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  // 1 mm per cycle to the user's right (ITP +Y; task frame = ITP here), scale 0.3.
  r.move_masters(Eigen::Vector3d(0.001, 0, 0), 10);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kIncrement);
  EXPECT_NEAR(r.robot[0].position.y(), 0.003, 1e-12);
  EXPECT_NEAR(r.robot[1].position.y(), 0.053, 1e-12);
}

TEST(Arbiter, EntersAutomatedFromOffThePathWithoutAJumpAndEndsTheSegment) {
  ArbiterOptions o = roomy();
  o.safety_m = 0.01;
  Rig r(o);
  r.cycle(false, true);  // collaborate: a manual surgeme, guidance
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
  // The surgeon brings the tools along the first surgeme, 2 cm off to the side (ITP −Z: up).
  r.move_masters(Eigen::Vector3d(0, 0.002, 0), 33);  // 0.3 · 66 mm ≈ 2 cm
  for (int i = 0; i < 170 && r.arbiter.mode() != Mode::kAutomated; ++i)
    r.move_masters(Eigen::Vector3d(0, 0, -0.001), 1);  // toward ITP +X, 0.3 mm a cycle
  ASSERT_EQ(r.arbiter.mode(), Mode::kAutomated) << r.arbiter.reason();
  EXPECT_EQ(r.arbiter.reason(), "automated surgeme");
  // The first target is where the robot is; then at most the approach speed per cycle.
  std::array<ArmPose, 2> before = r.robot;
  const Eigen::Vector3d first_target = r.last.targets[0]->position;
  EXPECT_LT((first_target - before[0].position).norm(), 0.02 * 0.001 + 1e-12);
  double worst = 0;
  int cycles = 0;
  while (r.arbiter.mode() == Mode::kAutomated && cycles < 20000) {
    before = r.robot;
    r.cycle();
    ++cycles;
    if (r.last.kind == ArbiterCommand::Kind::kAbsolute)
      for (std::size_t a = 0; a < 2; ++a)
        worst = std::max(worst, (r.last.targets[a]->position - before[a].position).norm());
  }
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
  EXPECT_EQ(r.arbiter.reason(), "end of the automated segment");
  // The path runs at 1 mm per 20 ms (50 mm/s), and the offset from it fades at the approach
  // speed (20 mm/s) meanwhile: no step above the two together.
  EXPECT_LE(worst, (0.05 + 0.02) * 0.001 + 1e-9);
  EXPECT_NEAR(r.robot[0].position.x(), 0.149, 1e-9);
  EXPECT_NEAR(r.robot[0].position.z(), -0.1, 1e-9) << "it came onto the path";
  EXPECT_GE(r.arbiter.index(0), 149u);
  // Back in guidance the surgeon's motion counts again, from where the master is now.
  r.move_masters(Eigen::Vector3d(0, 0, -0.001), 3);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kIncrement);
  EXPECT_NEAR(r.robot[0].position.x(), 0.149 + 0.0009, 1e-9);
}

TEST(Arbiter, TakeoverFromEachModeWithinOneCycle) {
  Rig r;
  r.cycle(false, true);
  ASSERT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
  r.cycle(true);
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kIncrement);
  // Into AUTOMATED: the robot on the automated surgeme.
  Rig a;
  for (auto& p : a.robot) p.position.x() = 0.06;
  a.cycle(false, true);
  a.cycle();  // the window walks on to point 60 in two steps
  a.cycle();
  ASSERT_EQ(a.arbiter.mode(), Mode::kAutomated) << a.arbiter.reason();
  for (int i = 0; i < 100; ++i) a.cycle();
  a.cycle(true);
  EXPECT_EQ(a.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(a.last.kind, ArbiterCommand::Kind::kIncrement)
      << "the same cycle already sends the surgeon's motion";
  EXPECT_EQ(a.arbiter.reason(), "takeover pedal");
}

// `hubot param set arbiter window`: the search reaches further from the next cycle on.
TEST(Arbiter, AWiderSearchWindowReachesFurtherFromTheNextCycle) {
  Rig narrow, wide;
  for (Rig* r : {&narrow, &wide})
    for (auto& p : r->robot) p.position.x() = 0.06;
  wide.arbiter.set_search_window(100);
  narrow.cycle(false, true);
  wide.cycle(false, true);
  EXPECT_EQ(narrow.arbiter.index(0), 40u)
      << "30 points ahead, then through the next 1 cm (still_m) to the point after";
  EXPECT_EQ(wide.arbiter.index(0), 60u) << "the robot's point, in one step";
}

TEST(Arbiter, StaleInputHoldsTheRobotFullyManual) {
  Rig r;
  for (auto& p : r.robot) p.position.x() = 0.06;
  r.cycle(false, true);
  r.cycle();
  r.cycle();
  ASSERT_EQ(r.arbiter.mode(), Mode::kAutomated);
  r.robot_fresh = false;
  for (int i = 0; i < 25; ++i) r.cycle();  // 20 ms stale limit
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kHold);
  EXPECT_NE(r.arbiter.reason().find("robot state"), std::string::npos);
  // Masters stale: the same.
  Rig m;
  m.cycle(false, true);
  m.masters_fresh = false;
  for (int i = 0; i < 25; ++i) m.cycle();
  EXPECT_EQ(m.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(m.last.kind, ArbiterCommand::Kind::kHold);
  // A NaN robot state is invalid at once.
  Rig n;
  n.cycle(false, true);
  n.robot[0].position.x() = std::nan("");
  n.cycle();
  EXPECT_EQ(n.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(n.last.kind, ArbiterCommand::Kind::kHold);
}

// One rule of a finite pose for the arbiter and the Raven link (hubot/core/pose.hpp): a quaternion
// near zero is no orientation. Before, the arbiter took a robot state or a stylus with one.
TEST(Arbiter, AZeroQuaternionFromTheRobotOrAMasterIsInvalid) {
  Rig r;
  r.cycle(false, true);
  ASSERT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
  r.robot[0].orientation.coeffs().setZero();
  r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kHold);
  Rig m;
  m.cycle(false, true);
  m.masters[1].orientation.coeffs().setZero();
  m.cycle();
  EXPECT_EQ(m.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(m.last.kind, ArbiterCommand::Kind::kHold);
}

TEST(Arbiter, AutomatedNeverStartsWithAToolNearASite) {
  ArbiterOptions o = roomy();
  o.safety_m = 0.01;
  Rig r(o);
  r.arbiter.set_sites({{Eigen::Vector3d(0.06, 0.0, -0.1)}});
  for (auto& p : r.robot) p.position.x() = 0.055;  // the left tool 5 mm from the site
  r.cycle(false, true);
  for (int i = 0; i < 5; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
}

TEST(Arbiter, ATakeoverMidSegmentKeepsTheTaskWhereTheRobotTookIt) {
  Rig r;
  for (auto& p : r.robot) p.position.x() = 0.05;  // at the automated surgeme's start
  r.cycle(false, true);
  for (int i = 0; i < 3 && r.arbiter.mode() != Mode::kAutomated; ++i)
    r.cycle();  // the search reaches it
  ASSERT_EQ(r.arbiter.mode(), Mode::kAutomated);
  for (int i = 0; i < 1000; ++i) r.cycle();  // 1 s along the segment: 50 points
  const std::size_t driven = r.arbiter.index(0);
  ASSERT_GT(driven, 90u);
  r.cycle(true);
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_GE(r.arbiter.index(0), driven)
      << "the task is where the robot took the tool, not where automation began";
  EXPECT_GE(r.arbiter.index(1), driven);
}

TEST(Arbiter, WithNoCameraTheSitesThePathIsAnchoredOnKeepTheToolsClear) {
  // A fixed board: no site seen by vision, the path's own sites (from the model or the learner).
  ArbiterOptions o = roomy();
  o.safety_m = 0.01;
  Rig r(o);
  r.arbiter.set_path_sites({Eigen::Vector3d(0.06, 0.0, -0.1), Eigen::Vector3d(0.5, 0.5, -0.5)});
  for (auto& p : r.robot) p.position.x() = 0.055;  // the left tool 5 mm from site 2
  r.cycle(false, true);
  for (int i = 0; i < 5; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance)
      << "the tool-site check is active without a camera";
  // Where vision sees the site, its place wins: seen 10 cm away, nothing is near.
  r.arbiter.set_sites({{Eigen::Vector3d(0.16, 0.0, -0.1)}, {}});
  for (int i = 0; i < 5; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kAutomated);
}

TEST(Arbiter, StepBackReturnsToThePreviousPhase) {
  Rig r;
  for (auto& p : r.robot) p.position.x() = 0.16;  // in the last (manual) surgeme
  // A site next to the tool keeps the search from starting the automated surgeme it walks
  // through on its way there.
  r.arbiter.set_sites({{r.robot[0].position}});
  r.cycle(false, true);
  for (int i = 0; i < 10; ++i) r.cycle();
  r.arbiter.set_sites({});
  ASSERT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
  ASSERT_GE(r.arbiter.index(0), 150u);
  // Back: the start of the previous surgeme, automated: the robot is driven back onto it.
  r.cycle(false, false, true);
  EXPECT_EQ(r.arbiter.index(0), 50u);
  EXPECT_EQ(r.arbiter.mode(), Mode::kAutomated);
  EXPECT_EQ(r.arbiter.reason(), "automated surgeme");
  for (int i = 0; i < 20000 && r.arbiter.mode() == Mode::kAutomated; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance);
}

}  // namespace

namespace {

TEST(Arbiter, RecordsTheSurgeonsMotionInSituAndReplaysIt) {
  Rig r;
  r.cycle();
  std::string_view why;
  ASSERT_TRUE(r.arbiter.request(Request::kRecordStart, r.t, why)) << why;
  const ArmPose start = r.robot[0];
  r.move_masters(Eigen::Vector3d(0.0005, 0, 0),
                 400);  // a 6 cm pass along robot Y (0.15 mm a cycle)
  r.cycle();            // the robot state after the last step is recorded too
  ASSERT_TRUE(r.arbiter.request(Request::kRecordStop, r.t, why));
  const ArmPose end = r.robot[0];
  EXPECT_GT(r.arbiter.recorded(), 390u);
  // The surgeon moves away; then asks for the replay.
  r.move_masters(Eigen::Vector3d(0, 0, -0.001), 100);  // 3 cm along ITP X
  r.cycle();  // the arbiter has seen where the robot is now
  ASSERT_TRUE(r.arbiter.request(Request::kReplay, r.t, why)) << why;
  double worst = 0;
  int cycles = 0;
  while (r.arbiter.replaying() && cycles++ < 20000) {
    const ArmPose before = r.robot[0];
    r.cycle();
    ASSERT_EQ(r.last.kind, ArbiterCommand::Kind::kAbsolute);
    worst = std::max(worst, (r.robot[0].position - before.position).norm());
    EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  }
  EXPECT_FALSE(r.arbiter.replaying());
  EXPECT_LT((r.robot[0].position - end.position).norm(), 1e-9)
      << "it ends where the recording ended";
  // No jump: the approach at 20 mm/s, the pass at the surgeon's 0.15 mm per cycle.
  EXPECT_LE(worst, 0.15e-3 + 1e-9);
  EXPECT_GT((end.position - start.position).norm(), 0.05);
  // Afterwards the surgeon's motion counts again.
  r.move_masters(Eigen::Vector3d(0.001, 0, 0), 2);
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kIncrement);
}

TEST(Arbiter, TakeoverStopsAReplayAndRequestsNeedFullyManual) {
  Rig r;
  r.cycle();
  std::string_view why;
  EXPECT_FALSE(r.arbiter.request(Request::kReplay, r.t, why));
  EXPECT_EQ(why, "nothing recorded");
  r.arbiter.request(Request::kRecordStart, r.t, why);
  r.move_masters(Eigen::Vector3d(0.001, 0, 0), 50);
  r.arbiter.request(Request::kRecordStop, r.t, why);
  r.move_masters(Eigen::Vector3d(-0.001, 0, 0), 50);
  ASSERT_TRUE(r.arbiter.request(Request::kReplay, r.t, why));
  for (int i = 0; i < 10; ++i) r.cycle();
  ASSERT_TRUE(r.arbiter.replaying());
  r.cycle(true);  // takeover
  EXPECT_FALSE(r.arbiter.replaying());
  EXPECT_EQ(r.last.kind, ArbiterCommand::Kind::kIncrement)
      << "the surgeon's motion from this very cycle";
  // In collaboration, refused.
  r.cycle(false, true);
  ASSERT_NE(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_FALSE(r.arbiter.request(Request::kRecordStart, r.t, why));
  EXPECT_EQ(why, "recording and replay are for FULLY_MANUAL");
}

}  // namespace

namespace {

/// Three surgemes inside the Raven's workspace: the same line at half a millimetre a point.
std::array<ArmPath, 2> short_path() {
  auto path = three_surgemes();
  for (auto& arm : path)
    for (auto& p : arm) p.position.x() *= 0.5;
  return path;
}

TEST(Arbiter, AFiniteButImplausibleRobotStateIsRefusedAndGoesStale) {
  // A robot state of 1e300 m with valid: true once made the path index jump 118 → 219 and skip
  // a manual surgeme into AUTOMATED. Now it is refused: the index does not move, and with no
  // state taken for the stale limit the arbiter is fully manual with the robot held.
  Arbiter a;
  a.set_path(short_path());
  std::array<ArmPose, 2> robot;
  for (std::size_t k = 0; k < 2; ++k) {
    robot[k].position = a.path(static_cast<int>(k))[10].position;
    robot[k].grasp = 0.3;
  }
  std::array<MasterReading, 2> masters;
  double t = 0;
  auto cycle = [&](const std::array<ArmPose, 2>& r, bool collaborate = false) {
    const bool taken = a.robot(r, true, t);
    a.masters(masters, true, t);
    a.pedals(false, collaborate, false);
    a.cycle(t);
    t += 0.001;
    return taken;
  };
  EXPECT_TRUE(cycle(robot));
  EXPECT_TRUE(cycle(robot, true));
  ASSERT_EQ(a.mode(), Mode::kHapticGuidance);
  const std::size_t before = a.index(0);
  auto far = robot;
  far[0].position.x() = 1e300;
  EXPECT_FALSE(cycle(far));
  EXPECT_EQ(a.index(0), before);
  EXPECT_EQ(a.mode(), Mode::kHapticGuidance) << "one refused sample is not yet a fault";
  auto jaw = robot;
  jaw[1].grasp = 2147483.0;
  ArbiterCommand last;
  for (int i = 0; i < 25; ++i) {
    EXPECT_FALSE(a.robot(i % 2 ? far : jaw, true, t));
    a.masters(masters, true, t);
    last = a.cycle(t);
    t += 0.001;
  }
  EXPECT_EQ(a.mode(), Mode::kFullyManual);
  EXPECT_NE(a.reason().find("robot held"), std::string::npos) << a.reason();
  EXPECT_EQ(last.kind, ArbiterCommand::Kind::kHold);
  EXPECT_EQ(a.index(0), before);
  EXPECT_EQ(a.refusals().robot, 26u);
  // A stylus 1e6 m from its device is refused the same way.
  auto wild = masters;
  wild[0].position.z() = 1e6;
  EXPECT_FALSE(a.masters(wild, true, t));
  EXPECT_EQ(a.refusals().masters, 1u);
  EXPECT_FALSE(a.plausible_site(Eigen::Vector3d(1e6, 0, 0)));
  EXPECT_TRUE(a.plausible_site(robot[0].position));
}

TEST(Arbiter, APathThatLeavesTheEnvelopeJumpsOrGoesBackInTimeIsRefused) {
  Arbiter a;
  auto expect_refused = [&](const std::string& why, auto edit) {
    auto p = short_path();
    edit(p);
    try {
      a.set_path(p);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  expect_refused("left arm, point 7 is outside the rig's envelope",
                 [](auto& p) { p[0][7].position.y() = 1e300; });
  expect_refused("right arm, point 3 is outside the rig's envelope",
                 [](auto& p) { p[1][3].grasp = 9; });
  expect_refused("left arm, point 20 goes back in time", [](auto& p) { p[0][20].t = -1; });
  expect_refused("left arm, point 30 is 50.0",
                 [](auto& p) {  // a 5 cm step, all of it inside the workspace
                   for (std::size_t i = 30; i < p[0].size(); ++i) p[0][i].position.y() += 0.05;
                 });
  expect_refused("has no unit orientation", [](auto& p) { p[0][5].orientation.coeffs() *= 5; });
  EXPECT_FALSE(a.has_path()) << "a refused path is not loaded";
  a.set_path(short_path());
  EXPECT_TRUE(a.has_path());
}

}  // namespace

TEST(Arbiter, PedalsNotHeardForTheirTimeoutMakeItFullyManualUntilHeardAndPressedAgain) {
  ArbiterOptions o = roomy();
  o.pedals_timeout_s = 0.2;
  Rig r(o);
  r.cycle();
  r.cycle(false, true);
  ASSERT_EQ(r.arbiter.mode(), Mode::kHapticGuidance) << r.arbiter.reason();
  r.pedals_heard = false;  // the device unplugged, the pedals process gone
  for (int i = 0; i < 190; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance) << "within the timeout";
  for (int i = 0; i < 20; ++i) r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual);
  EXPECT_EQ(r.arbiter.reason(), "the pedals not heard for 0.2 s (their device unplugged?)");
  r.pedals_heard = true;
  r.cycle();
  EXPECT_EQ(r.arbiter.mode(), Mode::kFullyManual) << "heard again: still the surgeon's choice";
  r.cycle(false, true);
  EXPECT_EQ(r.arbiter.mode(), Mode::kHapticGuidance) << r.arbiter.reason();
}

// Landmarks from the vision host: fresh by their delay against the fastest seen, whatever the
// offset between the two machines' clocks.
TEST(ArrivalCheck, ALateSampleIsRefusedWhateverTheClockOffset) {
  for (double offset : {0.0, -3600.0, 12.5}) {  // the vision host's clock behind, ahead
    hubot::execution::ArrivalCheck check(0.5);
    double t = 100.0;
    for (int i = 0; i < 30; ++i, t += 1.0 / 30)
      EXPECT_TRUE(check.fresh(t + offset - 0.002, t)) << offset;  // 2 ms link
    EXPECT_TRUE(check.fresh(t + offset - 0.052, t)) << "50 ms more: still fresh";
    EXPECT_NEAR(check.lateness_s(), 0.050, 1e-4) << "less the floor's creep (1 ms per s)";
    EXPECT_FALSE(check.fresh(t + offset - 1.002, t)) << "a second late: a backlog, not fresh";
    EXPECT_TRUE(check.fresh(t + 0.1 + offset - 0.002, t + 0.1)) << "the link caught up";
  }
}

TEST(ArrivalCheck, ClocksDriftingApartNeverMakeEverySampleLate) {
  hubot::execution::ArrivalCheck check(0.5);
  // The vision clock loses 100 ppm against this one: over 4 h the delay grows by 1.44 s.
  for (double t = 0; t < 4 * 3600; t += 0.5)
    ASSERT_TRUE(check.fresh(t * (1 - 100e-6) - 0.002, t)) << t;
  // Gaining 100 ppm: the delay falls, the floor follows at once.
  hubot::execution::ArrivalCheck gaining(0.5);
  for (double t = 0; t < 4 * 3600; t += 0.5)
    ASSERT_TRUE(gaining.fresh(t * (1 + 100e-6) - 0.002, t)) << t;
}

TEST(ArrivalCheck, NotFiniteIsNeverFresh) {
  hubot::execution::ArrivalCheck check(0.5);
  EXPECT_FALSE(check.fresh(std::nan(""), 1.0));
  EXPECT_FALSE(check.fresh(1.0, INFINITY));
  hubot::execution::ArrivalCheck off(0);
  EXPECT_TRUE(off.fresh(0.0, 100.0)) << "0: every sample taken";
}
