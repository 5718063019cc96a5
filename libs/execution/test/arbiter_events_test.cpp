// The arbiter's rare events allocate, free and lock nothing on its cycle: the real-time guard
// (hubot/core/testing/allocations.hpp) counts inside the arbiter's real-time sections while a
// script drives it through every event kind — each mode change, a takeover, a step back, an
// in-situ recording and its replay, a new path and its CHMM states swapped in, and each
// alarm (robot stale, masters stale, a master's fault, a second writer, the pedals, the
// landmarks and a site lost). Deterministic: each event runs once, and is caught the first
// time if it allocates. Before, a mode change built its reason as a new string, and a record
// start reserved 300 s of samples there.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "arbiter_rig.hpp"
#include "hubot/core/testing/allocations.hpp"
#include "hubot/execution/arbiter.hpp"

namespace {

using namespace hubot::execution;
using namespace hubot::execution::testing;
using hubot::testing::RealtimeGuard;

struct Script {
  Rig r;
  std::array<int, 3> cycles_in{};  // per mode
  explicit Script(const ArbiterOptions& o) : r(o) {}
  void run(int n, bool takeover = false, bool collaborate = false, bool step_back = false) {
    for (int i = 0; i < n; ++i) {
      r.cycle(takeover && i == 0, collaborate && i == 0, step_back && i == 0);
      ++cycles_in[static_cast<std::size_t>(r.arbiter.mode())];
    }
  }
  Mode mode() const { return r.arbiter.mode(); }
  const std::string& reason() const { return r.arbiter.reason(); }
};

ArbiterOptions timeouts() {
  ArbiterOptions o = roomy();
  o.pedals_timeout_s = 0.2;
  o.landmarks_timeout_s = 0.3;
  o.site_timeout_s = 0.5;
  return o;
}

TEST(ArbiterEvents, NoEventAllocatesFreesOrLocksOnTheCycle) {
  Script s(timeouts());
  for (auto& p : s.r.robot) p.position.x() = 0.06;  // on the automated surgeme
  // What the slow side makes before it hands over: a new path (1 mm aside), its states.
  std::array<ArmPath, 2> next = three_surgemes();
  for (auto& arm : next)
    for (auto& p : arm) p.position.z() += 0.001;
  ProgressModel states;
  s.run(100);
  std::string_view why;

  RealtimeGuard guard;
  // Collaborate: automated (the robot is on the automated surgeme); takeover; again.
  s.run(3, false, true);
  ASSERT_EQ(s.mode(), Mode::kAutomated) << s.reason();
  s.run(100);
  s.run(1, true);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_EQ(s.reason(), "takeover pedal");
  s.run(3, false, true);
  ASSERT_EQ(s.mode(), Mode::kAutomated) << s.reason();
  // The end of the segment: guidance.
  for (int i = 0; i < 20000 && s.mode() == Mode::kAutomated; ++i) s.run(1);
  ASSERT_EQ(s.mode(), Mode::kHapticGuidance) << s.reason();
  ASSERT_EQ(s.reason(), "end of the automated segment");
  // The surgeon walks into the last surgeme, then steps back: automated again.
  for (auto& p : s.r.robot) p.position.x() = 0.16;
  s.run(20);
  s.run(1, false, false, true);
  ASSERT_EQ(s.mode(), Mode::kAutomated) << s.reason();
  ASSERT_EQ(s.reason(), "automated surgeme");
  s.run(50);
  s.run(1, true);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);

