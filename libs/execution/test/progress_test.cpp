// Task progress: the windowed search per arm, the window through the path's pauses, an arm at
// rest carried along by the other; then its properties on scripted and randomised behaviour of
// the surgeon (one tool at a time, an arm parked, tools in reverse order, pauses longer than the
// window), run on this tracker and on the one-index tracker it replaced (which fails them).
#include "hubot/execution/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "peg_like_task.hpp"
#include "progress_properties.hpp"

namespace {

using namespace hubot::execution;
using hubot::execution::testing::peg_like_task;
using namespace hubot::execution::testing;

/// Points along x every millimetre, jaw at 0.
ArmPath line(int n) {
  ArmPath p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    p[static_cast<std::size_t>(i)].position = Eigen::Vector3d(0.001 * i, 0, 0);
  return p;
}

/// The search from `from` with w = 30 and pauses of 2.5 mm (off the 1 mm grid).
std::size_t nearest(const ArmPath& p, std::size_t from, const Eigen::Vector3d& tool) {
  ProgressOptions o;
  o.still_m = 0.0025;
  return windowed_nearest(p, from, window_end(p, from, o), tool, 0, o.grasp_weight);
}

TEST(WindowedSearch, FindsTheNearestPointInTheWindow) {
  const ArmPath path = line(100);
  EXPECT_EQ(nearest(path, 0, Eigen::Vector3d(0.0121, 0.002, 0)), 12u);
  EXPECT_EQ(nearest(path, 12, Eigen::Vector3d(0.0207, 0, 0)), 21u);
}

TEST(WindowedSearch, NeverLooksBeyondTheWindowOfAMovingPath) {
  const ArmPath path = line(100);
  // The tool is at point 80; a path that moves 1 mm a point is searched 30 points ahead, and
  // on through the next 2.5 mm (still_m: a pause would be passed whole) and the point after.
  EXPECT_EQ(nearest(path, 0, Eigen::Vector3d(0.080, 0, 0)), 33u);
  EXPECT_EQ(nearest(path, 33, Eigen::Vector3d(0.080, 0, 0)), 66u);
  EXPECT_EQ(nearest(path, 66, Eigen::Vector3d(0.080, 0, 0)), 80u);
  EXPECT_EQ(nearest(path, 80, Eigen::Vector3d(0.5, 0, 0)), 99u) << "and stops at the end";
  EXPECT_EQ(nearest(path, 99, Eigen::Vector3d(0.5, 0, 0)), 99u);
  EXPECT_EQ(nearest(path, 20, Eigen::Vector3d(std::nan(""), 0, 0)), 20u)
      << "a NaN tool moves nothing";
}

TEST(WindowedSearch, WeighsTheGraspTwice) {
  // Point 1 is 3 mm away with the right jaw, point 2 1 mm away with the jaw 2 mrad off:
  // weighted √(1² + (2·2)²) ≈ 4.1 mm > 3 mm, point 1; unweighted √5 ≈ 2.2 mm, point 2.
  ArmPath path(3);
  path[0].position = Eigen::Vector3d(-1, 0, 0);
  path[1].position = Eigen::Vector3d(0.003, 0, 0);
  path[1].grasp = 0.5;
  path[2].position = Eigen::Vector3d(0.001, 0, 0);
  path[2].grasp = 0.502;
  EXPECT_EQ(windowed_nearest(path, 0, 2, Eigen::Vector3d::Zero(), 0.5, 2.0), 1u);
  EXPECT_EQ(windowed_nearest(path, 0, 2, Eigen::Vector3d::Zero(), 0.5, 1.0), 2u);
  EXPECT_NEAR(search_distance(path[2], Eigen::Vector3d::Zero(), 0.5, 2.0), std::sqrt(1e-6 + 16e-6),
              1e-12);
}

TEST(WindowedSearch, AWindowEndingInAPauseReachesThroughItToThePointAfter) {
  // 10 points of motion, a pause of 80 points (longer than w = 30), then motion again.
  ArmPath path;
  for (int i = 0; i < 200; ++i) {
    PathPoint p;
    p.position = Eigen::Vector3d(0.001 * (i <= 10 ? i : i <= 90 ? 10 : 10 + (i - 90)), 0, 0);
    path.push_back(p);
  }
  ProgressOptions o;
  o.still_m = 0.0025;  // within it of the pause's point: 8..92
  EXPECT_EQ(window_end(path, 0, o), 93u) << "through the pause to its first point after";
  EXPECT_EQ(window_end(path, 50, o), 93u) << "from inside it too";
  EXPECT_EQ(window_end(path, 95, o), 128u) << "a moving path: 30 points, 2.5 mm and one";
  // The tool has left the pause: the search finds it past the pause at once.
  EXPECT_EQ(nearest(path, 12, Eigen::Vector3d(0.013, 0, 0)), 93u);
}

TEST(TaskProgress, AnArmAtRestIsCarriedAlongAndNeverHoldsTheOtherBack) {
  // The left moves along x for 100 points; the right rests for 60 (its path drifting by 3 mm
  // as a learned rest does), then moves along y.
  std::array<ArmPath, 2> p;
  for (int i = 0; i < 100; ++i) {
    PathPoint l, r;
    l.position = Eigen::Vector3d(0.001 * i, 0, 0);
    r.position =
        Eigen::Vector3d(0.003 * std::sin(i / 20.0), 0.05 + (i < 60 ? 0.0 : 0.001 * (i - 60)), 0);
    p[0].push_back(l);
    p[1].push_back(r);
  }
  TaskProgress t;
  for (int i = 0; i <= 55; ++i)
    t.update(p, {Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d(0.0, 0.05, 0)}, {0, 0});
  EXPECT_GE(t.arm(0), 55u);
  EXPECT_LE(t.arm(0), 60u) << "no more than carry_m (5 mm) ahead of its tool";
  EXPECT_GE(t.arm(1), 50u) << "carried while its path stays within carry_m of its tool";
  // The right's path leaves its tool at 60: a tool that stays there is not carried past.
  for (int i = 56; i <= 99; ++i)
    t.update(p, {Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d(0.0, 0.05, 0)}, {0, 0});
  EXPECT_EQ(t.arm(0), 99u);
  EXPECT_LE(t.arm(1), 65u);
  EXPECT_EQ(t.task(), t.arm(1)) << "the task waits for the arm that has its part to do";
  // It does its part: its own search follows it.
  for (int i = 60; i <= 99; ++i)
    t.update(p, {Eigen::Vector3d(0.099, 0, 0), p[1][static_cast<std::size_t>(i)].position}, {0, 0});
  EXPECT_EQ(t.task(), 99u);
}

TEST(TaskProgress, AJawThatHasNotActedIsNotCarriedPastTheAction) {
  // The right rests with its jaw open (0.8) and closes it at point 50, without moving.
  std::array<ArmPath, 2> p;
  for (int i = 0; i < 100; ++i) {
    PathPoint l, r;
    l.position = Eigen::Vector3d(0.001 * i, 0, 0);
    r.position = Eigen::Vector3d(0, 0.05, 0);
    r.grasp = i < 50 ? 0.8 : 0.2;
    p[0].push_back(l);
    p[1].push_back(r);
  }
  TaskProgress t;
  for (int i = 0; i < 100; ++i)
    t.update(p, {Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0, 0.8});
  EXPECT_EQ(t.arm(0), 99u);
  EXPECT_EQ(t.arm(1), 49u) << "the jaw still open holds it before the grasp";
  for (int k = 0; k < 5; ++k)
    t.update(p, {Eigen::Vector3d(0.099, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0, 0.2});
  EXPECT_GE(t.arm(1), 50u);
}

TEST(TaskProgress, AToolLostToItsWindowIsFoundFurtherOn) {
  // Down 30 mm with the jaw open (0..60), a grasp (60..100), up again with it closed (100..160):
  // from a step back to 0, a tool at the top with the jaw closed is nearest, within any window
  // of 0, to the top with the jaw open — 1.2 away in the weighted distance. Lost (more than
  // lost_m): it is looked for to the end of the next surgeme and found at the top, closed.
  std::array<ArmPath, 2> p;
  for (int i = 0; i <= 160; ++i) {
    PathPoint l, r;
    const double down = i < 60 ? 0.0005 * i : i < 100 ? 0.03 : 0.03 - 0.0005 * (i - 100);
    l.position = Eigen::Vector3d(0, 0, -down);
    l.grasp = i < 60 ? 0.8 : i < 100 ? 0.8 - 0.015 * (i - 60) : 0.2;
    l.surgeme = i < 100 ? 0 : 1;
    r.position = Eigen::Vector3d(0, 0.05, 0);
    r.surgeme = l.surgeme;
    p[0].push_back(l);
    p[1].push_back(r);
  }
  TaskProgress t;
  t.update(p, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0.2, 0});
  EXPECT_EQ(t.arm(0), 160u);
  ProgressOptions never_lost;
  never_lost.lost_m = 1e9;
  TaskProgress windowed(never_lost);
  for (int k = 0; k < 10; ++k)
    windowed.update(p, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0.2, 0});
  EXPECT_LT(windowed.arm(0), 60u) << "the window alone stays where the jaw still differs";
}

