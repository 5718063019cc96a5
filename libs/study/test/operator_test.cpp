// The simulated surgeon's mechanisms, each alone, on a plain teleoperation plant (the tool
// moves as the hand, scaled; the jaws as the handles ask), then its population and protocol,
// and the study's path measure.
#include "hubot/study/operator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hubot/study/measures.hpp"
#include "hubot/study/population.hpp"

namespace hubot::study {
namespace {

constexpr double kScale = 0.3;
const Eigen::Vector3d kWorkspace(0.08, 0.06, 0.035);
const Eigen::Vector3d kView(0, 0, -1);

std::array<Eigen::Matrix3d, 2> to_hand() {
  return {Eigen::Matrix3d::Identity() / kScale, Eigen::Matrix3d::Identity() / kScale};
}

/// A quiet subject: no pauses, no noise, unless a test asks.
OperatorParams quiet() {
  OperatorParams p;
  p.motor_noise = 0;
  p.noise_floor = 0;
  p.depth_perception = 0;
  p.plan_pause = 0;
  p.search_pause = 0;
  p.feedback = 0.05;
  p.practice = 0;
  return p;
}

struct Outcome {
  double time = 0;
  OperatorCounts counts;
  bool done = false;
  std::array<Eigen::Vector3d, 2> tool;
  double max_hand_out = 0;  // the farthest a hand went, as a fraction of the workspace
};

/// Runs a script to its end (or `limit` s) on the plain plant; `automated(t)` says when the
/// robot moves the tools itself (toward `robot_goal`).
Outcome run(const std::vector<Step>& script, const OperatorParams& p, std::uint64_t seed = 1,
            int trial = 1, double limit = 300, std::function<bool(double)> automated = nullptr,
            std::array<Eigen::Vector3d, 2> robot_goal = {}) {
  Operator op(script, p, to_hand(), kWorkspace, kView, trial, seed);
  Perception seen;
  seen.jaw = {0.8, 0.8};
  std::array<Eigen::Vector3d, 2> last_hand{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Outcome r;
  const double dt = 0.001;
  double t = 0;
  for (; t < limit && !op.done(); t += dt) {
    seen.robot_moves_itself = automated && automated(t);
    const Action& a = op.step(dt, seen);
    for (int i = 0; i < 2; ++i) {
      if (seen.robot_moves_itself) {
        const Eigen::Vector3d d = robot_goal[i] - seen.tool[i];
        seen.tool[i] += d.norm() > 0.02 * dt ? d * (0.02 * dt / d.norm()) : d;
      } else if (!a.clutch[i]) {
        seen.tool[i] += kScale * (a.hand[i] - last_hand[i]);
      }
      last_hand[i] = a.hand[i];
      seen.jaw[i] += std::clamp(a.jaw[i] - seen.jaw[i], -2.0 * dt, 2.0 * dt);
      r.max_hand_out =
          std::max(r.max_hand_out, a.hand[i].cwiseAbs().cwiseQuotient(kWorkspace).maxCoeff());
    }
  }
  r.time = t;
  r.counts = op.counts();
  r.done = op.done();
  r.tool = seen.tool;
  return r;
}

Step move(const Eigen::Vector3d& target, double width, int arm = 1) {
  Step s;
  s.arm = arm;
  s.target = target;
  s.width = width;
  return s;
}

/// The right tool grasps at `p` (a 4 mm object), jaws to 0.1 rad.
Step grasp_at(const Eigen::Vector3d& p) {
  Step s;
  s.kind = Step::Kind::kGrasp;
  s.arm = 1;
  s.target = p;
  s.width = 0.004;
  s.jaw = 0.1;
  return s;
}

/// A task of 16 steps over both tools: 12 moves and 4 jaw actions, each after a search.
std::vector<Step> task() {
  std::vector<Step> out;
  for (int i = 0; i < 4; ++i) {
    const int arm = i % 2;
    const Eigen::Vector3d p(0.01 * (i + 1), arm ? -0.01 : 0.01, -0.005 * i);
    out.push_back(move(p + Eigen::Vector3d(0, 0, 0.02), 0.02, arm));
    out.push_back(move(p, 0.004, arm));
    Step jaws;
    // Each tool grasps, then releases.
    jaws.kind = i < 2 ? Step::Kind::kGrasp : Step::Kind::kRelease;
    jaws.arm = arm;
    jaws.target = p;
    jaws.width = 0.004;
    jaws.jaw = i < 2 ? 0.1 : 0.8;
    jaws.search = true;
    out.push_back(jaws);
    out.push_back(move(p + Eigen::Vector3d(0, 0, 0.02), 0.02, arm));
  }
  return out;
}

TEST(Operator, FittsLawMovementTimeGrowsWithTheIndexOfDifficulty) {
  EXPECT_DOUBLE_EQ(fitts_time(0.0, 0.01, 0.3, 0.2), 0.3);
  EXPECT_NEAR(fitts_time(0.03, 0.01, 0.3, 0.2), 0.3 + 0.2 * 2.0, 1e-12);  // ID = log2(4) = 2 bits
  // On the plant: the same distance to a smaller target, and a longer distance to the same one,
  // take longer.
  const OperatorParams p = quiet();
  const double wide = run({move({0.01, 0, 0}, 0.01)}, p).time;
  const double narrow = run({move({0.01, 0, 0}, 0.001)}, p).time;
  const double far = run({move({0.03, 0, 0}, 0.01)}, p).time;
  EXPECT_GT(narrow, wide + 0.3);
  EXPECT_GT(far, wide + 0.1);
  EXPECT_NEAR(wide, fitts_time(0.01, 0.01, p.fitts_a, p.fitts_b) + p.feedback, 0.01);
}

TEST(Operator, MotorNoiseGrowsWithSpeedAndIsLargerInDepthAndForTheLeftHand) {
  OperatorParams p = quiet();
  p.motor_noise = 0.05;
  p.noise_floor = 0.0002;
  p.depth_factor = 3.0;
  p.nondominant = 1.5;
  std::mt19937_64 rng(7);
  auto sd = [&](double duration, bool left, int axis) {
    double s2 = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const double e = endpoint_error({0.05, 0, 0}, duration, p, left, kView, rng)[axis];
      s2 += e * e;
    }
    return std::sqrt(s2 / n);
  };
  const double fast = sd(0.5, false, 0), slow = sd(2.0, false, 0);
  EXPECT_NEAR(fast, 0.0002 + 0.05 * 0.05 / 0.5, 0.0003);
  EXPECT_GT(fast, 3.0 * slow);
  EXPECT_NEAR(sd(0.5, false, 2) / fast, 3.0, 0.3);  // the view axis is z
  EXPECT_NEAR(sd(0.5, true, 0) / fast, 1.5, 0.15);
}

TEST(Operator, CorrectiveSubmovementsBringANoisyMovementWithinItsTarget) {
  OperatorParams p = quiet();
  p.motor_noise = 0.08;
  int corrections = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Outcome r = run({move({0.03, 0.01, -0.01}, 0.004)}, p, seed);
    ASSERT_TRUE(r.done);
    EXPECT_LE((r.tool[1] - Eigen::Vector3d(0.03, 0.01, -0.01)).norm(), 0.002 + 1e-9);
    corrections += r.counts.corrections;
    EXPECT_EQ(r.counts.submovements,
              1 + r.counts.corrections + r.counts.clutches);  // a clutch re-plans the rest
  }
  EXPECT_GT(corrections, 10);
  EXPECT_EQ(run({move({0.03, 0.01, -0.01}, 0.004)}, quiet()).counts.corrections,
            0);  // no noise: one movement
}

TEST(Operator, PoorDepthPerceptionMissesGrasps) {
  const Step grasp = grasp_at({0.02, 0, 0});
  const std::vector<Step> script = {move(grasp.target, 0.004), grasp};
  OperatorParams p = quiet();
  p.motor_noise = 0.03;
  p.noise_floor = 0.0015;
  auto missed = [&](double depth) {
    p.depth_perception = depth;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const Outcome r = run(script, p, seed);
      EXPECT_TRUE(r.done);
      n += r.counts.missed_grasps;
    }
    return n;
  };
  EXPECT_EQ(missed(0.0), 0);
  EXPECT_GT(missed(0.006), 3);
}

