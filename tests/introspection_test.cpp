// A running graph inspected as a ROS 2 user would (docs/introspection.md): `hubot node list|info`,
// `hubot param list|get|set`, `hubot topic info -v|bw` and `hubot graph show --live`, against
// real launches on the wall clock.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <regex>
#include <thread>

#include "cli_support.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;

TEST(Introspection, TheNodesOfARunningGraphTheirPortsParametersAndTopics) {
  const std::string d = domain();
  Background graph("launch " + kGraphs +
                   "/two_processes.yaml --duration 120 --arg TEST_DOMAIN=" + d);
  // Both processes up: the monitor (listener_proc) echoes what the talker (talker_proc) says.
  ASSERT_EQ(run("topic echo echo2 --count 1 --timeout 20 --domain " + d).status, 0)
      << graph.output();
  const auto list = run("node list --domain " + d);
  ASSERT_EQ(list.status, 0) << list.out << graph.output();
  EXPECT_EQ(list.out, "two_processes/listener\ntwo_processes/monitor\ntwo_processes/talker\n");
  const auto verbose = run("node list -v --domain " + d);
  EXPECT_THAT(
      verbose.out,
      ContainsRegex("two_processes/talker  \\[test_talker\\]  process 'two_processes/talker_proc' "
                    "\\(pid [0-9]+\\) on host 'local'"));

  const auto info = run("node info talker --domain " + d);
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out, HasSubstr("type: test_talker"));
  EXPECT_THAT(
      info.out,
      ContainsRegex("state: running; callbacks [1-9][0-9]*, errors 0, published [1-9][0-9]*"));
  EXPECT_THAT(info.out, HasSubstr("publishers:\n    chatter: hubot::msg::PoseStamped  [default "
                                  "(reliable, volatile, keep_last 10)]"));
  EXPECT_THAT(info.out, HasSubstr("rate: 200 Hz  (double)"));
  const auto monitor = run("node info monitor --domain " + d);
  EXPECT_THAT(monitor.out, HasSubstr("subscribers:\n    echo: hubot::msg::PoseStamped"))
      << "the remapped topic";

  EXPECT_EQ(run("param get talker rate --domain " + d).out, "200\n");
  const auto params = run("param list talker --domain " + d);
  EXPECT_THAT(params.out, HasSubstr("rate\n"));
  const auto fixed = run("param set talker rate 100 --domain " + d);
  EXPECT_EQ(fixed.status, 1);
  EXPECT_THAT(fixed.out, HasSubstr("refused: parameter 'rate' of 'talker' is set at launch only "
                                   "(changeable while running: none)"));
  const auto nobody = run("node info nobody --domain " + d);
  EXPECT_EQ(nobody.status, 1);
  EXPECT_THAT(nobody.out, HasSubstr("no node 'nobody' runs on domain " + d +
                                    " (running: two_processes/listener"));
  const auto no_param = run("param get talker rte --domain " + d);
  EXPECT_EQ(no_param.status, 1);
  EXPECT_THAT(no_param.out, HasSubstr("has no parameter 'rte'"));

  // The topic from both ends: who writes it, who reads it, with which QoS, and that they match.
  const auto topic = run("topic info -v chatter --domain " + d);
  ASSERT_EQ(topic.status, 0) << topic.out;
  EXPECT_THAT(
      topic.out,
      HasSubstr("Type: hubot::msg::PoseStamped\nPublisher count: 1\nSubscription count: 1\n"));
  EXPECT_THAT(
      topic.out,
      HasSubstr("Publisher: two_processes/talker\n  participant: 'two_processes/talker_proc'"));
  EXPECT_THAT(topic.out, HasSubstr("QoS: reliable, volatile"));
  EXPECT_THAT(topic.out, HasSubstr("matched with two_processes/talker"));
  // The runtime's own topics are there for tools, not in what the graph records or shows.
  const auto bw = run("topic bw chatter --duration 2 --domain " + d);
  ASSERT_EQ(bw.status, 0) << bw.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      bw.out, m, std::regex("([0-9.]+) KB/s from ([0-9]+) messages\n\tMessage size mean: 84 B")))
      << bw.out;
  EXPECT_NEAR(std::stod(m[1]), 200 * 84 / 1000.0, 200 * 84 / 1000.0 * 0.35)
      << "200 Hz of 84-byte samples";

  const auto dot = run("graph show --live --domain " + d);
  ASSERT_EQ(dot.status, 0) << dot.out;
  EXPECT_THAT(dot.out, HasSubstr("label=\"host: local\""));
  EXPECT_THAT(dot.out, HasSubstr("\"c:two_processes/talker\" -> \"t:chatter\";"));
  EXPECT_THAT(dot.out, HasSubstr("\"t:chatter\" -> \"c:two_processes/listener\";"));
  EXPECT_THAT(dot.out, Not(HasSubstr("color=red"))) << "one host: nothing crosses";
}

