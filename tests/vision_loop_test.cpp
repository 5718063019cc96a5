// The loop closed on the simulated rig, as a user runs it: demonstrations done on the simulated
// rig with the simulated endoscope and vision tracking the markers, recorded, exported and
// learned; then a trial with both sites moved 2 cm: the guiding path follows the tracked sites,
// and the surgeon completes the task with Hubot.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>

#include "cli_run.hpp"
#include "trial_checks.hpp"

using ::testing::HasSubstr;

namespace {

// Without the 3-D scene, which is not what this test is about: four trials with the endoscope
// on the simulated clock are long enough on two cores beside the real-time tests.
const std::string kGraph =
    std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg scene=false";

TEST(VisionLoop, DemonstrationsSeenByTheEndoscopeTeachAPathThatFollowsMovedSites) {
  // Demonstrations: the simulated surgeon alone (Hubot off), three ways, the camera on.
  std::string demos;
  for (int seed : {11, 12, 13}) {
    const std::string rec = temp_path(".mcap"), csv = temp_path(".csv");
    Result r = run("launch " + kGraph + " --arg model= --arg hubot=false --arg seed=" +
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
  r = run("launch " + kGraph + " --arg model=" + model +
          " --arg 'site2=[0.05, 0.08, -0.12]' --arg 'site3=[0.05, -0.02, -0.12]'" +
          " --arg record=" + rec + " --arg report=" + report);
  ASSERT_EQ(r.status, 0) << r.out;
  const YAML::Node trial = YAML::LoadFile(report);
  EXPECT_TRUE(trial["completed"].as<bool>());
  EXPECT_TRUE(was_automated(trial)) << "Hubot guided and moved the tools";
  // The path published is the model's path on the true sites, within the tracking error.
  const PathError e = path_error(rec, model, site2, site3);
  ASSERT_GT(e.points, 0u) << "a path of the model's length";
  std::printf(
      "path on the tracked sites vs on the true sites: mean %.2f mm, max %.2f mm (%zu points per "
      "arm)\n",
      e.mean * 1000, e.worst * 1000, e.points);
  EXPECT_LT(e.worst, 0.003);
}

}  // namespace
