// The whole learning pipeline on generated demonstrations.
#include "hubot/learning/task_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "hubot/learning/generator.hpp"

using namespace hubot::learning;

namespace {

std::vector<Demonstration> demos(int n, std::uint64_t first_seed = 1) {
  PegTransferOptions o;
  o.seed = first_seed;
  return generate_peg_transfers(n, o);
}

/// Per arm: distance of each path point to the nearest point of the reference motion [m].
std::vector<double> distances(const std::vector<GuidingPoint>& path, const Demonstration& ref,
                              int arm) {
  std::vector<double> out;
  for (const auto& p : path) {
    const Eigen::Vector3d x = p.x.segment<3>(arm * kArmDims);
    double best = 1e9;
    for (Eigen::Index i = 0; i < ref.size(); ++i)
      best = std::min(best, (ref.tool(i, arm) - x).norm());
    out.push_back(best);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(TaskModel, LearnsThePegTransferAndFollowsMovedLandmarks) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto model = learn(demos(6));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(model.surgemes.size(), 7u);
  EXPECT_EQ(model.surgemes[1].label, Label::kManual);
  EXPECT_EQ(model.surgemes[1].target[0], 2);
  for (const auto& s : model.surgemes) {
    EXPECT_GE(s.hmm.states(), 2);
    EXPECT_TRUE(s.path.allFinite());
  }
  // New landmarks, 2 cm away from where they were demonstrated.
  SiteLandmarks moved;
  moved.lm2 = model.demonstrated.lm2 + Eigen::Vector3d(0.02, -0.01, 0.005);
  moved.lm3 = model.demonstrated.lm3 + Eigen::Vector3d(-0.015, 0.01, 0.0);
  const auto path = guiding_path(model, moved);
  const auto truth = nominal_peg_transfer(moved.lm2, moved.lm3);
  for (int arm = 0; arm < 2; ++arm) {
    const auto d = distances(path, truth, arm);
    const double p50 = quantile(d, 0.5), p95 = quantile(d, 0.95);
    std::printf("arm %d: distance to the noiseless path p50 %.2f mm, p95 %.2f mm, max %.2f mm\n",
                arm, p50 * 1e3, p95 * 1e3, quantile(d, 1.0) * 1e3);
    EXPECT_LT(p50, 0.002) << "arm " << arm;
    EXPECT_LT(p95, 0.005) << "arm " << arm;
    // The blend follows each arm's progress toward its target: no point of a transfer
    // lags behind a moved landmark by much.
    EXPECT_LT(quantile(d, 1.0), 0.007) << "arm " << arm;
  }
  std::printf("learned %zu surgemes from 6 demonstrations in %.2f s\n", model.surgemes.size(),
              secs);
}

TEST(TaskModel, LearnsTheMyomectomyWithItsThreeLaserPassesAndFollowsMovedLandmarks) {
  std::vector<Demonstration> myo;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    PegTransferOptions o;
    o.seed = seed;
    o.site2 = kOrganSite;
    o.site3 = kUterusSite;
    myo.push_back(generate_myomectomy(o).measured);
  }
  const auto model = learn(myo);
  // Automated and manual in turn: to the organ, moving it aside; to the uterus, three laser
  // passes with the automated returns between them; to the cut tissue, lifting it and taking
  // the fibroid out; away.
  ASSERT_EQ(model.surgemes.size(), 11u);
  for (std::size_t i = 0; i < model.surgemes.size(); ++i)
    EXPECT_EQ(model.surgemes[i].label, i % 2 ? Label::kManual : Label::kAutomated) << i;
  EXPECT_EQ(model.surgemes[1].target[0], 2) << "the left tool moves the organ";
  for (std::size_t pass : {3u, 5u, 7u}) {
    EXPECT_EQ(model.surgemes[pass].target[0], kNoLandmark) << pass;
    EXPECT_EQ(model.surgemes[pass].target[1], 3) << "the right tool's laser pass over the uterus";
  }
  EXPECT_EQ(model.surgemes[9].target[0], 3);
  EXPECT_EQ(model.surgemes[9].target[1], 3)
      << "both tools at the uterus: the tissue lifted, the fibroid taken";
  // On the demonstrated sites the path is the task's.
  const auto path = guiding_path(model, model.demonstrated);
  const auto truth = nominal_myomectomy(model.demonstrated.lm2, model.demonstrated.lm3);
  for (int arm = 0; arm < 2; ++arm) {
    const auto d = distances(path, truth, arm);
    std::printf("myomectomy arm %d: distance to the noiseless path p50 %.2f mm, p95 %.2f mm\n", arm,
                quantile(d, 0.5) * 1e3, quantile(d, 0.95) * 1e3);
    EXPECT_LT(quantile(d, 0.5), 0.002) << "arm " << arm;
    EXPECT_LT(quantile(d, 0.95), 0.005) << "arm " << arm;
  }
  // The uterus 1 cm away: every laser pass follows the incision where it now is (4 mm above
  // the uterus, along x from 15 mm before it to 15 mm after).
  SiteLandmarks moved = model.demonstrated;
  moved.lm3 += Eigen::Vector3d(-0.01, 0.01, 0.0);
  double worst = 0;
  int on_pass = 0;
  for (const auto& p : guiding_path(model, moved)) {
    if (p.surgeme != 3 && p.surgeme != 5 && p.surgeme != 7) continue;
    const Eigen::Vector3d tip = p.x.segment<3>(kArmDims);
    const Eigen::Vector3d rel = tip - moved.lm3;
    if (std::abs(rel.x()) > 0.012) continue;  // the ends of the pass: coming down, lifting off
    worst = std::max(worst, std::hypot(rel.y(), rel.z() - 0.004));
    ++on_pass;
  }
  EXPECT_GT(on_pass, 100);
  EXPECT_LT(worst, 0.003) << "the laser passes follow the moved incision";
}

}  // namespace