// ---------------------------------------------------------------------------------------------
// Properties on a bimanual task and a simulated surgeon's ways of doing it
// (progress_properties.hpp).

Tracker this_tracker(const std::array<ArmPath, 2>& path) {
  auto t = std::make_shared<TaskProgress>();
  return [t, &path](const std::array<Eigen::Vector3d, 2>& tools, const std::array<double, 2>& jaws,
                    double) {
    t->update(path, tools, jaws);
    return std::array<std::size_t, 2>{t->arm(0), t->arm(1)};
  };
}

/// The tracker this one replaced (one index for both arms, the path's pauses not passed),
/// kept here to show that the properties catch what it did.
Tracker one_index_tracker(const std::array<ArmPath, 2>& path) {
  auto here = std::make_shared<std::size_t>(0);
  return [here, &path](const std::array<Eigen::Vector3d, 2>& tools,
                       const std::array<double, 2>& jaws, double) {
    const std::size_t w = 30;
    std::array<std::size_t, 2> proposed{}, end{};
    std::array<bool, 2> moving{}, left{};
    for (std::size_t a = 0; a < 2; ++a) {
      const ArmPath& p = path[a];
      end[a] = std::min(p.size() - 1, *here + w);
      proposed[a] = windowed_nearest(p, *here, end[a], tools[a], jaws[a], 2.0);
      double span = 0;
      for (std::size_t i = *here; i <= end[a]; ++i)
        span = std::max(span, (p[i].position - p[*here].position).norm());
      moving[a] = span > 0.002 && (p[proposed[a]].position - tools[a]).norm() < 0.02;
      left[a] = (tools[a] - p[*here].position).norm() > 0.01;
    }
    if (moving[0] && moving[1])
      *here = std::min(proposed[0], proposed[1]);
    else if (moving[0])
      *here = proposed[0];
    else if (moving[1])
      *here = proposed[1];
    else if (left[0] && left[1])
      *here = std::min(end[0], end[1]);
    return std::array<std::size_t, 2>{*here, *here};
  };
}

TEST(TaskProgressProperties, NeverFrozenNeverBackAndToTheEndOnScriptedSurgeons) {
  for (const Behaviour& b : behaviours(done()))
    EXPECT_EQ(check_properties(b, this_tracker(learned()), 7), "");
}

TEST(TaskProgressProperties, NeverFrozenNeverBackAndToTheEndOnRandomisedSurgeons) {
  for (const Behaviour& b : random_behaviours(done(), 12, 2026))
    EXPECT_EQ(check_properties(b, this_tracker(learned()), 11), "");
}

TEST(TaskProgressProperties, TheOneIndexTrackerItReplacedFailsThem) {
  // The properties can fail: the one-index tracker fails every scripted case but the
  // demonstrated one.
  int failed = 0;
  for (const Behaviour& b : behaviours(done())) {
    const std::string why = check_properties(b, one_index_tracker(learned()), 7);
    if (!why.empty()) ++failed;
    std::printf("one index: %s\n", why.empty() ? (b.name + ": passes").c_str() : why.c_str());
  }
  EXPECT_GE(failed, 4);
}

}  // namespace
