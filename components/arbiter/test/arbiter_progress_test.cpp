// The arbiter on a bimanual task with a kinematic surgeon on the masters (an ideal robot, 1 kHz):
// whatever the surgeon's order and pace, every automated surgeme of the task runs (the last
// one too), no automated motion takes a tool backward along its path by more than 1 mm, and
// the tools reach the end of the task.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <string>

#include "chmm_model.hpp"
#include "hubot/arbiter/learned_path.hpp"
#include "hubot/execution/arbiter.hpp"
#include "peg_like_task.hpp"

namespace {

using namespace hubot::execution;
using hubot::execution::testing::chmm_model;
using hubot::execution::testing::peg_like_task;
using hubot::execution::testing::task_site;
namespace learning = hubot::learning;

/// Arc length along an arm's path at each point [m].
std::vector<double> arc_length(const ArmPath& p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i)
    s[i] = s[i - 1] + (p[i].position - p[i - 1].position).norm();
  return s;
}

/// Where a tool is on the task as done: the point nearest to it (jaw weighted in), and among
/// points as near within 0.5 mm, the one nearest `was` (a rest, or a place passed twice, is one
/// place on the task; the tool is where it was on it). Looked for within 4 s of the task of
/// `was` (it is measured every 10 ms): the tools start where the task ends (home), and a tool
/// still at home is at the start, however near the end's points are.
std::size_t place_on(const ArmPath& p, const ArmPose& tool, std::size_t was) {
  const std::size_t from = was > 200 ? was - 200 : 0, to = std::min(p.size(), was + 200);
  double best = 1e9;
  for (std::size_t i = from; i < to; ++i)
    best = std::min(best, search_distance(p[i], tool.position, tool.grasp, 2.0));
  std::size_t at = was;
  bool found = false;
  for (std::size_t i = from; i < to; ++i) {
    if (search_distance(p[i], tool.position, tool.grasp, 2.0) > best + 0.0005) continue;
    const auto gap = [&](std::size_t k) { return k > was ? k - was : was - k; };
    if (!found || gap(i) < gap(at)) at = i;
    found = true;
  }
  return at;
}

/// How a surgeon does its own part, per arm: how many points of the task as done it covers
/// per second (a pace of 1: 50) — 0 while it waits, by `wait(arm, t)` — each arm within the
/// surgeme the other is in.
struct Way {
  std::string name;
  std::array<double, 2> pace{1, 1};
  std::function<bool(std::size_t arm, double t)> wait = [](std::size_t, double) { return false; };
};

struct Result {
  std::set<unsigned> automated_surgemes;  ///< surgemes the robot ran (some of it) in AUTOMATED
  double worst_backward_m = 0;            ///< the most a tool went back along its path in AUTOMATED
  std::array<std::size_t, 2> end{0, 0};   ///< where the tools ended on the done path
  double time = 0;
  std::string trace;  ///< the mode changes
};

