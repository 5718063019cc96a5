// The whole learning pipeline on generated demonstrations.
#include <algorithm>
#include <chrono>

#include <gtest/gtest.h>

#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"

using namespace hubot::learning;

namespace {

std::vector<Demonstration> demos(int n, std::uint64_t first_seed = 1) {
  std::vector<Demonstration> out;
  for (int i = 0; i < n; ++i) {
    PegTransferOptions o;
    o.seed = first_seed + static_cast<std::uint64_t>(i);
    out.push_back(generate_peg_transfer(o).measured);
  }
  return out;
}

/// Per arm: distance of each path point to the nearest point of the reference motion [m].
std::vector<double> distances(const std::vector<GuidingPoint>& path, const Demonstration& ref, int arm) {
  std::vector<double> out;
  for (const auto& p : path) {
    const Eigen::Vector3d x = p.x.segment<3>(arm * kArmDims);
    double best = 1e9;
    for (Eigen::Index i = 0; i < ref.size(); ++i) best = std::min(best, (ref.tool(i, arm) - x).norm());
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
  }
  std::printf("learned %zu surgemes from 6 demonstrations in %.2f s\n", model.surgemes.size(), secs);
}

}  // namespace
