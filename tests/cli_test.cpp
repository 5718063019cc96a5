// The hubot command line, run as a user runs it: exit codes, messages, and real DDS
// between separate processes (launch with two process groups, topic echo/pub/hz/list), and
// learning from demonstrations. The other commands: cli_bag_test.cpp (recordings),
// cli_rig_test.cpp (the simulated rig and trials), cli_files_test.cpp (what a command may read,
// replace or refuse), cli_launch_test.cpp (process groups, graphs, hosts, pedals).
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/input.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "cli_support.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/runtime/testing/harness.hpp"

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

namespace {

TEST(Cli, HelpOnEveryCommand) {
  for (const char* c : {"",          "component",     "component list", "component describe",
                        "graph",     "graph check",   "graph show",     "launch",
                        "topic",     "topic list",    "topic echo",     "topic hz",
                        "topic pub", "type",          "type list",      "type show",
                        "security",  "security init", "security check", "study",
                        "study run"}) {
    const auto r = run(std::string(c) + " --help");
    EXPECT_EQ(r.status, 0) << c;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << c;
  }
}

TEST(Cli, BadUsageExitsWithTwo) {
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("launch").status, 2);
  EXPECT_EQ(run("graph check x.yaml --arg novalue").status, 2);
}

TEST(Cli, ComponentListAndDescribe) {
  const auto list = run("component list");
  EXPECT_EQ(list.status, 0);
  EXPECT_THAT(list.out, HasSubstr("motion_generator"));
  EXPECT_THAT(list.out, HasSubstr("test_talker"));
  const auto d = run("component describe motion_monitor");
  EXPECT_EQ(d.status, 0);
  EXPECT_THAT(d.out, HasSubstr("in     robot/measured_cp"));
  EXPECT_THAT(d.out, HasSubstr("report_rate"));
  EXPECT_THAT(d.out, HasSubstr("[Hz] [0.1, 1000]"));
  // Which parameters are the graph's own: set once, under its section.
  const auto arbiter = run("component describe arbiter");
  EXPECT_THAT(arbiter.out,
              HasSubstr("robot motion per master motion (the graph's 'teleoperation:' section)"));
  EXPECT_THAT(arbiter.out, HasSubstr("(the graph's 'rig: FILE')"));
  const auto bad = run("component describe motion_monitr");
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.out, HasSubstr("unknown component type 'motion_monitr' (available: "));
}

TEST(Cli, GraphCheckPrintsOneLinePerProblem) {
  const auto ok = run("graph check " + kGraphs + "/good_include.yaml");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_THAT(ok.out, HasSubstr("ok: graph 'good_include', 5 components"));
  const auto bad = run("graph check " + kGraphs + "/mistyped_param.yaml");
  EXPECT_EQ(bad.status, 1);
  std::istringstream lines(bad.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_THAT(line, MatchesRegex(".*mistyped_param\\.yaml:[0-9]+:[0-9]+: parameter .*"));
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_EQ(run("graph check /no/such/graph.yaml").status, 1);
}

TEST(Cli, GraphShowIsValidDot) {
  const std::string dot = temp_path(".dot");
  ASSERT_EQ(run("graph show " + kGraphs + "/good_include.yaml -o " + dot).status, 0);
  EXPECT_EQ(std::system(("dot -Tsvg " + dot + " -o /dev/null").c_str()), 0);
}

TEST(Cli, LaunchRunsTheDemoOnTheSimulatedClock) {
  const auto r =
      run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml --duration 10");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("simulated clock, 10 s graph time"));
  EXPECT_THAT(
      r.out,
      MatchesRegex(
          "(.|\n)*monitor +motion_monitor +callbacks 10100 +errors 0 +published 100 (.|\n)*"));
}

TEST(Cli, LaunchStopsAllOrNothingAndNamesTheFailure) {
  const auto dir = temp_path("");
  std::ofstream(dir + ".yaml")
      << "graph: f\nclock: sim\nduration: 1\ncomponents:\n"
         "  - {name: ok, type: test_talker}\n"
         "  - {name: broken, type: test_faulty, params: {fail_in: constructor}}\n";
  const auto r = run("launch " + dir + ".yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("launch stopped: component 'broken' failed to start: the "
                               "constructor was told to fail"));
  std::ofstream(dir + "2.yaml")
      << "graph: f\nclock: sim\nduration: 1\ncomponents:\n"
         "  - {name: thrower, type: test_faulty, params: {fail_in: timer}}\n";
  const auto t = run("launch " + dir + "2.yaml");
  EXPECT_EQ(t.status, 1);
  EXPECT_THAT(t.out, HasSubstr("FAILED: component 'thrower' threw in timer tick"));
  EXPECT_EQ(run("launch " + dir + "2.yaml --only nobody").status, 2);
  EXPECT_EQ(run("launch " + dir + "2.yaml --host nowhere").status, 2);
}