TEST(Operator, AfterAMissedGraspItAimsAgainBeforeClosing) {
  // A miss tells the surgeon the jaws are not on the object: it moves before it closes again
  // (it used to close again where it was whenever a new glance judged it there: 12 misses and
  // 71 s on one grasp of a study subject).
  const Step grasp = grasp_at({0.02, 0, 0});
  OperatorParams p = quiet();
  p.motor_noise = 0.03;
  p.noise_floor = 0.0012;
  p.depth_factor = 1.0;
  p.depth_perception = 0.004;
  int missed = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    // The plain plant, watching where the tool is each time the jaws start to close.
    Operator op({move(grasp.target, 0.004), grasp}, p, to_hand(), kWorkspace, kView, 1, seed);
    Perception seen;
    seen.jaw = {0.8, 0.8};
    Eigen::Vector3d last_hand = Eigen::Vector3d::Zero();
    double asked = 0.8;
    std::vector<Eigen::Vector3d> closed_at;
    for (double t = 0; t < 120 && !op.done(); t += 0.001) {
      const Action& a = op.step(0.001, seen);
      if (a.jaw[1] < 0.5 && asked >= 0.5) closed_at.push_back(seen.tool[1]);
      asked = a.jaw[1];
      if (!a.clutch[1]) seen.tool[1] += kScale * (a.hand[1] - last_hand);
      last_hand = a.hand[1];
      seen.jaw[1] += std::clamp(a.jaw[1] - seen.jaw[1], -0.002, 0.002);
    }
    ASSERT_TRUE(op.done());
    missed += op.counts().missed_grasps;
    for (std::size_t k = 1; k < closed_at.size(); ++k)
      EXPECT_GT((closed_at[k] - closed_at[k - 1]).norm(), 1e-5)
          << "seed " << seed << ": closed again where it had missed";
  }
  EXPECT_GT(missed, 3);
}