  // Record in situ, then replay.
  ASSERT_TRUE(s.r.arbiter.request(Request::kRecordStart, s.r.t, why)) << why;
  s.r.move_masters(Eigen::Vector3d(0.0002, 0, 0), 500);
  ASSERT_TRUE(s.r.arbiter.request(Request::kRecordStop, s.r.t, why)) << why;
  ASSERT_GT(s.r.arbiter.recorded(), 400u);
  ASSERT_TRUE(s.r.arbiter.request(Request::kReplay, s.r.t, why)) << why;
  for (int i = 0; i < 20000 && s.r.arbiter.replaying(); ++i) s.run(1);
  ASSERT_FALSE(s.r.arbiter.replaying());
  s.run(1, false, true);
  ASSERT_FALSE(s.r.arbiter.request(Request::kReplay, s.r.t, why)) << "refused outside FULLY_MANUAL";
  ASSERT_EQ(why, "recording and replay are for FULLY_MANUAL");
  s.run(1, true);

  // A new path and its (here: no) CHMM states swapped in, the old ones handed back.
  s.r.arbiter.adopt_path(next);
  s.r.arbiter.adopt_progress_model(states);
  ASSERT_DOUBLE_EQ(s.r.arbiter.path(0)[0].position.z(), -0.099);
  s.run(10);

  // The alarms, each from guidance.
  const auto guided = [&] {
    s.run(5);
    s.run(1, false, true);
    ASSERT_NE(s.mode(), Mode::kFullyManual) << s.reason();
  };
  guided();
  s.r.robot_fresh = false;
  s.run(30);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("robot state"), std::string::npos) << s.reason();
  s.r.robot_fresh = true;
  guided();
  s.r.masters_fresh = false;
  s.run(30);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("master state"), std::string::npos) << s.reason();
  s.r.masters_fresh = true;
  guided();
  s.r.masters_fresh = false;  // a master that says what is wrong with it
  for (int i = 0; i < 5; ++i) {
    s.r.arbiter.masters(s.r.masters, false, s.r.t, "left master: not calibrated: robot held");
    s.run(1);
  }
  ASSERT_EQ(s.reason(), "left master: not calibrated: robot held");
  s.r.masters_fresh = true;
  guided();
  s.r.arbiter.alarm(
      "second writer of robot/servo_cp: 'rogue' (its commands are refused)");  // the strand's, not
                                                                               // the cycle's
  s.run(5);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("second writer"), std::string::npos) << s.reason();
  s.r.arbiter.alarm({});
  guided();
  s.r.pedals_heard = false;
  s.run(250);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("pedals not heard"), std::string::npos) << s.reason();
  s.r.pedals_heard = true;
  // Landmarks heard, both sites seen far from the tools; then vision goes quiet.
  Arbiter::Sites sites;
  sites.place = {Eigen::Vector3d(0.5, 0.5, -0.5), Eigen::Vector3d(-0.5, 0.5, -0.5)};
  sites.seen_s = {s.r.t, s.r.t};
  sites.heard_s = s.r.t;
  s.r.arbiter.set_sites(sites);
  guided();
  s.run(400);
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("landmarks"), std::string::npos) << s.reason();
  // Landmarks heard again, but site 3 not seen for its timeout.
  const auto hear = [&](bool see_both) {
    sites.heard_s = s.r.t;
    sites.seen_s[0] = s.r.t;
    if (see_both) sites.seen_s[1] = s.r.t;
    s.r.arbiter.set_sites(sites);
  };
  hear(true);
  guided();
  for (int i = 0; i < 60 && s.mode() != Mode::kFullyManual; ++i) {
    hear(false);
    s.run(10);
  }
  ASSERT_EQ(s.mode(), Mode::kFullyManual);
  ASSERT_NE(s.reason().find("site"), std::string::npos) << s.reason();

  EXPECT_GT(s.cycles_in[static_cast<std::size_t>(Mode::kHapticGuidance)], 0);
  EXPECT_GT(s.cycles_in[static_cast<std::size_t>(Mode::kAutomated)], 0);
  EXPECT_EQ(guard.allocations(), 0) << guard.report();
  EXPECT_EQ(guard.frees(), 0) << guard.report();
  EXPECT_EQ(guard.locks(), 0) << guard.report();
}

}  // namespace