/// With `forward`, the arbiter finds where the task is by the forward algorithm over CHMMs
/// fitted on the path as learned; else by the windowed search.
Result run(const Way& way, bool forward, double limit = 90) {
  // The path as learned is 2 mm off the task as done (the wander of a learned rest is
  // progress_test's; here the measure of going back along the task must be exact).
  const auto done = peg_like_task(0.0);
  auto learned = done;
  for (auto& arm : learned)
    for (auto& p : arm) p.position += Eigen::Vector3d(0.0015, -0.001, 0.001);
  ArbiterOptions o;
  o.scale = 1.0;  // the masters' reach holds the whole task without clutching
  Arbiter arbiter(o);
  arbiter.set_path(learned);
  if (forward) {
    static const learning::TaskModel model = chmm_model(learned);  // the same path every run
    LearnedPath l = learned_path(model, learning::SiteLandmarks{});
    arbiter.prepare_progress(l.states, learned[0].size());
    arbiter.adopt_progress_model(l.states);
  }
  arbiter.set_path_sites({task_site(2), task_site(3)});
  EXPECT_EQ(arbiter.estimate(), forward ? ProgressEstimate::kForward : ProgressEstimate::kWindowed);
  const ArmFrames frames;  // the options' (ITP = robot)
  std::array<ArmPose, 2> robot;
  std::array<MasterReading, 2> masters;
  std::array<double, 2> at{0, 0};  // each arm's place on the task as done (fractional index)
  for (std::size_t a = 0; a < 2; ++a) {
    robot[a] = {done[a][0].position, Eigen::Quaterniond::Identity(), done[a][0].grasp};
    masters[a].grasp = done[a][0].grasp;
  }
  // How far along the task as done each tool is (the learned path wanders: measured on the truth).
  const std::array<std::vector<double>, 2> s{arc_length(done[0]), arc_length(done[1])};
  std::array<std::size_t, 2> near{0, 0};
  std::array<double, 2> furthest_s{0, 0};
  Result r;
  Mode was = Mode::kFullyManual;
  const double last = static_cast<double>(done[0].size() - 1);
  double t = 0;
  for (; t < limit; t += 0.001) {
    const bool automated = arbiter.mode() == Mode::kAutomated;
    // The surgeon: its hands rest while the robot moves itself; back in a manual mode it goes on
    // from where it sees the tools (never back along the task).
    if (was == Mode::kAutomated && !automated)
      for (std::size_t a = 0; a < 2; ++a) {
        const auto from = static_cast<std::size_t>(at[a]);
        at[a] = static_cast<double>(windowed_nearest(done[a], from, done[a].size() - 1,
                                                     robot[a].position, robot[a].grasp, 2.0));
      }
    for (std::size_t a = 0; a < 2 && !automated; ++a) {
      // A bimanual task: an arm does not go past the start of the surgeme after the one the
      // other arm is in (the right cannot take the object to site 3 before the left lets go).
      const auto other = static_cast<std::size_t>(at[1 - a]);
      std::size_t end = other;
      while (end + 1 < done[a].size() && done[a][end + 1].surgeme == done[a][other].surgeme) ++end;
      if (!way.wait(a, t))
        at[a] = std::min({last, static_cast<double>(end + 1), at[a] + 0.05 * way.pace[a]});
      const std::size_t i = static_cast<std::size_t>(at[a]);
      const Eigen::Vector3d goal = done[a][i].position;
      masters[a].position += frames.robot_to_touch(goal - robot[a].position) / o.scale;
      masters[a].grasp += done[a][i].grasp - robot[a].grasp;
    }
    if (arbiter.mode() != was) {
      r.trace += std::to_string(t).substr(0, 6) + " s " + mode_name(arbiter.mode()) + " (" +
                 arbiter.reason() + ") @" + std::to_string(arbiter.index(0)) + "/" +
                 std::to_string(arbiter.index(1)) + "; ";
      was = arbiter.mode();
    }
    arbiter.robot(robot, true, t);
    arbiter.masters(masters, true, t);
    arbiter.pedals(false, t < 0.05, false, t);
    const ArbiterCommand c = arbiter.cycle(t);
    for (std::size_t a = 0; a < 2; ++a) {  // an ideal robot
      if (c.kind == ArbiterCommand::Kind::kAbsolute && c.targets[a]) robot[a] = *c.targets[a];
      if (c.kind == ArbiterCommand::Kind::kIncrement && c.steps[a]) {
        robot[a].position += c.steps[a]->dp;
        robot[a].grasp += c.steps[a]->dgrasp;
      }
      // Where the tool is along the task (every 10 ms); in AUTOMATED it never goes back.
      if (static_cast<long>(std::lround(t * 1000)) % 10 != 0) continue;
      near[a] = place_on(done[a], robot[a], near[a]);
      if (arbiter.mode() == Mode::kAutomated) {
        r.automated_surgemes.insert(learned[a][arbiter.index(static_cast<int>(a))].surgeme);
        r.worst_backward_m = std::max(r.worst_backward_m, furthest_s[a] - s[a][near[a]]);
      }
      furthest_s[a] = arbiter.mode() == Mode::kAutomated ? std::max(furthest_s[a], s[a][near[a]])
                                                         : s[a][near[a]];
    }
    if (at[0] >= last && at[1] >= last && arbiter.mode() != Mode::kAutomated) break;
  }
  r.end = {static_cast<std::size_t>(at[0]), static_cast<std::size_t>(at[1])};
  r.time = t;
  return r;
}

/// By both estimators of task progress.
void expect_the_task_runs(const Way& way) {
  for (const bool forward : {false, true}) {
    const Result r = run(way, forward);
    SCOPED_TRACE(way.name + (forward ? " (forward)" : " (windowed)") + ": " + r.trace);
    EXPECT_EQ(r.automated_surgemes, (std::set<unsigned>{0, 2, 4, 6}))
        << "every automated surgeme runs, the last one too";
    EXPECT_LE(r.worst_backward_m, 0.001) << "no tool driven back along its path";
    EXPECT_LT(r.time, 90.0) << "the task ends";
  }
}

TEST(ArbiterOnATask, EveryAutomatedSurgemeRunsAndNoneDrivesAToolBack) {
  expect_the_task_runs({"as demonstrated"});
  expect_the_task_runs({"the right slower", {1.0, 0.5}});
  expect_the_task_runs({"the left slower", {0.6, 1.4}});
}

TEST(ArbiterOnATask, OneToolAtATimeAParkedArmAndTheToolsInReverseOrder) {
  // One tool at a time: the right waits until the left has done its manual part each time.
  expect_the_task_runs({"the right parked for 12 s", {1, 1}, [](std::size_t a, double t) {
                          return a == 1 && t < 12;
                        }});
  expect_the_task_runs({"the left parked for 12 s", {1, 1}, [](std::size_t a, double t) {
                          return a == 0 && t < 12;
                        }});
  expect_the_task_runs({"alternating hands", {1.5, 1.5}, [](std::size_t a, double t) {
                          return (static_cast<int>(t) % 2 == 0) == (a == 0);
                        }});
}

TEST(ArbiterOnATask, PausesLongerThanTheWindowAndRandomPaces) {
  expect_the_task_runs(
      {"long pauses", {1, 1}, [](std::size_t, double t) { return std::fmod(t, 4.0) < 1.5; }});
  std::mt19937_64 rng(28);
  std::uniform_real_distribution<double> pace(0.4, 2.0), every(1.0, 5.0);
  for (int k = 0; k < 6; ++k) {
    const double e0 = every(rng), e1 = every(rng);
    expect_the_task_runs(
        {"random " + std::to_string(k), {pace(rng), pace(rng)}, [=](std::size_t a, double t) {
           return std::fmod(t, a == 0 ? e0 : e1) < 0.8;
         }});
  }
}

}  // namespace