TEST(Operator, PausesToPlanAndToSearchBeforeAGraspLengthenTheTask) {
  const std::vector<Step> script = task();
  OperatorParams p = quiet();
  const double none = run(script, p).time;
  p.plan_pause = 1.0;
  const double planning = run(script, p).time;
  p.search_pause = 2.0;
  const double searching = run(script, p).time;
  // 16 steps, each planned (mean 1 s); 4 of them searched (mean 2 s).
  EXPECT_NEAR(planning - none, 16.0, 8.0) << none << " " << planning;
  EXPECT_NEAR(searching - planning, 8.0, 5.0) << searching;
}

TEST(Operator, ItClutchesNearTheEdgeOfTheWorkspaceAndTheHandStaysInside) {
  OperatorParams p = quiet();
  p.clutch_at = 0.7;
  // 60 mm of tool is 200 mm of hand at scale 0.3: beyond the ±80 mm workspace.
  const Outcome r = run({move({0.06, 0, 0}, 0.004)}, p);
  ASSERT_TRUE(r.done);
  EXPECT_GE(r.counts.clutches, 2);
  EXPECT_LT(r.max_hand_out, 0.8);
  EXPECT_EQ(run({move({0.006, 0, 0}, 0.004)}, p).counts.clutches, 0);
}

TEST(Operator, PracticeShortensPausesAndTheFittsSlopeByAPowerLaw) {
  EXPECT_DOUBLE_EQ(practice_factor(1, 0.3), 1.0);
  EXPECT_NEAR(practice_factor(4, 0.5), 0.5, 1e-12);
  OperatorParams p = quiet();
  p.practice = 0.3;
  p.plan_pause = 1.0;
  const Operator first({}, p, to_hand(), kWorkspace, kView, 1, 1),
      fourth({}, p, to_hand(), kWorkspace, kView, 4, 1);
  EXPECT_NEAR(fourth.params().plan_pause, std::pow(4.0, -0.3), 1e-12);
  EXPECT_LT(fourth.params().fitts_b, first.params().fitts_b);
  const std::vector<Step> script = task();
  EXPECT_LT(run(script, p, 1, 4).time, run(script, p, 1, 1).time - 3.0);
}

