// The live view through the hubot application, read by Foxglove's own client (tests/npm/watch.mjs:
// @foxglove/ws-protocol, decoding with @foxglove/omgidl-serialization): `hubot view` on a domain
// and the view inside a launched graph; known values checked after decoding; a slow client.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "cli_run.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;

/// The official client: connects, subscribes to `topic` ("*": all), prints what it decoded.
json watch(int port, const std::string& topic, int count, const std::string& extra = "") {
  const std::string cmd =
      "timeout 60 node " HUBOT_FOXGLOVE_CLIENT " ws://127.0.0.1:" + std::to_string(port) + " '" +
      topic + "' " + std::to_string(count) + " " + extra + " 2>&1";
  const std::string out = shell(cmd).out;
  const json j = json::parse(out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out;
  return j.is_discarded() ? json::object() : j;
}

const json* channel(const json& got, const std::string& topic) {
  for (const auto& c : got["channels"])
    if (c["topic"] == topic) return &c;
  return nullptr;
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

TEST(LiveView, TheOfficialClientDecodesWhatAPublisherSends) {
  const int domain = hubot::testing::isolated_domain();
  const int port = 21000 + domain;
  const std::string d = std::to_string(domain);
  Background view("view --domain " + d + " --port " + std::to_string(port) + " --duration 40");
  Background pub(
      "topic pub robot/measured_cp RobotState '{header: {frame_id: task}, arms: [{tip: {position: "
      "{x: 0.01, "
      "y: 0.02, z: -0.03}, orientation: {w: 1}}, grasp: 0.5}, {tip: {position: {x: 0.04, y: -0.05, "
      "z: -0.06}, "
      "orientation: {w: 1}}, grasp: 0.25}], valid: true}' --rate 50 --count 1500 --domain " +
      d);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the view discovers the topic
  const json got = watch(port, "robot/measured_cp", 5);
  ASSERT_TRUE(got.contains("server")) << got.dump();
  EXPECT_THAT(got["server"]["capabilities"].dump(), HasSubstr("time"));
  const json* c = channel(got, "robot/measured_cp");
  ASSERT_NE(c, nullptr) << got.dump();
  EXPECT_EQ((*c)["encoding"], "cdr");
  EXPECT_EQ((*c)["schemaEncoding"], "omgidl");
  EXPECT_EQ((*c)["schemaName"], "hubot::msg::RobotState");
  ASSERT_EQ(got["messages"].size(), 5u) << got.dump();
  for (const auto& m : got["messages"]) {
    const json& v = m["value"];
    EXPECT_EQ(v["header"]["frame_id"], "task");
    EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["x"].get<double>(), 0.01);
    EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["z"].get<double>(), -0.03);
    EXPECT_DOUBLE_EQ(v["arms"][1]["tip"]["position"]["y"].get<double>(), -0.05);
    EXPECT_DOUBLE_EQ(v["arms"][1]["grasp"].get<double>(), 0.25);
    EXPECT_EQ(v["valid"], true);
  }
  // A tool on the domain has no graph, so no parameters; a set is refused with the reason.
  EXPECT_TRUE(got["parameters"].is_array()) << got.dump();
  EXPECT_EQ(got["parameters"].size(), 0u) << got.dump();
  view.stop();
  EXPECT_THAT(view.output(), HasSubstr("ws://127.0.0.1:" + std::to_string(port)));
}