TEST(Cli, TwoProcessGroupsExchangeSamplesOverDds) {
  const auto r =
      run("launch " + kGraphs + "/two_processes.yaml --duration 3 --arg TEST_DOMAIN=" + domain());
  EXPECT_EQ(r.status, 0) << r.out;
  // Each process prints its summary; the listener got the talker's samples from the other process.
  EXPECT_THAT(r.out, HasSubstr("process 'talker_proc'"));
  EXPECT_THAT(r.out, HasSubstr("process 'listener_proc'"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.out, m,
      std::regex("listener +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)")))
      << r.out;
  EXPECT_GT(std::stoi(m[1]), 100) << r.out;  // 200 Hz for ~3 s, minus discovery
  ASSERT_TRUE(std::regex_search(
      r.out, m,
      std::regex("monitor +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)")));
  EXPECT_GT(std::stoi(m[1]), 100) << r.out;
}

TEST(Cli, TwoLaunchesOfOneGraphSplitByOnly) {
  const std::string g = kGraphs + "/two_processes.yaml --arg TEST_DOMAIN=" + domain();
  Background listener("launch " + g + " --only listener --duration 4");
  const auto talker = run("launch " + g + " --only talker --duration 2");
  EXPECT_EQ(talker.status, 0) << talker.out;
  EXPECT_EQ(listener.wait(), 0);
  std::smatch m;
  const auto out = listener.output();
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex("listener +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)")))
      << out;
  EXPECT_GT(std::stoi(m[1]), 50) << out;
}

TEST(Cli, TopicEchoHzListOnALiveGraph) {
  const std::string d = domain();
  Background graph(
      "launch " + kGraphs +
      "/two_processes.yaml --only talker,listener --duration 20 --arg TEST_DOMAIN=" + d);
  const auto echo = run("topic echo chatter --count 3 --timeout 10 --domain " + d);
  EXPECT_EQ(echo.status, 0) << echo.out;
  EXPECT_THAT(echo.out, HasSubstr("seq: "));
  EXPECT_THAT(echo.out, HasSubstr("---"));
  const auto hz = run("topic hz echo --duration 3 --domain " + d);
  EXPECT_EQ(hz.status, 0) << hz.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(hz.out, m, std::regex("average rate: ([0-9.]+)"))) << hz.out;
  EXPECT_NEAR(std::stod(m[1]), 200.0, 60.0);
  const auto list = run("topic list -t --domain " + d);
  EXPECT_EQ(list.status, 0);
  EXPECT_THAT(list.out, HasSubstr("chatter [hubot::msg::PoseStamped]"));
  EXPECT_THAT(list.out, HasSubstr("echo [hubot::msg::PoseStamped]"));
  // The shell's completion of a topic name asks discovery.
  const auto completed = run("__complete topic echo --domain " + d + " ch");
  EXPECT_EQ(completed.status, 0);
  EXPECT_EQ(completed.out, "chatter\nchatter2\n");  // the graph's two topics that begin so
  const auto none = run("topic echo nobody_publishes_this --timeout 1 --domain " + d);
  EXPECT_EQ(none.status, 1);
  EXPECT_THAT(none.out, HasSubstr("no publisher of topic 'nobody_publishes_this'"));
}

