// Progress as inference: the CHMM states on the guiding path (learning::guiding_states through
// learned_path), the forward algorithm over them (ForwardProgress), and the properties of task
// progress on scripted and randomised surgeons, as the windowed search has them (progress_test).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "chmm_model.hpp"
#include "hubot/arbiter/learned_path.hpp"
#include "progress_properties.hpp"

namespace {

using namespace hubot;
using namespace hubot::execution;
using namespace hubot::execution::testing;

/// The peg-like task as learned, with its CHMMs.
const learning::TaskModel& peg_like_model() {
  static const learning::TaskModel model = chmm_model(learned());
  return model;
}

/// The model's path and its prepared states.
LearnedPath prepared() {
  LearnedPath l = learned_path(peg_like_model(), learning::SiteLandmarks{});
  prepare_progress_model(l.states, l.paths[0].size());
  return l;
}

TEST(GuidingStates, TileThePathInOrderWithEachSurgemesStates) {
  const LearnedPath l = prepared();
  ASSERT_EQ(l.paths[0].size(), learned()[0].size());
  EXPECT_LT((l.paths[1][300].position - learned()[1][300].position).norm(), 1e-12)
      << "the guiding path is the learned one";
  const auto& states = l.states.arms[0];
  std::size_t count = 0;
  for (const auto& sm : peg_like_model().surgemes)
    count += static_cast<std::size_t>(sm.hmm.states());
  ASSERT_EQ(states.size(), count);
  EXPECT_EQ(states.front().first, 0u);
  EXPECT_EQ(states.back().last, l.paths[0].size() - 1);
  for (std::size_t j = 0; j < states.size(); ++j) {
    if (j > 0) {
      EXPECT_EQ(states[j].first, states[j - 1].last + 1);
    }
    // Each state's points are of one surgeme, and its mean is where the path is at them.
    EXPECT_EQ(l.paths[0][states[j].first].surgeme, l.paths[0][states[j].last].surgeme)
        << "state " << j;
    double nearest = 1e9;
    for (std::size_t i = states[j].first; i <= states[j].last; ++i)
      nearest = std::min(nearest, (l.paths[0][i].position - states[j].mean.head<3>()).norm());
    EXPECT_LT(nearest, 0.01) << "state " << j;
    EXPECT_GE(states[j].stay, 0.0);
    EXPECT_LT(states[j].stay, 1.0);
  }
}

TEST(ForwardProgress, PrepareNamesTheStateThatDoesNotFitThePath) {
  LearnedPath l = learned_path(peg_like_model(), learning::SiteLandmarks{});
  ProgressModel gap = l.states;
  gap.arms[1][3].first += 1;
  EXPECT_THROW(
      {
        try {
          prepare_progress_model(gap, l.paths[0].size());
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("right arm, state 3"), std::string::npos)
              << e.what();
          throw;
        }
      },
      std::invalid_argument);
  ProgressModel nan = l.states;
  nan.arms[0][2].covariance(1, 1) = std::nan("");
  EXPECT_THROW(prepare_progress_model(nan, l.paths[0].size()), std::invalid_argument);
  ProgressModel never_leaves = l.states;
  never_leaves.arms[0][1].stay = 1.0;
  EXPECT_THROW(prepare_progress_model(never_leaves, l.paths[0].size()), std::invalid_argument);
  EXPECT_THROW(prepare_progress_model(l.states, l.paths[0].size() + 1), std::invalid_argument)
      << "a longer path";
}

TEST(ForwardProgress, BeliefMovesAtMostOneStatePerModelStep) {
  LearnedPath l = prepared();
  ForwardProgress f;
  f.adopt(l.states);
  const std::array<ArmPath, 2>& p = l.paths;
  // Both tools at the task's end at once: 1000 cycles in 0.1 s are 3 model steps (0.04 s).
  const std::size_t n = p[0].size() - 1;
  for (int k = 0; k < 100; ++k)
    f.update(p, {p[0][n].position, p[1][n].position}, {p[0][n].grasp, p[1][n].grasp}, 0.001 * k);
  EXPECT_LE(f.state(0), 3u);
  EXPECT_LE(f.state(1), 3u);
  EXPECT_LE(f.arm(0), f.model().arms[0][3].last) << "the index within the most likely state";
}

TEST(ForwardProgress, AdvancingAnArmTakesItsBeliefAlong) {
  LearnedPath l = prepared();
  ForwardProgress f;
  f.adopt(l.states);
  f.advance_arm(1, 500);
  EXPECT_EQ(f.arm(1), 500u);
  const ProgressState& s = f.model().arms[1][f.state(1)];
  EXPECT_LE(s.first, 500u);
  EXPECT_GE(s.last, 500u);
  EXPECT_EQ(f.arm(0), 0u);
  EXPECT_EQ(f.task(), 0u);
  f.reset(100);
  EXPECT_EQ(f.arm(1), 100u);
  EXPECT_EQ(f.arm(0), 100u);
}

TEST(ForwardProgress, ANonFiniteToolMovesNothing) {
  LearnedPath l = prepared();
  ForwardProgress f;
  f.adopt(l.states);
  const double nan = std::nan("");
  for (int k = 0; k < 200; ++k)
    f.update(l.paths, {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, nan, 0)}, {0, 0}, 0.001 * k);
  EXPECT_EQ(f.arm(0), 0u);
  EXPECT_EQ(f.arm(1), 0u);
}

