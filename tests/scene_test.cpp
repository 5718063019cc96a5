// The 3-D scene as a user sees it: a trial with Hubot on the simulated rig is recorded, and the
// recording is read as Foxglove's panels read it (tests/npm/read_scene.mjs: the official MCAP
// reader, Foxglove's OMG IDL decoder, and the definitions `@foxglove/schemas` generates for each
// well-known schema). Screenshot-free: the frames, the entities and the images are checked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

using nlohmann::json;
using ::testing::Contains;
using ::testing::HasSubstr;

json read_scene(const std::string& mcap) {
  // Its own limit well inside the test's (300 s): a reader that hangs fails here, with what it
  // wrote.
  const std::string cmd = "timeout 120 node " HUBOT_READ_SCENE " " + mcap + " 2>&1";
  const std::string out = shell(cmd).out;
  const json j = json::parse(out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out.substr(0, 4000);
  return j.is_discarded() ? json::object() : j;
}

TEST(Scene, ARecordedTrialDrawsIn3DWithFoxglovesOwnDefinitions) {
  const std::string dir = temp_path("_scene");
  ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + dir + "/demos").status, 0);
  const auto learned = run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml");
  ASSERT_EQ(learned.status, 0) << learned.out;
  const std::string rec = dir + "/trial.mcap";
  const auto r = run("launch " HUBOT_LAUNCH_CONFIGS "/sim_peg_transfer.yaml --arg model=" + dir +
                     "/task.yaml --arg record=" + rec);
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_THAT(r.out, HasSubstr("the simulated surgeon completed the task"));

  const json s = read_scene(rec);
  ASSERT_TRUE(s.contains("channels")) << s.dump().substr(0, 2000);
  // Foxglove's panels know a schema by its name.
  const std::map<std::string, std::string> schema = {
      {"scene/transforms", "foxglove::FrameTransforms"},
      {"scene/entities", "foxglove::SceneUpdate"},
      {"scene/path", "foxglove::SceneUpdate"},
      {"scene/camera", "foxglove::CompressedImage"},
      {"scene/overlay", "foxglove::CompressedImage"}};
  for (const auto& [topic, name] : schema) {
    ASSERT_TRUE(s["channels"].contains(topic))
        << topic << " not recorded: " << s["channels"].dump();
    EXPECT_EQ(s["channels"][topic]["schema"], name) << topic;
    EXPECT_GT(s["channels"][topic]["count"].get<int>(), 0) << topic;
  }
  // Every scene message reads the same with Foxglove's definitions as with the recorded schema.
  EXPECT_TRUE(s["mismatches"].empty()) << s["mismatches"].dump();
  int scene_messages = 0;
  for (const auto& [topic, name] : schema)
    scene_messages += s["channels"][topic]["count"].get<int>();
  EXPECT_EQ(s["foxglove_decoded"].get<int>(), scene_messages);

  // The frames: the tools and the camera on the robot, the styluses on their masters.
  for (const char* f : {"task>tool_left", "task>tool_right", "task>left_camera", "task>touch_left",
                        "task>touch_right", "touch_left>stylus_left", "touch_right>stylus_right"})
    EXPECT_THAT(s["frames"], Contains(f)) << s["frames"].dump();
  // Each tool frame is where the recorded robot state put that tool.
  EXPECT_GT(s["tool_frames"].get<int>(), 500) << "tens a second over the whole trial (about 15 s)";
  EXPECT_EQ(s["tool_matched"], s["tool_frames"]);
  EXPECT_LT(s["tool_error_m"]["left"].get<double>(), 1e-9);
  EXPECT_LT(s["tool_error_m"]["right"].get<double>(), 1e-9);

  const json& e = s["entities"];
  for (const char* arm : {"left", "right"}) {
    const std::string a = arm;
    ASSERT_TRUE(e.contains("tool/" + a)) << e.dump();
    EXPECT_EQ(e["tool/" + a]["frame_id"], "tool_" + a);
    EXPECT_TRUE(e["tool/" + a]["frame_locked"].get<bool>());
    EXPECT_EQ(e["tool/" + a]["cylinders"], 1);
    EXPECT_EQ(e["tool/" + a]["cubes"], 2);
    // The current path point and its region.
    EXPECT_EQ(e["region/" + a]["spheres"], 2) << e["region/" + a].dump();
    // The guiding path, hundreds of points.
    EXPECT_EQ(e["path/" + a]["lines"], 1);
    EXPECT_GT(e["path/" + a]["max_points"].get<int>(), 100);
    ASSERT_TRUE(e.contains("force/" + a));
    EXPECT_EQ(e["force/" + a]["frame_id"], "touch_" + a);
  }
  // The guidance was drawn as a force on at least one master.
  EXPECT_GT(e["force/left"]["arrows"].get<int>() + e["force/right"]["arrows"].get<int>(), 0)
      << e.dump();
  // The four markers vision tracks, and the modes the trial went through.
  EXPECT_EQ(e["landmarks"]["spheres"], 4) << e["landmarks"].dump();
  EXPECT_THAT(e["mode"]["texts_seen"], Contains("HAPTIC GUIDANCE")) << e["mode"].dump();
  EXPECT_THAT(e["mode"]["texts_seen"], Contains("AUTOMATED")) << e["mode"].dump();

  // The endoscope's left image and the overlay, as JPEG.
  for (const char* topic : {"scene/camera", "scene/overlay"}) {
    ASSERT_TRUE(s["images"].contains(topic)) << s["images"].dump();
    EXPECT_EQ(s["images"][topic]["format"], "jpeg");
    EXPECT_TRUE(s["images"][topic]["jpeg"].get<bool>()) << topic;
  }
}

}  // namespace
