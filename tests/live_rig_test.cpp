// The rig on the wall clock through the hubot application, as on the rig: a second writer of the
// command topic and an impossible robot state refused live, and the two-host rig found through
// the discovery server. Each runs a whole graph in real time, so these tests hold the
// `realtime_rig` lock (tests/CMakeLists.txt): two such graphs at once on two cores miss their
// deadlines and prove nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/testing/harness.hpp"

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {}  // namespace

namespace {

/// The robot state's tips and the arbiter's modes and reasons in a recording of the rig.
struct RigRecording {
  std::vector<std::pair<std::uint64_t, std::array<double, 3>>>
      left_tip;  ///< log time, valid states only
  std::vector<std::pair<std::uint64_t, std::string>>
      reasons;  ///< log time, mode + reason when it changes
};

RigRecording read_rig_recording(const std::string& file) {
  RigRecording r;
  std::map<std::uint16_t, std::string> topics;
  hubot::bag::scan(
      file, {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
             [&](const hubot::bag::Message& m) {
               const std::string& topic = topics[m.channel_id];
               if (topic == "robot/measured_cp") {
                 const YAML::Node s = hubot::cdr::decode(
                     hubot::type_library(), "hubot::msg::RobotState", m.data.data(), m.data.size());
                 if (!s["valid"].as<bool>()) return;
                 const YAML::Node p = s["arms"][0]["tip"]["position"];
                 r.left_tip.push_back(
                     {m.log_time, {p["x"].as<double>(), p["y"].as<double>(), p["z"].as<double>()}});
               } else if (topic == "arbiter/state") {
                 const YAML::Node s =
                     hubot::cdr::decode(hubot::type_library(), "hubot::msg::ArbiterState",
                                        m.data.data(), m.data.size());
                 const std::string what =
                     s["mode"].as<std::string>() + ": " + s["reason"].as<std::string>();
                 if (r.reasons.empty() || r.reasons.back().second != what)
                   r.reasons.push_back({m.log_time, what});
               }
             }});
  return r;
}

TEST(CliRig, OnTheLiveRigASecondWriterAndAnImpossibleRobotStateAreRefused) {
  // The simulated rig on the wall clock, as on the rig; another process publishes absolute
  // targets on robot/servo_cp at 1 kHz for 1.5 s, toward a corner of the workspace. The
  // bridge refuses every one of them and counts them, the arbiter goes fully manual saying
  // why, and the left tool never goes near the corner.
  const std::string dir = temp_path("_intruder");
  ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + dir + "/demos").status, 0);
  ASSERT_EQ(run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml").status, 0);
  const std::string d = domain();
  Background rig(
      "launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
      "/sim_peg_transfer.yaml --arg CLOCK=wall --arg HUBOT_DOMAIN=" + d + " --arg model=" + dir +
      "/task.yaml --arg stop_when_done=false --arg record=" + dir + "/rig.mcap --duration 9");
  std::this_thread::sleep_for(std::chrono::seconds(4));
  // Each publisher waits for every subscriber of its topic in this graph (-w): a sample
  // written before a subscriber matches never reaches it.
  const auto pub = run("topic pub robot/servo_cp hubot::msg::RobotCommand --domain " + d +
                       " --qos command -w 2 --rate 1000 --count 1500 "
                       "'{kind: COMMAND_ABSOLUTE, arms: [{active: true, target: {position: {x: "
                       "0.12, y: -0.09, z: -0.19}, "
                       "orientation: {w: 1}}, grasp: 0}, {active: true, target: {position: {x: "
                       "0.12, y: -0.09, z: -0.19}, "
                       "orientation: {w: 1}}, grasp: 0}]}'");
  EXPECT_EQ(pub.status, 0) << pub.out;
  // Then a finite but impossible robot state (1e300 m, valid) from another process: the bridge
  // is robot/measured_cp's sole writer, so every reader refuses it before it is looked at,
  // counts it, and never uses it (the envelope's own refusal: Arbiter.AFiniteButImplausible...).
  const auto state = run(
      "topic pub robot/measured_cp hubot::msg::RobotState --domain " + d +
      " --qos sensor -w 7 --rate 1000 --count 500 "
      "'{valid: true, arms: [{tip: {position: {x: 1e300, y: 0, z: -0.1}, orientation: {w: 1}}}, "
      "{tip: {position: {x: 0, y: 0, z: -0.1}, orientation: {w: 1}}}]}'");
  EXPECT_EQ(state.status, 0) << state.out;
  // 9 s are too short to finish the task (the launch reports it, exit 1); nothing else fails.
  EXPECT_EQ(rig.wait(), 1) << rig.output();
  const std::string out = rig.output();
  const std::regex failure("FAILED: [^\n]*");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), failure);
       it != std::sregex_iterator(); ++it)
    EXPECT_EQ(it->str(),
              "FAILED: component 'surgeon': the simulated surgeon did not complete the task");
  std::smatch refused;
  // How many of the 1500 reach the bridge depends on the machine's load (keep-last-1 commands);
  // every one that does is refused.
  ASSERT_TRUE(std::regex_search(out, refused,
                                std::regex("robot/servo_cp refused \\(not its writer\\) ([0-9]+)")))
      << out;
  EXPECT_GT(std::stoul(refused[1]), 0u) << out;
  EXPECT_THAT(out, HasSubstr("robot/servo_cp: another writer: 'hubot topic pub (pid")) << out;
  std::smatch implausible;
  ASSERT_TRUE(std::regex_search(
      out, implausible, std::regex("robot/measured_cp refused \\(not its writer\\) ([0-9]+)")))
      << out;
  EXPECT_GT(std::stoul(implausible[1]), 0u) << out;
  EXPECT_THAT(out, HasSubstr("robot/measured_cp: another writer: 'hubot topic pub (pid")) << out;

  const RigRecording rec = read_rig_recording(dir + "/rig.mcap");
  bool alarmed = false;
  for (const auto& [t, what] : rec.reasons)
    alarmed =
        alarmed ||
        what.rfind("MODE_FULLY_MANUAL: second writer of robot/servo_cp: 'hubot topic pub (pid",
                   0) == 0;
  EXPECT_TRUE(alarmed) << "the arbiter never said why";
  ASSERT_GT(rec.left_tip.size(), 3000u);
  double nearest = 1e9;
  for (const auto& [t, p] : rec.left_tip)
    nearest = std::min(nearest, std::sqrt(std::pow(p[0] - 0.12, 2) + std::pow(p[1] + 0.09, 2) +
                                          std::pow(p[2] + 0.19, 2)));
  EXPECT_GT(nearest, 0.05) << "the left tool went toward the second writer's target";
}

}  // namespace