TEST(Introspection, AGraphLaunchedWithIntrospectionOffTellsNothing) {
  // The switch the benchmark uses to measure what introspection costs (docs/performance.md).
  const std::string d = domain();
  Background graph("launch " + kGraphs +
                       "/two_processes.yaml --only talker --duration 60 --arg TEST_DOMAIN=" + d,
                   "env HUBOT_INTROSPECTION=0");
  ASSERT_EQ(run("topic echo chatter --count 1 --timeout 20 --domain " + d).status, 0)
      << graph.output();
  const auto list = run("node list --wait 2 --domain " + d);
  EXPECT_EQ(list.status, 1) << list.out;
  EXPECT_THAT(list.out, HasSubstr("no running graph answered on domain " + d));
  EXPECT_THAT(list.out, HasSubstr("unless launched with HUBOT_INTROSPECTION=0"));
}

TEST(Introspection, AReaderThatCannotMatchItsWriterIsNamedWithTheReason) {
  const std::string d = domain();
  // The listener asks for reliable samples; a best-effort publisher cannot give them.
  Background listener("launch " + kGraphs +
                      "/two_processes.yaml --only listener --duration 60 --arg TEST_DOMAIN=" + d);
  Background pub("topic pub chatter PoseStamped '{}' --qos sensor --rate 20 --count 400 --domain " +
                 d);
  const auto info = run("topic info -v chatter --domain " + d);
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out,
              ContainsRegex("incompatible with hubot topic pub \\(pid [0-9]+\\): .*reliab"));
}

// The run-time parameters on the simulated rig at wall clock: the arbiter's search
// window and the renderer's (named "masters" in the graph) maximum force change while the trial
// runs; what the spec refuses at launch is refused here too, with the reason.
TEST(Introspection, TheArbitersWindowAndTheRenderersMaximumForceChangeOnTheRunningRig) {
  const int dom = hubot::testing::isolated_domain();
  const std::string d = std::to_string(dom);
  Background rig("launch " HUBOT_LAUNCH_CONFIGS
                 "/sim_peg_transfer.yaml --arg CLOCK=wall --arg HUBOT_DOMAIN=" +
                 d +
                 " --arg camera=false --arg scene=false --arg model= --arg hubot=false --arg "
                 "stop_when_done=false"
                 " --arg record=" +
                 temp_path(".mcap") + " --arg raven_port=" + std::to_string(31000 + 2 * dom) +
                 " --arg state_port=" + std::to_string(31001 + 2 * dom) + " --duration 120");
  ASSERT_EQ(run("topic echo masters/servo_cf --count 1 --timeout 30 --domain " + d).status, 0)
      << "the rig runs\n"
      << rig.output();
  const auto before = run("param get arbiter window --domain " + d);
  ASSERT_EQ(before.status, 0) << before.out << rig.output();
  EXPECT_EQ(before.out, "30\n");
  const auto set = run("param set arbiter window 50 --domain " + d);
  EXPECT_EQ(set.status, 0) << set.out;
  EXPECT_THAT(set.out, HasSubstr("sim_peg_transfer/arbiter window = 50"));
  EXPECT_EQ(run("param get arbiter window --domain " + d).out, "50\n")
      << "told at once, not at the next second";
  const auto zero = run("param set arbiter window 0 --domain " + d);
  EXPECT_EQ(zero.status, 1);
  EXPECT_THAT(
      zero.out,
      HasSubstr(
          "refused: parameter 'window' of 'arbiter' is 0, outside the allowed range [1, 10000]"));
  const auto scale = run("param set arbiter scale 1 --domain " + d);
  EXPECT_EQ(scale.status, 1);
  EXPECT_THAT(scale.out,
              HasSubstr("the graph's own (its 'teleoperation:' section), set at launch only"));
  const auto force = run("param set masters max_force 1.0 --domain " + d);
  EXPECT_EQ(force.status, 0) << force.out;
  const auto too_much = run("param set masters max_force 4 --domain " + d);
  EXPECT_EQ(too_much.status, 1);
  EXPECT_THAT(too_much.out, HasSubstr("outside the allowed range [0, 3.3] N"));
  const auto info = run("node info masters --domain " + d);
  EXPECT_THAT(info.out, HasSubstr("max_force: 1 N  (double, changeable)"));
  const auto arbiter = run("node info arbiter --domain " + d);
  EXPECT_THAT(arbiter.out, HasSubstr("window: 50  (int, changeable)"));
  EXPECT_THAT(arbiter.out,
              HasSubstr("subscribers:\n    robot/measured_cp: hubot::msg::RobotState"));
}

}  // namespace