TEST(Operator, WhileTheRobotMovesItselfTheHandsRestAndWhatItDidIsNotDoneAgain) {
  // Two moves of the right tool; the robot takes it to the first target on its own first.
  const Eigen::Vector3d first(0.02, 0, 0), second(0.02, 0.02, 0);
  const std::vector<Step> script = {move(first, 0.004), move(second, 0.004)};
  OperatorParams p = quiet();
  p.plan_pause = 0.5;
  Operator op(script, p, to_hand(), kWorkspace, kView, 1, 1);
  Perception seen;
  seen.robot_moves_itself = true;
  for (int i = 0; i < 2000; ++i) {
    seen.tool[1] += (first - seen.tool[1]) * 0.01;
    const Action& a = op.step(0.001, seen);
    EXPECT_EQ(a.hand[1], Eigen::Vector3d::Zero());  // at rest
  }
  seen.robot_moves_itself = false;
  op.step(0.001, seen);
  EXPECT_EQ(op.step_index(), 1u);  // the first move was the robot's
  EXPECT_EQ(op.counts().submovements, 0);
}

TEST(Operator, AfterTheRobotItGoesOnFromTheFurthestMovementMadeNotPastAJawActionNotDone) {
  // Four moves of the right tool, then a grasp at the fourth's target and a last move; the
  // robot takes the tool from the start to the third target on its own.
  const Eigen::Vector3d a(0.01, 0, 0), b(0.02, 0, 0), c(0.03, 0, 0), d(0.03, 0.01, 0),
      e(0.0, 0.01, 0);
  const std::vector<Step> script = {move(a, 0.004), move(b, 0.004), move(c, 0.004),
                                    move(d, 0.004), grasp_at(d),    move(e, 0.004)};
  auto after_robot = [&](const Eigen::Vector3d& to, double jaw) {
    Operator op(script, quiet(), to_hand(), kWorkspace, kView, 1, 1);
    Perception seen;
    seen.jaw = {0.8, 0.8};
    op.step(0.001, seen);  // it starts: the first step under way
    seen.robot_moves_itself = true;
    seen.tool[1] = to;
    seen.jaw[1] = jaw;
    op.step(0.001, seen);
    seen.robot_moves_itself = false;
    op.step(0.001, seen);
    return op.step_index();
  };
  // At c: a and b are obsolete, c is done: on with d (it used to go back to a).
  EXPECT_EQ(after_robot(c, 0.8), 3u);
  // 6 mm from d (near enough to go on from) with the jaws open: d, then its grasp.
  EXPECT_EQ(after_robot(d + Eigen::Vector3d(0, 0, 0.006), 0.8), 3u);
  // At e with the jaws still open: the grasp before e is not done, so e is not where it goes
  // on from; nothing before it is near: on from where it was.
  EXPECT_EQ(after_robot(e, 0.8), 0u);
  // With the jaws closed there (the robot's path closed them), the grasp is done: on past e.
  EXPECT_EQ(after_robot(e, 0.1), 6u);
}

TEST(Operator, OneDepthEstimatePerFixation) {
  // A tool already on its 4 mm target, a depth sd of 3 mm: how often does the surgeon see it
  // there without moving? One estimate for the scene: P(|N(0, 3 mm)| ≤ 2 mm) ≈ 0.50 (a fresh
  // draw at each glance — at the step's start and again after planning — gave 0.75).
  OperatorParams p = quiet();
  p.depth_perception = 0.003;
  int accepted = 0;
  const int n = 400;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(n); ++seed)
    if (run({move(Eigen::Vector3d::Zero(), 0.004)}, p, seed).counts.submovements == 0) ++accepted;
  EXPECT_NEAR(static_cast<double>(accepted) / n, 0.50, 0.07) << accepted;
}