// A loaded machine discovers slowly: completion waits for the graph to answer (up to a few
// seconds) rather than giving up after a fixed second with nothing. Here the graph starts only
// after the completion has begun to listen. One process (the listener reads chatter and
// chatter2): its endpoints are announced together, where two processes may start more than the
// completion's quiet second apart on a loaded machine.
TEST(Cli, TopicCompletionWaitsForASlowGraphToAnswer) {
  const std::string d = domain();
  Background completion("__complete topic echo --domain " + d + " ch");
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  Background graph("launch " + kGraphs +
                   "/two_processes.yaml --only listener --duration 10 --arg TEST_DOMAIN=" + d);
  EXPECT_EQ(completion.wait(), 0);
  EXPECT_EQ(completion.output(), "chatter\nchatter2\n");
}

TEST(Cli, TopicPubReachesTopicEcho) {
  const std::string d = domain();
  Background echo(
      "topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto pub =
      run("topic pub cli/pedals hubot::msg::Pedals '{takeover: true, header: {seq: 42, stamp: "
          "now}}' --domain " +
          d);
  EXPECT_EQ(pub.status, 0) << pub.out;
  EXPECT_EQ(echo.wait(), 0);
  const auto out = echo.output();
  EXPECT_THAT(out, HasSubstr("takeover: true"));
  EXPECT_THAT(out, HasSubstr("seq: 42"));
  EXPECT_THAT(out, HasSubstr("collaborate: false"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("stamp:\\s+sec: ([0-9]+)\\s+nsec: [0-9]+")))
      << out;
  EXPECT_GT(std::stoull(m[1]), 1700000000ULL);  // a real time, not 0
}

TEST(Cli, TopicPubWaitsForAsManySubscribersAsItIsTold) {
  // Volatile best-effort samples reach only the readers matched when they are written: with
  // -w 2 the second subscriber, which comes 2 s after the first, hears them too. A burst of
  // 0.4 s, not one sample: a subscriber matches the writer a moment after the writer matches it.
  const std::string d = domain();
  Background early(
      "topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  Background pub(
      "topic pub cli/pedals hubot::msg::Pedals '{takeover: true}' --qos sensor -w 2 --rate 50 "
      "--count 20 --domain " +
      d);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  Background late(
      "topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  EXPECT_EQ(pub.wait(), 0) << pub.output();
  EXPECT_THAT(pub.output(), HasSubstr("published 20 samples on 'cli/pedals'"));
  EXPECT_EQ(early.wait(), 0) << early.output();
  EXPECT_EQ(late.wait(), 0) << late.output();
  EXPECT_THAT(late.output(), HasSubstr("takeover: true"));
  // Told of more than there are, it publishes nothing and says so.
  const auto alone = run("topic pub cli/nobody hubot::msg::Pedals '{}' -w 1 --domain " + d);
  EXPECT_EQ(alone.status, 1);
  EXPECT_THAT(alone.out, HasSubstr("'cli/nobody': 0 of the 1 subscribers asked for (-w) matched "
                                   "within 10 s; nothing published"));
}

TEST(Cli, TopicPubRejectsBadValues) {
  const auto bad = run("topic pub x hubot::msg::Pedals '{takeover: maybe}'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("'maybe' is not a boolean (true or false) (field 'takeover')"));
  const auto syntax = run("topic pub x hubot::msg::Pedals '{takeover: [}'");
  EXPECT_EQ(syntax.status, 2);
  EXPECT_THAT(syntax.out, HasSubstr("YAML syntax error"));
  const auto type = run("topic pub x hubot::msg::Pedal '{}'");
  EXPECT_EQ(type.status, 2);
  EXPECT_THAT(type.out, HasSubstr("unknown type 'hubot::msg::Pedal'"));
}

TEST(Cli, TypeShowPrintsSelfContainedIdl) {
  const auto r = run("type show hubot::msg::RobotState");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("struct MessageHeader {"));
  EXPECT_THAT(r.out, HasSubstr("struct RobotState {"));
  EXPECT_EQ(r.out.find("#include"), std::string::npos);
}

}  // namespace

namespace {

TEST(CliLearn, GenerateLearnExport) {
  const std::string dir = temp_path("_demos");
  const auto gen = run("demo generate --count 4 --seed 3 -o " + dir);
  ASSERT_EQ(gen.status, 0) << gen.out;
  const std::string model = temp_path("_task.yaml");
  const auto learned =
      run("learn " + dir + "/peg_transfer_3.csv " + dir + "/peg_transfer_4.csv " + dir +
          "/peg_transfer_5.csv " + dir + "/peg_transfer_6.csv -o " + model + " --states 2..5");
  ASSERT_EQ(learned.status, 0) << learned.out;
  EXPECT_THAT(learned.out,
              HasSubstr("surgeme  label      targets      states    log-likelihood  time [s]"));
  EXPECT_THAT(learned.out, HasSubstr("MANUAL     lm2,-"));
  EXPECT_THAT(learned.out, HasSubstr("4 demonstrations -> " + model));
  const std::string lm = temp_path("_lm.yaml");
  std::ofstream(lm) << "lm2: [0.07, 0.05, -0.115]\nlm3: [0.04, -0.03, -0.12]\n";
  const std::string csv = temp_path("_path.csv");
  const auto exported = run("path export " + model + " --landmarks " + lm + " -o " + csv);
  ASSERT_EQ(exported.status, 0) << exported.out;
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_THAT(header,
              ::testing::StartsWith("i,surgeme,label,t,l_x,l_y,l_z,l_qx,l_qy,l_qz,l_qw,l_grasp,"
                                    "r_x,r_y,r_z,r_qx,r_qy,r_qz,r_qw,r_grasp"));
  int rows = 0, manual = 0;
  while (std::getline(in, line)) {
    ++rows;
    manual += line.find(",MANUAL,") != std::string::npos;
  }
  EXPECT_GT(rows, 200);
  EXPECT_GT(manual, 20);
}

TEST(CliLearn, WhatLearnWritesTheRigLoadsEvenFromLongDemonstrations) {
  // Three 3-minute demonstrations once made a model the launch refused ("more than 200000 YAML
  // nodes (aliases of aliases?)", though it has none). Three of 108 s: 223 000 nodes.
  const std::string dir = temp_path("_long");
  const auto gen = run("demo generate --count 3 --seed 2 --slower 7 -o " + dir);
  ASSERT_EQ(gen.status, 0) << gen.out;
  EXPECT_THAT(gen.out, HasSubstr("108.0 s"));
  const std::string model = temp_path("_long.yaml");
  const auto learned = run("learn " + dir + "/peg_transfer_2.csv " + dir + "/peg_transfer_3.csv " +
                           dir + "/peg_transfer_4.csv -o " + model);
  ASSERT_EQ(learned.status, 0) << learned.out;
  EXPECT_GT(std::filesystem::file_size(model), 4'000'000u);
  const auto exported = run("path export " + model + " -o " + temp_path("_long.csv"));
  EXPECT_EQ(exported.status, 0) << exported.out;
  EXPECT_THAT(exported.out, HasSubstr("path points ->"));
}

TEST(CliLearn, BadInputIsNamed) {
  const std::string bad = temp_path("_bad.csv");
  std::ofstream(bad) << "t,l_x\n0,1\n";
  const auto r = run("learn " + bad + " -o " + temp_path(".yaml"));
  EXPECT_EQ(r.status, 2) << "bad input";
  EXPECT_THAT(r.out, HasSubstr(bad + ":1: missing column(s): l_y"));
  EXPECT_EQ(run("learn " + bad + " -o x.yaml --states 5").status, 2);
  EXPECT_EQ(run("learn " + bad + " -o x.yaml --states 4..2").status, 2);
  const auto nomodel = run("path export /no/task.yaml -o " + temp_path(".csv"));
  EXPECT_EQ(nomodel.status, 2);
  EXPECT_THAT(nomodel.out, HasSubstr("/no/task.yaml: cannot read the model file"));
}

}  // namespace

namespace {

TEST(Cli, SimulatedGraphsOnOneDomainDoNotHearEachOther) {
  // Two simulated graphs at once on the same domain: each is a closed world, so each still
  // gives exactly its own counts (a bug once let one monitor count the other's samples).
  const std::string d = "--arg DURATION=100 --duration 100";
  Background other("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml " + d);
  const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml " + d);
  EXPECT_EQ(other.wait(), 0);
  for (const auto& out : {r.out, other.output()})
    EXPECT_THAT(
        out,
        MatchesRegex(
            "(.|\n)*monitor +motion_monitor +callbacks 101000 +errors 0 +published 1000 (.|\n)*"))
        << out;
}

}  // namespace