TEST(CliHosts, TheVisionHostOnThisMachineThroughLoopbackFindsTheConsoleThroughTheDiscoveryServer) {
  // Both parts on one machine, each told its host is at 127.0.0.1: the console's launch runs the
  // discovery server, and vision finds it there (no multicast: only through the server).
  const std::string graph = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_two_hosts.yaml";
  const std::string common =
      " --host-address console=127.0.0.1 --host-address vision=127.0.0.1 --arg "
      "discovery_server=console "
      "--arg HUBOT_DOMAIN=" +
      domain();
  const std::string rec = temp_path(".mcap");
  Background console("launch " + graph + common +
                     " --host console --only recorder --arg record=" + rec + " --duration 12");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  Background v("launch " + graph + common + " --host vision --duration 10");
  // A tool finds the graph through the same server (ROS_DISCOVERY_SERVER, as ROS 2 tools do).
  const auto echo = run("topic echo vision/landmarks --count 1 --timeout 5 --domain " + domain(),
                        "env ROS_DISCOVERY_SERVER=127.0.0.1:11811");
  EXPECT_EQ(echo.status, 0) << echo.out;
  EXPECT_THAT(echo.out, HasSubstr("frame_id: task"));
  // The running graph drawn as its processes tell it: the landmarks cross from vision to the
  // console's recorder.
  const auto dot =
      run("graph show --live --domain " + domain(), "env ROS_DISCOVERY_SERVER=127.0.0.1:11811");
  EXPECT_EQ(dot.status, 0) << dot.out;
  EXPECT_THAT(dot.out, HasSubstr("label=\"host: console\""));
  EXPECT_THAT(dot.out, HasSubstr("label=\"host: vision\""));
  EXPECT_THAT(dot.out, HasSubstr("\"t:vision/landmarks\" [shape=ellipse, "
                                 "label=\"vision/landmarks\\nhubot::msg::Landmarks\", color=red"));
  EXPECT_THAT(dot.out,
              HasSubstr("\"t:vision/landmarks\" -> \"c:sim_two_hosts/recorder\" [color=red];"));
  EXPECT_EQ(v.wait(), 0) << v.output();
  EXPECT_EQ(console.wait(), 0) << console.output();
  EXPECT_THAT(console.output(), HasSubstr("discovery server 0 listening on 127.0.0.1:11811"));
  EXPECT_THAT(console.output(),
              ContainsRegex("vision/landmarks \\| hubot::msg::Landmarks \\| [1-9][0-9]+ \\|"))
      << "the console's recorder heard vision's landmarks";
}