TEST(LiveView, AGraphWithTheViewServesEveryTopicItsClockAndItsParameters) {
  const int domain = hubot::testing::isolated_domain();
  const int port = 21000 + domain;
  const std::string record = temp_path(".mcap");
  Background rig("launch " HUBOT_LAUNCH_CONFIGS
                 "/sim_peg_transfer.yaml --arg CLOCK=wall --arg HUBOT_DOMAIN=" +
                 std::to_string(domain) +
                 " --arg camera=false --arg model= --arg hubot=false --arg stop_when_done=false"
                 " --arg view=true --arg view_port=" +
                 std::to_string(port) + " --arg record=" + record +
                 " --arg raven_port=" + std::to_string(30000 + 2 * domain) +
                 " --arg state_port=" + std::to_string(30001 + 2 * domain) + " --duration 30");
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const std::int64_t before = wall_ns();
  const json got = watch(port, "robot/measured_cp", 50);
  const std::int64_t after = wall_ns();
  ASSERT_TRUE(got.contains("server")) << rig.output();
  EXPECT_THAT(got["server"]["metadata"]["graph_file"].get<std::string>(),
              HasSubstr("sim_peg_transfer.yaml"));
  for (const char* t : {"robot/measured_cp", "robot/servo_cp", "masters/measured_cp",
                        "arbiter/state", "masters/servo_cf"})
    EXPECT_NE(channel(got, t), nullptr) << t << " not advertised: " << got["channels"].dump();
  // The scene, under the names Foxglove's 3-D panel knows (docs/scene.md).
  for (const auto& [t, schema] :
       std::map<std::string, std::string>{{"scene/transforms", "foxglove::FrameTransforms"},
                                          {"scene/entities", "foxglove::SceneUpdate"}}) {
    const json* c = channel(got, t);
    ASSERT_NE(c, nullptr) << t << " not advertised: " << got["channels"].dump();
    EXPECT_EQ((*c)["schemaName"], schema);
    EXPECT_EQ((*c)["schemaEncoding"], "omgidl");
  }
  ASSERT_EQ(got["messages"].size(), 50u) << got.dump().substr(0, 2000);
  for (const auto& m : got["messages"]) {
    const json& v = m["value"];
    ASSERT_EQ(v["arms"].size(), 2u);
    EXPECT_EQ(v["valid"], true);
    // The simulated Raven starts its tools inside the workspace, a few centimetres below the base.
    EXPECT_LT(std::abs(v["arms"][0]["tip"]["position"]["z"].get<double>()), 0.5);
  }
  // The graph's time is the wall clock here; its parameters are typed as the graph resolved them.
  EXPECT_GT(got["times"].get<int>(), 0) << got.dump();
  const std::int64_t t = std::stoll(got["last_time"].get<std::string>());
  EXPECT_GT(t, before - 1'000'000'000);
  EXPECT_LT(t, after + 1'000'000'000);
  bool window = false;
  for (const auto& p : got["parameters"])
    if (p["name"] == "arbiter.window") {
      window = true;
      EXPECT_EQ(p["value"], 30) << p.dump();
    }
  EXPECT_TRUE(window) << got["parameters"].dump();
  rig.stop();
}

TEST(LiveView, ASlowClientLosesSamplesCountedWhileAnotherReadsOn) {
  const int domain = hubot::testing::isolated_domain();
  const int port = 21000 + domain;
  const std::string d = std::to_string(domain);
  const std::string record = temp_path(".mcap");
  Background rig("launch " HUBOT_LAUNCH_CONFIGS
                 "/sim_peg_transfer.yaml --arg CLOCK=wall --arg HUBOT_DOMAIN=" +
                 d +
                 " --arg camera=false --arg model= --arg hubot=false --arg stop_when_done=false "
                 "--arg record=" +
                 record + " --arg raven_port=" + std::to_string(30000 + 2 * domain) +
                 " --arg state_port=" + std::to_string(30001 + 2 * domain) + " --duration 40");
  // The tests run with HUBOT_LOG_LEVEL=warn; the view's closing count is an info line.
  Background view("view --domain " + d + " --port " + std::to_string(port) +
                      " --max-buffered-mb 0.2 --duration 30",
                  "env HUBOT_LOG_LEVEL=info");
  std::this_thread::sleep_for(std::chrono::seconds(4));
  auto slow =
      std::async(std::launch::async, [&] { return watch(port, "*", 0, "--stall 6 --for 12"); });
  auto fast = std::async(std::launch::async, [&] { return watch(port, "*", 0, "--for 12"); });
  const json s = slow.get(), f = fast.get();
  view.stop();
  const std::string out = view.output();
  // The client that reads on gets the 1 kHz robot state all along (12 s: thousands of samples).
  ASSERT_TRUE(f.contains("decoded")) << f.dump();
  EXPECT_GT(f["decoded"].value("robot/measured_cp", 0), 3000) << f.dump() << out;
  EXPECT_EQ(f["undecodable"], 0);
  // The one that stopped reading for 6 s lost samples, and every message it got is whole.
  ASSERT_TRUE(s.contains("decoded")) << s.dump();
  EXPECT_GT(s["decoded"].value("robot/measured_cp", 0), 0) << s.dump();
  EXPECT_LT(s["decoded"].value("robot/measured_cp", 0), f["decoded"].value("robot/measured_cp", 0))
      << s.dump();
  EXPECT_EQ(s["undecodable"], 0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m, std::regex("served 2 clients: ([0-9]+) samples sent, ([0-9]+) dropped")))
      << out;
  EXPECT_GT(std::stoull(m[2]), 0u) << out;
  rig.stop();
}

}  // namespace