Tracker forward_tracker() {
  auto l = std::make_shared<LearnedPath>(prepared());
  auto f = std::make_shared<ForwardProgress>();
  f->adopt(l->states);
  return [l, f](const std::array<Eigen::Vector3d, 2>& tools, const std::array<double, 2>& jaws,
                double t) {
    f->update(l->paths, tools, jaws, t);
    return std::array<std::size_t, 2>{f->arm(0), f->arm(1)};
  };
}

TEST(ForwardProgressProperties, NeverFrozenNeverBackAndToTheEndOnScriptedSurgeons) {
  for (const Behaviour& b : behaviours(done()))
    EXPECT_EQ(check_properties(b, forward_tracker(), 7), "");
}

TEST(ForwardProgressProperties, NeverFrozenNeverBackAndToTheEndOnRandomisedSurgeons) {
  for (const Behaviour& b : random_behaviours(done(), 12, 2026))
    EXPECT_EQ(check_properties(b, forward_tracker(), 11), "");
}

}  // namespace

namespace {

TEST(ForwardProgressProperties, WithoutTheCarryAnArmAtRestFallsBehind) {
  // The properties can fail the forward algorithm: without the carry (carry_m 0), an arm at
  // rest goes through the rest's states no faster than they were demonstrated, so an arm that
  // has done its part waits out the demonstrated rest (here: the task's end is not reached).
  auto l = std::make_shared<LearnedPath>(prepared());
  ForwardOptions o;
  o.carry_m = 0;
  int failed = 0;
  for (const Behaviour& b : behaviours(done())) {
    auto f = std::make_shared<ForwardProgress>(o);
    LearnedPath copy = *l;
    f->adopt(copy.states);
    const std::string why = check_properties(
        b,
        [l, f](const std::array<Eigen::Vector3d, 2>& tools, const std::array<double, 2>& jaws,
               double t) {
          f->update(l->paths, tools, jaws, t);
          return std::array<std::size_t, 2>{f->arm(0), f->arm(1)};
        },
        7);
    if (!why.empty()) ++failed;
    std::printf("forward, no carry: %s\n",
                why.empty() ? (b.name + ": passes").c_str() : why.c_str());
  }
  EXPECT_GE(failed, 1);
}

}  // namespace

namespace {

/// A grasp: 50 points at P with the jaw open, 50 closed, 50 lifting it 25 mm, 50 with the jaw
/// open again there (a release); one CHMM state each. The right arm rests throughout. The tool
/// closes the jaw at P, misses, opens it again there and stays. Returns the farthest the left
/// index's point was from the tool [m].
double missed_grasp(const ForwardOptions& o) {
  std::array<ArmPath, 2> path;
  const Eigen::Vector3d at(0.05, 0.05, -0.1), rest(0.02, -0.07, -0.06), up(0, 0, 0.025);
  for (int i = 0; i < 200; ++i) {
    PathPoint l, r;
    l.t = 0.02 * i;
    l.position = at + (i < 100 ? 0.0 : std::min(1.0, (i - 99) / 50.0)) * up;
    l.grasp = i >= 50 && i < 150 ? 0.1 : 0.8;
    r.t = l.t;
    r.position = rest;
    r.grasp = 0.8;
    path[0].push_back(l);
    path[1].push_back(r);
  }
  ProgressModel m;
  const double lift[4] = {0, 0, 0.5, 1};  // each state's place along the lift
  for (int k = 0; k < 4; ++k)
    for (std::size_t a = 0; a < 2; ++a) {
      ProgressState s;
      s.first = static_cast<std::size_t>(50 * k);
      s.last = s.first + 49;
      s.stay = 0.95;
      s.covariance = Eigen::Matrix4d::Identity() * 1e-6;
      if (a == 0) {
        s.mean << at + lift[k] * up, k == 1 || k == 2 ? 0.1 : 0.8;
        if (k == 2) s.covariance(2, 2) = 0.0072 * 0.0072;  // its 25 mm of lift
      } else {
        s.mean << rest, 0.8;
      }
      m.arms[a].push_back(s);
    }
  prepare_progress_model(m, 200, o);
  ForwardProgress f(o);
  f.adopt(m);
  double farthest = 0;
  for (double t = 0; t < 8; t += 0.001) {
    // Open at P for 1 s, closing over 0.5 s, closed 0.5 s, opening again over 0.5 s, open.
    const double jaw = t < 1     ? 0.8
                       : t < 1.5 ? 0.8 - 1.4 * (t - 1)
                       : t < 2   ? 0.1
                       : t < 2.5 ? 0.1 + 1.4 * (t - 2)
                                 : 0.8;
    f.update(path, {at, rest}, {jaw, 0.8}, t);
    farthest = std::max(farthest, (path[0][f.arm(0)].position - at).norm());
  }
  return farthest;
}

TEST(ForwardProgress, AMissedGraspDoesNotTakeTheIndexPastIt) {
  // A jaw that opens again where the path closes it is explained only by a state after the
  // release (the chain cannot go back): the belief runs on, the index stays where the tool is.
  EXPECT_LE(missed_grasp(ForwardOptions{}), 0.02)
      << "the index's point stays within lost_m of the tool";
  // Without that rule (lost_m unbounded: the index goes wherever the belief is) it runs on.
  ForwardOptions unbounded;
  unbounded.lost_m = 1e9;
  EXPECT_GT(missed_grasp(unbounded), 0.02);
}

}  // namespace