TEST(Operator, ACorrectionPaysNoSecondFittsIntercept) {
  // The intercept is the time to initiate and home in on the movement: paid once per
  // movement. With a = 2 s, corrections that paid it again would add 2 s each.
  OperatorParams p = quiet();
  p.fitts_a = 2.0;
  p.motor_noise = 0.06;
  p.noise_floor = 0.0012;  // corrections needed often, their noise as large as the primary's
  p.depth_factor = 1.0;
  const Eigen::Vector3d target(0.012, 0, 0);
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Outcome r = run({move(target, 0.004)}, p, seed);
    ASSERT_TRUE(r.done);
    if (r.counts.corrections == 0 || r.counts.clutches > 0)
      continue;  // a clutch re-plans a whole movement
    ++checked;
    const double primary = fitts_time(target.norm(), 0.004, p.fitts_a, p.fitts_b);
    const double corrections = r.time - primary - p.feedback * (1 + r.counts.corrections);
    EXPECT_LT(corrections, 0.5 * r.counts.corrections) << "seed " << seed;
    EXPECT_GE(corrections, 0.2 * r.counts.corrections - 0.01) << "each at least 0.2 s";
  }
  EXPECT_GT(checked, 5);
}

TEST(Operator, ItRecordsAMotionInSituHasItReplayedAndWatchesUntilTheRobotIsBack) {
  // Recorded: to B and back to A; then the robot replays it (here: 2 s there and back) and the
  // operator goes on only once the tool is back and still.
  const Eigen::Vector3d a(0.01, 0, 0), b(0.03, 0, 0), c(0.01, 0.01, 0);
  Step start, stop, replay;
  start.kind = Step::Kind::kRecordStart;
  stop.kind = Step::Kind::kRecordStop;
  replay.kind = Step::Kind::kReplay;
  const std::vector<Step> script = {move(a, 0.004), start,  move(b, 0.004), move(a, 0.004),
                                    stop,           replay, move(c, 0.004)};
  Operator op(script, quiet(), to_hand(), kWorkspace, kView, 1, 1);
  Perception seen;
  seen.jaw = {0.8, 0.8};
  std::vector<Action::Request> asked;
  Eigen::Vector3d last_hand = Eigen::Vector3d::Zero(), hand_at_replay = Eigen::Vector3d::Zero();
  double replay_at = -1, moved_on_at = -1;
  for (double t = 0; t < 60 && !op.done(); t += 0.001) {
    const bool replaying = replay_at >= 0 && t <= replay_at + 2.0;
    if (replaying) {
      const double s = std::min(1.0, (t - replay_at) / 2.0);  // the replay: a → b → a in 2 s
      seen.tool[1] = a + (b - a) * (s < 0.5 ? 2 * s : 2 - 2 * s);
    }
    const Action& act = op.step(0.001, seen);
    if (act.request != Action::Request::kNone) {
      asked.push_back(act.request);
      if (act.request == Action::Request::kReplay) {
        replay_at = t;
        hand_at_replay = act.hand[1];
      }
    }
    if (replay_at >= 0 && moved_on_at < 0) {
      if (op.step_index() > 5)
        moved_on_at = t;
      else
        EXPECT_EQ(act.hand[1], hand_at_replay) << "hands at rest while the robot replays";
    }
    if (!replaying && !act.clutch[1]) seen.tool[1] += kScale * (act.hand[1] - last_hand);
    last_hand = act.hand[1];
  }
  EXPECT_TRUE(op.done());
  EXPECT_EQ(asked,
            (std::vector<Action::Request>{Action::Request::kRecordStart,
                                          Action::Request::kRecordStop, Action::Request::kReplay}));
  ASSERT_GE(replay_at, 0);
  EXPECT_GT(moved_on_at, replay_at + 2.0) << "it waited for the replay to end";
  EXPECT_LT(moved_on_at, replay_at + 2.6);
}