namespace {

const TaskModel& learned() {
  static const TaskModel m = learn(demos(4));
  return m;
}

TEST(ModelFile, RoundTripsEveryNumber) {
  const auto& m = learned();
  const auto back = parse_task_model(task_model_yaml(m), "task.yaml", hubot::default_rig());
  ASSERT_EQ(back.surgemes.size(), m.surgemes.size());
  for (std::size_t k = 0; k < m.surgemes.size(); ++k) {
    const auto& a = m.surgemes[k];
    const auto& b = back.surgemes[k];
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.target[0], b.target[0]);
    EXPECT_EQ(a.start_target[1], b.start_target[1]);
    EXPECT_EQ(a.path, b.path);
    EXPECT_EQ(a.hmm.transition, b.hmm.transition);
    EXPECT_EQ(a.hmm.covariance.back(), b.hmm.covariance.back());
    EXPECT_EQ(a.position_covariance.back()[1], b.position_covariance.back()[1]);
  }
  const auto pa = guiding_path(m, m.demonstrated);
  const auto pb = guiding_path(back, back.demonstrated);
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(pa[10].x, pb[10].x);
}

std::string load_error(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) return "pattern not found: " + from;
  text.replace(pos, from.size(), to);
  try {
    parse_task_model(text, "task.yaml", hubot::default_rig());
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ModelFile, AModelSaysItsRigAndAnotherRigRefusesIt) {
  TaskModel m = learned();
  m.rig = "sim_raven";
  const std::string text = task_model_yaml(m);
  EXPECT_NE(text.find("rig: sim_raven"), std::string::npos);
  EXPECT_EQ(parse_task_model(text, "task.yaml", hubot::default_rig()).rig, "sim_raven");
  hubot::Rig other = hubot::simulated_rig();
  other.name = "raven_ii";
  try {
    (void)parse_task_model(text, "task.yaml", other);
    FAIL() << "taken on another rig";
  } catch (const DataError& e) {
    EXPECT_THAT(
        std::string(e.what()),
        ::testing::HasSubstr("rig: learned on the rig 'sim_raven', and this is 'raven_ii'"));
  }
}

TEST(ModelFile, LoadingNamesTheOffendingEntry) {
  const auto text = task_model_yaml(learned());
  EXPECT_THAT(load_error(text, "hubot_task_model: 1", "hubot_task_model: 7"),
              ::testing::HasSubstr("hubot_task_model: version 7 is not supported"));
  EXPECT_THAT(load_error(text, "label: MANUAL", "label: SOMETIMES"),
              ::testing::MatchesRegex("task.yaml:[0-9]+:[0-9]+: surgemes\\[1\\]\\.label: must be "
                                      "MANUAL or AUTOMATED, not 'SOMETIMES'"));
  EXPECT_THAT(load_error(text, "target: [lm2, none]", "target: [lm9, none]"),
              ::testing::HasSubstr("surgemes[0].target: 'lm9' is not a landmark"));
  EXPECT_THAT(load_error(text, "initial: [1,", "initial: [.nan,"),
              ::testing::HasSubstr("surgemes[0].hmm.initial: is not finite"));
  EXPECT_THAT(load_error("hubot_task_model: 1\n", "", ""),
              ::testing::HasSubstr("task.yaml:1:1: segmentation: missing 'segmentation'"));
  EXPECT_THAT(load_error("a: [", "", ""), ::testing::HasSubstr("YAML syntax error"));
}

TEST(ModelFile, NonPositiveDefiniteCovarianceIsRejected) {
  auto m = learned();
  m.surgemes[2].hmm.covariance[0](3, 3) = -1.0;
  try {
    parse_task_model(task_model_yaml(m), "task.yaml", hubot::default_rig());
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(
                              "surgemes[2].hmm.states[0].covariance: is not positive definite"));
  }
}

}  // namespace
