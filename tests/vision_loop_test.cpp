// The loop closed on the simulated rig, as a user runs it: demonstrations done on the simulated
// rig with the simulated endoscope and vision tracking the markers, recorded, exported and
// learned; then a trial with both sites moved 2 cm: the guiding path follows the tracked sites,
// and the surgeon completes the task with Hubot.
#include <fstream>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "cli_run.hpp"
#include "recorded.hpp"
#include "hubot/learning/task_model.hpp"

using ::testing::HasSubstr;

namespace {

const std::string kGraph = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml";

TEST(VisionLoop, DemonstrationsSeenByTheEndoscopeTeachAPathThatFollowsMovedSites) {
  // Demonstrations: the simulated surgeon alone (Hubot off), three ways, the camera on.
  std::string demos;
  for (int seed : {11, 12, 13}) {
    const std::string rec = temp_path(".mcap"), csv = temp_path(".csv");
    Result r = run("launch " + kGraph + " --arg model=" + temp_path("_none.yaml") + " --arg hubot=false --arg seed=" +
                   std::to_string(seed) + " --arg record=" + rec);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("marker 2 lost (frames)"));
    r = run("bag export " + rec + " --demo " + csv);
    ASSERT_EQ(r.status, 0) << r.out;
    demos += " " + csv;
  }
  const std::string model = temp_path("_task.yaml");
  Result r = run("learn" + demos + " -o " + model);
  ASSERT_EQ(r.status, 0) << r.out;
  // The trial: both sites 2 cm further along y than where they were demonstrated.
  const Eigen::Vector3d site2(0.05, 0.08, -0.12), site3(0.05, -0.02, -0.12);
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  r = run("launch " + kGraph + " --arg model=" + model + " --arg 'site2=[0.05, 0.08, -0.12]' --arg 'site3=[0.05, -0.02, -0.12]'" +
          " --arg record=" + rec + " --arg report=" + report);
  ASSERT_EQ(r.status, 0) << r.out;
  const YAML::Node trial = YAML::LoadFile(report);
  EXPECT_TRUE(trial["completed"].as<bool>());
  bool automated = false;
  for (const auto& m : trial["modes"]) automated = automated || m["mode"].as<std::string>() == "AUTOMATED";
  EXPECT_TRUE(automated) << "Hubot guided and moved the tools";
  // The path published is the model's path on the true sites, within the tracking error.
  const auto seen = recorded_path(rec);
  const auto truth = hubot::learning::guiding_path(hubot::learning::load_task_model(model), {site2, site3});
  ASSERT_EQ(seen[0].size(), truth.size());
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    for (int a = 0; a < 2; ++a) {
      const Eigen::Vector3d p = truth[i].x.segment<3>(a * hubot::learning::kArmDims);
      const double e = (seen[static_cast<std::size_t>(a)][i] - p).norm();
      worst = std::max(worst, e);
      sum += e;
    }
  const double mean = sum / static_cast<double>(2 * truth.size());
  std::printf("path on the tracked sites vs on the true sites: mean %.2f mm, max %.2f mm (%zu points per arm)\n", mean * 1000,
              worst * 1000, truth.size());
  EXPECT_LT(worst, 0.003);
}

}  // namespace