TEST(Population, DrawsTheStudysSubjectsReproducibly) {
  const auto a = draw_subjects(Population::calibrated(), 42),
             b = draw_subjects(Population::calibrated(), 42);
  ASSERT_EQ(a.size(), 20u);
  int surgeons = 0, second = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(a[i].params.plan_pause, b[i].params.plan_pause);
    surgeons += a[i].experienced;
    second += a[i].myomectomy;
    EXPECT_EQ(a[i].params.experienced, a[i].experienced);
  }
  EXPECT_EQ(surgeons, 3);
  EXPECT_EQ(second, 13);
  EXPECT_NE(draw_subjects(Population::calibrated(), 43)[0].params.plan_pause,
            a[0].params.plan_pause);
  // Subjects differ from one another.
  EXPECT_NE(a[0].params.search_pause, a[1].params.search_pause);
  EXPECT_THROW(draw_subjects(Population::calibrated(), 1, 0), std::invalid_argument);
  EXPECT_THROW(draw_subjects(Population::calibrated(), 1, 5, 6), std::invalid_argument);
}

TEST(Protocol, WithinSubjectsAlternatesAndOnlyTheThirteenDoTheMyomectomy) {
  const auto subjects = draw_subjects(Population::calibrated(), 3);
  const auto trials = protocol(subjects, Design::kWithin);
  EXPECT_EQ(trials.size(), 80u + 26u);
  for (const Subject& s : subjects) {
    std::vector<Trial> mine;
    for (const Trial& t : trials)
      if (t.subject == s.id) mine.push_back(t);
    ASSERT_EQ(mine.size(), s.myomectomy ? 6u : 4u);
    for (int n = 0; n < 4; ++n) {
      EXPECT_EQ(mine[n].task, Task::kPegTransfer);
      EXPECT_EQ(mine[n].number, n + 1);
      EXPECT_EQ(mine[n].hubot, n % 2 == 1);  // manual, Hubot, manual, Hubot
    }
    if (s.myomectomy) {
      EXPECT_EQ(mine[4].task, Task::kMyomectomy);
      EXPECT_FALSE(mine[4].hubot);  // manual first, then Hubot
      EXPECT_TRUE(mine[5].hubot);
    }
  }
  // Between groups: each subject one condition throughout, the groups of equal size.
  const auto between = protocol(subjects, Design::kBetween);
  int hubot_subjects = 0;
  for (const Subject& s : subjects) {
    int on = 0, all = 0;
    for (const Trial& t : between)
      if (t.subject == s.id) on += t.hubot, ++all;
    EXPECT_TRUE(on == 0 || on == all);
    hubot_subjects += on > 0;
  }
  EXPECT_EQ(hubot_subjects, 10);
}

TEST(PathMeter, MeasuresTheMotionNotTheJitter) {
  PathMeter meter, raw_meter(1000.0, 400.0);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> jitter(0.0, 0.0002);
  double raw = 0;
  Eigen::Vector3d last(0, 0, 0);
  // 0.1 m in 2 s, minimum-jerk, read at 1 kHz with 0.2 mm of sensor noise.
  for (int i = 0; i <= 3000; ++i) {
    const double t = i * 0.001;
    Eigen::Vector3d p(0.1 * min_jerk(t / 2.0), 0, 0);
    p += Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    meter.add(t, p);
    raw_meter.add(t, p);
    if (i > 0) raw += (p - last).norm();
    last = p;
  }
  EXPECT_NEAR(meter.length(), 0.1, 0.01);
  EXPECT_GT(raw, 0.3);  // summed at 1 kHz the noise triples the path
  // Standing still with a Touch's 0.05 mm of sensor noise, it reads a few mm in 5 s; summed
  // at 1 kHz the noise would read 0.4 m.
  PathMeter still;
  std::normal_distribution<double> sensor(0.0, 0.00005);
  for (int i = 0; i <= 5000; ++i)
    still.add(i * 0.001, Eigen::Vector3d(sensor(rng), sensor(rng), sensor(rng)));
  EXPECT_LT(still.length(), 0.006);
}

}  // namespace
}  // namespace hubot::study
