// The hubot command line, run as a user runs it: exit codes, messages, and real DDS
// between separate processes (launch with two process groups, topic echo/pub/hz/list).
#include <fcntl.h>
#include <functional>
#include <linux/input.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <filesystem>
#include <functional>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hubot/bag/mcap.hpp"
#include "hubot/testing/harness.hpp"
#include "cli_run.hpp"

using ::testing::HasSubstr;
using ::testing::ContainsRegex;
using ::testing::MatchesRegex;
using ::testing::Not;

namespace {

const std::string kGraphs = HUBOT_TEST_GRAPHS;

/// A hubot command running in the background; stopped with SIGINT at the end.
std::string domain() { return std::to_string(hubot::testing::isolated_domain()); }

TEST(Cli, HelpOnEveryCommand) {
  for (const char* c :
       {"", "component", "component list", "component describe", "graph", "graph check",
        "graph show", "launch", "topic", "topic list", "topic echo", "topic hz", "topic pub",
        "type", "type list", "type show", "security", "security init", "security check", "study", "study run"}) {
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
  const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml --duration 10");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("simulated clock, 10 s graph time"));
  EXPECT_THAT(r.out, MatchesRegex("(.|\n)*monitor +motion_monitor +callbacks 10100 +errors 0 +published 100 (.|\n)*"));
}

TEST(Cli, LaunchStopsAllOrNothingAndNamesTheFailure) {
  const auto dir = temp_path("");
  std::ofstream(dir + ".yaml") << "graph: f\nclock: sim\nduration: 1\ncomponents:\n"
                                  "  - {name: ok, type: test_talker}\n"
                                  "  - {name: broken, type: test_faulty, params: {fail_in: constructor}}\n";
  const auto r = run("launch " + dir + ".yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("launch stopped: component 'broken' failed to start: the "
                               "constructor was told to fail"));
  std::ofstream(dir + "2.yaml") << "graph: f\nclock: sim\nduration: 1\ncomponents:\n"
                                   "  - {name: thrower, type: test_faulty, params: {fail_in: timer}}\n";
  const auto t = run("launch " + dir + "2.yaml");
  EXPECT_EQ(t.status, 1);
  EXPECT_THAT(t.out, HasSubstr("FAILED: component 'thrower' threw in timer tick"));
  EXPECT_EQ(run("launch " + dir + "2.yaml --only nobody").status, 2);
  EXPECT_EQ(run("launch " + dir + "2.yaml --host nowhere").status, 2);
}

TEST(Cli, TwoProcessGroupsExchangeSamplesOverDds) {
  const auto r = run("launch " + kGraphs + "/two_processes.yaml --duration 3 --arg TEST_DOMAIN=" +
                     domain());
  EXPECT_EQ(r.status, 0) << r.out;
  // Each process prints its summary; the listener got the talker's samples from the other process.
  EXPECT_THAT(r.out, HasSubstr("process 'talker_proc'"));
  EXPECT_THAT(r.out, HasSubstr("process 'listener_proc'"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("listener +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)")))
      << r.out;
  EXPECT_GT(std::stoi(m[1]), 100) << r.out;  // 200 Hz for ~3 s, minus discovery
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("monitor +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)")));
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
  ASSERT_TRUE(std::regex_search(out, m, std::regex("listener +test_listener +callbacks [0-9]+ +errors 0 +published ([0-9]+)"))) << out;
  EXPECT_GT(std::stoi(m[1]), 50) << out;
}

TEST(Cli, TopicEchoHzListOnALiveGraph) {
  const std::string d = domain();
  Background graph("launch " + kGraphs + "/two_processes.yaml --only talker,listener --duration 20 --arg TEST_DOMAIN=" + d);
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
  Background graph("launch " + kGraphs + "/two_processes.yaml --only listener --duration 10 --arg TEST_DOMAIN=" + d);
  EXPECT_EQ(completion.wait(), 0);
  EXPECT_EQ(completion.output(), "chatter\nchatter2\n");
}

TEST(Cli, TopicPubReachesTopicEcho) {
  const std::string d = domain();
  Background echo("topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto pub = run("topic pub cli/pedals hubot::msg::Pedals '{takeover: true, header: {seq: 42, stamp: now}}' --domain " + d);
  EXPECT_EQ(pub.status, 0) << pub.out;
  EXPECT_EQ(echo.wait(), 0);
  const auto out = echo.output();
  EXPECT_THAT(out, HasSubstr("takeover: true"));
  EXPECT_THAT(out, HasSubstr("seq: 42"));
  EXPECT_THAT(out, HasSubstr("collaborate: false"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("stamp:\\s+sec: ([0-9]+)\\s+nsec: [0-9]+"))) << out;
  EXPECT_GT(std::stoull(m[1]), 1700000000ULL);  // a real time, not 0
}

TEST(Cli, TopicPubWaitsForAsManySubscribersAsItIsTold) {
  // Volatile best-effort samples reach only the readers matched when they are written: with
  // -w 2 the second subscriber, which comes 2 s after the first, hears them too. A burst of
  // 0.4 s, not one sample: a subscriber matches the writer a moment after the writer matches it.
  const std::string d = domain();
  Background early("topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  Background pub("topic pub cli/pedals hubot::msg::Pedals '{takeover: true}' --qos sensor -w 2 --rate 50 --count 20 --domain " + d);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  Background late("topic echo cli/pedals --type hubot::msg::Pedals --count 1 --timeout 20 --domain " + d);
  EXPECT_EQ(pub.wait(), 0) << pub.output();
  EXPECT_THAT(pub.output(), HasSubstr("published 20 samples on 'cli/pedals'"));
  EXPECT_EQ(early.wait(), 0) << early.output();
  EXPECT_EQ(late.wait(), 0) << late.output();
  EXPECT_THAT(late.output(), HasSubstr("takeover: true"));
  // Told of more than there are, it publishes nothing and says so.
  const auto alone = run("topic pub cli/nobody hubot::msg::Pedals '{}' -w 1 --domain " + d);
  EXPECT_EQ(alone.status, 1);
  EXPECT_THAT(alone.out, HasSubstr("'cli/nobody': 0 of the 1 subscribers asked for (-w) matched within 10 s; nothing published"));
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
  const auto learned = run("learn " + dir + "/peg_transfer_3.csv " + dir + "/peg_transfer_4.csv " +
                           dir + "/peg_transfer_5.csv " + dir + "/peg_transfer_6.csv -o " + model +
                           " --states 2..5");
  ASSERT_EQ(learned.status, 0) << learned.out;
  EXPECT_THAT(learned.out, HasSubstr("surgeme  label      targets      states    log-likelihood  time [s]"));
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
  EXPECT_THAT(header, ::testing::StartsWith("i,surgeme,label,t,l_x,l_y,l_z,l_qx,l_qy,l_qz,l_qw,l_grasp,"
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
  const auto learned = run("learn " + dir + "/peg_transfer_2.csv " + dir + "/peg_transfer_3.csv " + dir +
                           "/peg_transfer_4.csv -o " + model);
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
    EXPECT_THAT(out, MatchesRegex("(.|\n)*monitor +motion_monitor +callbacks 101000 +errors 0 +published 1000 (.|\n)*")) << out;
}

}  // namespace

namespace {

/// Sequence numbers of every message in a recording (the file must be complete).
std::vector<std::uint32_t> sequences(const std::string& file) {
  std::vector<std::uint32_t> seq;
  hubot::bag::scan(file, {nullptr, nullptr, [&](const hubot::bag::Message& m) { seq.push_back(m.sequence); }});
  return seq;
}

TEST(CliBag, RecordFromAnotherProcessThenInfo) {
  const std::string d = domain(), out = temp_path(".mcap");
  Background graph("launch " + kGraphs + "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
  const auto rec = run("bag record chatter -o " + out + " --duration 2 --domain " + d);
  EXPECT_EQ(rec.status, 0) << rec.out;
  EXPECT_THAT(rec.out, MatchesRegex("(.|\n)*chatter \\| hubot::msg::PoseStamped \\| [0-9]+ \\| [0-9]+ \\| 0\n(.|\n)*"));
  const auto info = run("bag info " + out);
  EXPECT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out, HasSubstr("status:    complete"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info.out, m, std::regex("chatter \\| hubot::msg::PoseStamped \\| ([0-9]+) \\| ([0-9.]+)"))) << info.out;
  EXPECT_GT(std::stoi(m[1]), 100);
  EXPECT_NEAR(std::stod(m[2]), 200.0, 40.0);
  // What the talker sent while the recorder listened, every one of them.
  const auto seq = sequences(out);
  ASSERT_FALSE(seq.empty());
  for (std::size_t i = 1; i < seq.size(); ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << i;
}

TEST(CliBag, KilledRecorderLeavesAFileThatRecoverCompletes) {
  const std::string d = domain(), out = temp_path(".mcap"), fixed = temp_path(".mcap");
  Background graph("launch " + kGraphs + "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
  Background rec("bag record -a -o " + out + " --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));  // flushes a chunk every second
  rec.kill_hard();
  const auto info = run("bag info " + out);
  EXPECT_EQ(info.status, 1) << info.out;
  EXPECT_THAT(info.out, HasSubstr("status:    DAMAGED: offset "));
  std::uint64_t readable = 0;
  const auto scan = hubot::bag::scan(out, {nullptr, nullptr, [&](const hubot::bag::Message&) { ++readable; }}, false);
  EXPECT_FALSE(scan.complete);
  EXPECT_GT(readable, 200u);  // at least two seconds of 200 Hz in complete chunks

  const auto r = run("bag recover " + out + " -o " + fixed);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("recovered " + std::to_string(readable) + " messages"));
  const auto info2 = run("bag info " + fixed);
  EXPECT_EQ(info2.status, 0) << info2.out;
  // Every message before the last complete chunk, in order, none missing.
  const auto seq = sequences(fixed);
  ASSERT_EQ(seq.size(), readable);
  for (std::size_t i = 1; i < seq.size(); ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << i;
}

TEST(CliBag, BadInputIsNamed) {
  auto r = run("bag record -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("give the topics to record, -a for all, or -e REGEX"));
  r = run("bag record -e '(' -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("'(' is not a regular expression"));
  r = run("bag record -a -o /nonexistent/dir/x.mcap --duration 0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot create /nonexistent/dir/x.mcap: No such file or directory"));
  r = run("bag info " + kGraphs + "/two_processes.yaml");
  EXPECT_EQ(r.status, 2) << "bad input";
  EXPECT_THAT(r.out, HasSubstr("offset 0: not an MCAP file"));
  r = run("bag info /nonexistent.mcap");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot open /nonexistent.mcap"));
  const std::string t = temp_path(".txt");
  std::ofstream(t) << "not a recording";
  r = run("bag recover " + t + " -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("not an MCAP file"));
  // Every command that reads a recording: not there, a folder, not MCAP are bad input (2).
  for (const std::string command : {"recover", "migrate"}) {
    r = run("bag " + command + " /nonexistent.mcap -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr("/nonexistent.mcap: cannot read: No such file or directory")) << command;
    r = run("bag " + command + " " + kGraphs + " -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr(kGraphs + ": is a folder, not a file")) << command;
    r = run("bag " + command + " " + t + " -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr("not an MCAP file (no MCAP magic at the start)")) << command;
  }
  // A topic nobody publishes: recorded as nothing, and said.
  r = run("bag record nobody_publishes -o " + temp_path(".mcap") + " --duration 0.5 --domain " + domain());
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("topic 'nobody_publishes' was never seen"));
}

}  // namespace

#include "hubot/cdr.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/types.hpp"

namespace {

/// Writes a generated demonstration as the rig records it: robot/measured_cp and
/// vision/landmarks at each sample time (log time = the sample's time).
/// `retime` gives a message of sample i another log time.
hubot::learning::Demonstration write_demo_recording(
    const std::string& path, std::uint64_t seed,
    const std::function<std::uint64_t(Eigen::Index, std::uint64_t)>& retime = nullptr) {
  using namespace hubot;
  learning::PegTransferOptions o;
  o.seed = seed;
  const learning::Demonstration d = learning::generate_peg_transfer(o).measured;
  bag::WriterOptions wo;
  bag::McapWriter w(path, wo);
  const char* types[2] = {"hubot::msg::RobotState", "hubot::msg::Landmarks"};
  const std::uint16_t robot = w.add_channel(w.add_schema(types[0], "omgidl", find_type(types[0])->idl), "robot/measured_cp", "cdr");
  const std::uint16_t marks = w.add_channel(w.add_schema(types[1], "omgidl", find_type(types[1])->idl), "vision/landmarks", "cdr");
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    YAML::Node r;
    for (int arm = 0; arm < 2; ++arm) {
      const auto x = d.robot.row(i).segment<8>(arm * learning::kArmDims);
      YAML::Node a;
      a["tip"]["position"]["x"] = x(0);
      a["tip"]["position"]["y"] = x(1);
      a["tip"]["position"]["z"] = x(2);
      a["tip"]["orientation"]["x"] = x(3);
      a["tip"]["orientation"]["y"] = x(4);
      a["tip"]["orientation"]["z"] = x(5);
      a["tip"]["orientation"]["w"] = x(6);
      a["grasp"] = x(7);
      r["arms"].push_back(a);
    }
    r["valid"] = true;
    YAML::Node l;
    for (int m = 0; m < 4; ++m) {
      YAML::Node item;
      item["id"] = m;
      item["position"]["x"] = d.vision(i, 3 * m);
      item["position"]["y"] = d.vision(i, 3 * m + 1);
      item["position"]["z"] = d.vision(i, 3 * m + 2);
      item["confidence"] = 1.0;
      l["items"].push_back(item);
    }
    auto t = static_cast<std::uint64_t>(std::llround(d.t(i) * 1e9)) + 1'000'000'000u;
    if (retime) t = retime(i, t);
    const auto rb = cdr::encode(type_library(), types[0], r), lb = cdr::encode(type_library(), types[1], l);
    w.write({robot, static_cast<std::uint32_t>(i + 1), t, t, rb});
    w.write({marks, static_cast<std::uint32_t>(i + 1), t, t, lb});
  }
  w.close();
  return d;
}

TEST(CliBag, ExportsTheDemonstrationOfARecordingAndLearnsFromRecordings) {
  const std::string rec = temp_path(".mcap"), csv = temp_path(".csv");
  const auto d = write_demo_recording(rec, 3);
  const auto r = run("bag export " + rec + " --demo " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  // Each 20 ms tick sees the state as it was just before it: sample k holds demonstration
  // sample k - 1, and the first tick (nothing seen yet) makes none.
  const auto back = hubot::learning::read_csv(csv, hubot::default_rig());
  ASSERT_EQ(back.size(), d.size() - 1);
  for (Eigen::Index i = 0; i < back.size(); ++i) {
    ASSERT_NEAR(back.t(i), 0.02 * static_cast<double>(i + 1), 1e-9) << i;
    ASSERT_LT((back.robot.row(i) - d.robot.row(i)).cwiseAbs().maxCoeff(), 1e-12) << i;
    ASSERT_LT((back.vision.row(i) - d.vision.row(i)).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
  // hubot learn takes recordings as they are.
  std::vector<std::string> recs = {rec};
  for (std::uint64_t s = 4; s <= 6; ++s) {
    recs.push_back(temp_path(".mcap"));
    write_demo_recording(recs.back(), s);
  }
  std::string args;
  for (const auto& f : recs) args += " " + f;
  const std::string model = temp_path(".yaml");
  const auto l = run("learn" + args + " -o " + model);
  EXPECT_EQ(l.status, 0) << l.out;
  EXPECT_THAT(l.out, HasSubstr("4 demonstrations -> " + model));
  // The CSV export: one file per topic, flattened names.
  const std::string dir = temp_path("_csv");
  const auto e = run("bag export " + rec + " --csv " + dir);
  ASSERT_EQ(e.status, 0) << e.out;
  std::ifstream f(dir + "/robot.measured_cp.csv");
  std::string header;
  std::getline(f, header);
  EXPECT_THAT(header, HasSubstr("log_time_ns,publish_time_ns,sequence,header.stamp.sec_s,header.stamp.nsec_ns,header.seq"));
  EXPECT_THAT(header, HasSubstr("arms[1].tip.orientation.w,arms[1].grasp_rad,run_level,valid"));
  // Bad input: a recording without the topics.
  const auto bad = run("bag export " + rec + " --demo " + temp_path(".csv") + " --robot-topic nope");
  EXPECT_EQ(bad.status, 2) << "bad input";
  EXPECT_THAT(bad.out, HasSubstr("no topic 'nope' in the recording (topics: robot/measured_cp, vision/landmarks)"));
}

TEST(CliBag, EveryReaderOfARecordingRefusesALogTimeThatJumpsAndNoneSpins) {
  // One message at log time 0 among 2026's: learn and the demo export once sampled through 56
  // years at 50 Hz, as bag play refused to.
  const std::string rec = temp_path(".mcap");
  write_demo_recording(rec, 3, [](Eigen::Index i, std::uint64_t t) { return i == 0 ? 0 : t + 1'798'000'000'000'000'000u; });
  for (const std::string& command : {"bag export " + rec + " --demo " + temp_path(".csv"), "learn " + rec + " -o " + temp_path(".yaml")}) {
    const auto r = run(command);
    EXPECT_EQ(r.status, 2) << command << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr(rec + ": message 3 on 'robot/measured_cp': log time jumps forward from 0 to ")) << command;
  }
  // Log times that end at the clock's last nanosecond: the 50 Hz ticks once wrapped to 0 and
  // went round again for ever. Now the demonstration ends there.
  const std::string late = temp_path(".mcap"), csv = temp_path(".csv");
  hubot::learning::PegTransferOptions o;
  o.seed = 3;
  const auto same = hubot::learning::generate_peg_transfer(o).measured;
  const auto last = static_cast<std::uint64_t>(std::llround(same.t(same.size() - 1) * 1e9)) + 1'000'000'000u;
  const auto d = write_demo_recording(late, 3, [&](Eigen::Index, std::uint64_t t) { return ~std::uint64_t{0} - (last - t); });
  const auto r = run("bag export " + late + " --demo " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_GT(hubot::learning::read_csv(csv, hubot::default_rig()).size(), d.size() / 2);
}

}  // namespace

namespace {

/// A CSV file of `bag export` as rows of cells, the header first.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name << " not among the columns";
  return static_cast<std::size_t>(it - header.begin());
}

TEST(CliBag, ARecordingOfAnOlderHubotDecodesByItsOwnSchemasAndMigrates) {
  // Recorded before the header stamp became {sec, nsec} (tests/data/README.md): its schemas say
  // uint64 stamp_ns. Read by this build's definitions, the same 8 bytes would be a wrong stamp.
  const std::string old = std::string(HUBOT_TEST_DATA) + "/recorded_before_time_stamps.mcap";
  const std::string before = temp_path("_csv"), after = temp_path("_csv"), migrated = temp_path(".mcap");
  ASSERT_EQ(run("bag export " + old + " --csv " + before).status, 0);
  const auto a = read_csv(before + "/robot.measured_cp.csv");
  ASSERT_GT(a.size(), 200u);
  const std::size_t stamp = column(a[0], "header.stamp_ns"), log = column(a[0], "log_time_ns");
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_EQ(a[i][stamp], a[i][log]) << i;  // the simulated rig stamps at once

  // The player refuses it, naming the remedy: its bytes would reach readers as wrong stamps.
  const auto play = run("bag play " + old + " --domain " + domain());
  EXPECT_NE(play.status, 0) << play.out;
  EXPECT_THAT(play.out, HasSubstr("was recorded with an older definition of hubot::msg::"));
  EXPECT_THAT(play.out, HasSubstr("hubot bag migrate " + old + " -o NEW.mcap"));

  // Migrated: the same messages in this build's definitions, the stamp split, nothing else changed.
  const auto m = run("bag migrate " + old + " -o " + migrated);
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_THAT(m.out, ContainsRegex("1529 messages, 1529 brought to this build's definitions"));
  EXPECT_THAT(m.out, HasSubstr("hubot::msg::RobotState: 251"));
  ASSERT_EQ(run("bag export " + migrated + " --csv " + after).status, 0);
  const auto b = read_csv(after + "/robot.measured_cp.csv");
  ASSERT_EQ(b.size(), a.size());
  const std::size_t sec = column(b[0], "header.stamp.sec_s"), nsec = column(b[0], "header.stamp.nsec_ns");
  std::vector<std::size_t> same(a[0].size());  // each old column's place among the new ones
  for (std::size_t c = 0; c < a[0].size(); ++c) same[c] = c == stamp ? 0 : column(b[0], a[0][c]);
  for (std::size_t i = 1; i < b.size(); ++i) {
    ASSERT_EQ(std::stoull(b[i][sec]) * 1000000000ULL + std::stoull(b[i][nsec]), std::stoull(a[i][stamp])) << i;
    for (std::size_t c = 0; c < a[0].size(); ++c) {
      if (c == stamp) continue;
      ASSERT_EQ(b[i][same[c]], a[i][c]) << a[0][c] << " row " << i;
    }
  }
  const auto info = run("bag info " + migrated);
  EXPECT_THAT(info.out, HasSubstr("metadata 'hubot.graph'")) << "the recording's metadata is kept";
  // What is already current is copied as it is.
  const auto again = run("bag migrate " + migrated + " -o " + temp_path(".mcap"));
  EXPECT_THAT(again.out, HasSubstr("1529 messages, 0 brought to this build's definitions")) << again.out;
  // And the migrated recording plays.
  const auto replay = run("bag play " + migrated + " --domain " + domain());
  EXPECT_EQ(replay.status, 0) << replay.out;
}

TEST(CliBag, PlayReplaysARecordingOntoTheDomain) {
  const std::string d = domain(), rec = temp_path(".mcap");
  {
    Background graph("launch " + kGraphs + "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
    ASSERT_EQ(run("bag record chatter -o " + rec + " --duration 1.5 --domain " + d).status, 0);
  }
  Background echo("topic echo replayed --type hubot::msg::PoseStamped --count 20 --timeout 20 --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Looping, so that the echo hears it whatever discovery takes; stopped by the test.
  Background play("bag play " + rec + " --loop --remap chatter:=replayed --domain " + d);
  EXPECT_EQ(echo.wait(), 0) << echo.output();
  EXPECT_THAT(echo.output(), HasSubstr("position:"));
  EXPECT_EQ(play.stop(), 0) << play.output();
  const auto bad = run("bag play /nonexistent.mcap");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("cannot open /nonexistent.mcap"));
}

}  // namespace

namespace {

TEST(CliRaven, TheShippedBridgeAndSimulatedRavenGraphsTalkOverUdp) {
  // The two graphs as a user launches them, in two processes, on free ports; the launch
  // summaries show the link's counters.
  const std::string ports = "--arg command_port=36110 --arg state_port=36111";
  Background raven("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_raven.yaml " + ports + " --duration 3");
  const auto bridge = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                          "/raven_bridge.yaml --arg raven_port=36110 --arg state_port=36111 --duration 2");
  EXPECT_EQ(raven.wait(), 0) << raven.output();
  EXPECT_EQ(bridge.status, 0) << bridge.out;
  EXPECT_THAT(bridge.out, MatchesRegex("(.|\n)*counters: log lines dropped 0, robot/measured_cp dropped 0, sent [0-9]{4}, states [0-9]{3,4}, link losses 0, states missed 0,(.|\n)*")) << bridge.out;
  EXPECT_THAT(raven.output(), MatchesRegex("(.|\n)*counters: received [0-9]{4}, applied [0-9]{4}, states sent [0-9]{4}(.|\n)*")) << raven.output();
}

}  // namespace

namespace {

TEST(CliRig, ManualVersusHubotOnTheSimulatedRig) {
  // The main job end to end on the simulated clock (deterministic), as scripts/demo.sh runs it:
  // learn from generated demonstrations, then the same simulated surgeon fully manual and with
  // Hubot, on the demo's two seeds. The paper's effect: with Hubot the task is faster and each
  // hand travels at least 40 % less; every automated surgeme of the model runs.
  const std::string dir = temp_path("_rig");
  ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + dir + "/demos").status, 0);
  const auto learned = run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml");
  ASSERT_EQ(learned.status, 0) << learned.out;
  int automated_surgemes = 0;
  for (const auto& s : YAML::LoadFile(dir + "/task.yaml")["surgemes"]) automated_surgemes += s["label"].as<std::string>() == "AUTOMATED";
  ASSERT_EQ(automated_surgemes, 4);
  YAML::Node trial[2];
  for (const std::string seed : {"101", "100"}) {
    SCOPED_TRACE("seed " + seed);
    for (int on = 0; on < 2; ++on) {
      const std::string name = dir + (on ? "/hubot" : "/manual");
      const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir +
                         "/task.yaml --arg hubot=" + (on ? "true" : "false") + " --arg seed=" + seed + " --arg report=" + name +
                         ".yaml --arg record=" + name + ".mcap --arg overwrite=true");
      ASSERT_EQ(r.status, 0) << r.out;
      EXPECT_THAT(r.out, HasSubstr("stopped by component 'surgeon': the simulated surgeon completed the task"));
      // The default estimator of task progress: the forward algorithm over the CHMM states, on
      // every path taken (the camera's sites re-anchor it).
      std::smatch paths;
      ASSERT_TRUE(std::regex_search(r.out, paths, std::regex("guiding paths taken ([0-9]+), of them followed by the forward algorithm ([0-9]+)")));
      EXPECT_GE(std::stoi(paths[1]), 1);
      EXPECT_EQ(paths[1], paths[2]);
      trial[on] = YAML::LoadFile(name + ".yaml");
      EXPECT_TRUE(trial[on]["completed"].as<bool>());
    }
    EXPECT_LT(trial[1]["time_s"].as<double>(), trial[0]["time_s"].as<double>()) << "Hubot is faster";
    for (int arm = 0; arm < 2; ++arm)
      EXPECT_LE(trial[1]["master_distance_m"][arm].as<double>(), 0.6 * trial[0]["master_distance_m"][arm].as<double>())
          << "hand " << arm << ": at least 40 % less master motion";
    // Every automated surgeme ran: as many AUTOMATED periods as the model has.
    int automated = 0;
    for (const auto& m : trial[1]["modes"]) automated += m["mode"].as<std::string>() == "AUTOMATED";
    EXPECT_EQ(automated, automated_surgemes);
  }
  // All three modes occur with Hubot; only FULLY_MANUAL without.
  std::set<std::string> modes[2];
  for (int on = 0; on < 2; ++on)
    for (const auto& m : trial[on]["modes"]) modes[on].insert(m["mode"].as<std::string>());
  EXPECT_EQ(modes[1], (std::set<std::string>{"FULLY_MANUAL", "HAPTIC_GUIDANCE", "AUTOMATED"}));
  EXPECT_EQ(modes[0], (std::set<std::string>{"FULLY_MANUAL"}));
  // The guidance was felt: the recorded forces, never above the maximum.
  double most = 0;
  std::map<std::uint16_t, std::string> topics;
  hubot::bag::scan(dir + "/hubot.mcap",
                   {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
                    [&](const hubot::bag::Message& m) {
                      if (topics[m.channel_id] != "masters/servo_cf") return;
                      const YAML::Node f = hubot::cdr::decode(hubot::type_library(), "hubot::msg::HapticForce", m.data.data(), m.data.size());
                      for (int a = 0; a < 2; ++a) {
                        const double n = std::sqrt(std::pow(f["force"][a]["x"].as<double>(), 2) +
                                                   std::pow(f["force"][a]["y"].as<double>(), 2) +
                                                   std::pow(f["force"][a]["z"].as<double>(), 2));
                        most = std::max(most, n);
                      }
                    }});
  EXPECT_GT(most, 0.05) << "no guidance force was rendered";
  EXPECT_LE(most, 2.0 + 1e-9);
  const auto cmp = run("trial compare " + dir + "/manual.yaml " + dir + "/hubot.yaml");
  EXPECT_EQ(cmp.status, 0) << cmp.out;
  EXPECT_THAT(cmp.out, HasSubstr("mode timeline"));

  // The other estimator of task progress, the windowed search, on the same rig (seed 100): the
  // task done, faster than manual, every automated surgeme run.
  const auto windowed = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir +
                            "/task.yaml --arg hubot=true --arg progress=windowed --arg seed=100 --arg report=" + dir +
                            "/windowed.yaml --arg record=" + dir + "/windowed.mcap --arg overwrite=true");
  ASSERT_EQ(windowed.status, 0) << windowed.out;
  EXPECT_THAT(windowed.out, HasSubstr("of them followed by the forward algorithm 0"));
  const YAML::Node w = YAML::LoadFile(dir + "/windowed.yaml");
  EXPECT_TRUE(w["completed"].as<bool>());
  EXPECT_LT(w["time_s"].as<double>(), trial[0]["time_s"].as<double>()) << "Hubot with the windowed search is faster too";
  int automated = 0;
  for (const auto& m : w["modes"]) automated += m["mode"].as<std::string>() == "AUTOMATED";
  EXPECT_EQ(automated, automated_surgemes);
  // Both estimators side by side on the recorded manual trial.
  const auto progress = run("trial progress --model " + dir + "/task.yaml " + dir + "/manual.mcap");
  EXPECT_EQ(progress.status, 0) << progress.out;
  EXPECT_THAT(progress.out, HasSubstr("manual.mcap                windowed"));
  EXPECT_THAT(progress.out, HasSubstr("manual.mcap                forward"));
  EXPECT_THAT(progress.out, HasSubstr("median over 1 trials"));
}

TEST(Cli, TrialProgressNamesWhatItCannotRead) {
  const std::string dir = temp_path("_progress");
  std::filesystem::create_directories(dir);
  const auto no_model = run("trial progress --model " + dir + "/none.yaml " + dir + "/none.mcap");
  EXPECT_EQ(no_model.status, 2);
  EXPECT_THAT(no_model.out, HasSubstr("none.yaml"));
  ASSERT_EQ(run("demo generate --count 3 --seed 1 -o " + dir + "/demos").status, 0);
  ASSERT_EQ(run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml").status, 0);
  { std::ofstream(dir + "/not.mcap") << "not a recording"; }
  const auto bad = run("trial progress --model " + dir + "/task.yaml " + dir + "/not.mcap");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("not.mcap"));
  remove_scratch(dir);
}

TEST(CliRig, TheSurgeonTakesOverMidTrialAndStepsBack) {
  // The surgeon can always take over: a takeover pedal 6 s into a trial with Hubot gives
  // FULLY_MANUAL at once and no force while it lasts; collaborate 3 s later hands back to
  // Hubot, and the task is still completed.
  const std::string dir = temp_path("_takeover");
  ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + dir + "/demos").status, 0);
  ASSERT_EQ(run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml").status, 0);
  const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir +
                     "/task.yaml --arg takeover_at=6 --arg report=" + dir + "/trial.yaml --arg record=" + dir + "/trial.mcap");
  ASSERT_EQ(r.status, 0) << r.out;
  const YAML::Node trial = YAML::LoadFile(dir + "/trial.yaml");
  EXPECT_TRUE(trial["completed"].as<bool>());
  double manual_from = -1, manual_to = -1;
  for (const auto& m : trial["modes"]) {
    const double t = m["t"].as<double>();
    if (manual_from < 0 && t > 1 && m["mode"].as<std::string>() == "FULLY_MANUAL") manual_from = t;
    else if (manual_from > 0 && manual_to < 0) manual_to = t;
  }
  EXPECT_NEAR(manual_from, 6.0, 0.012) << "takeover within a pedal sample (10 ms) and one cycle";
  EXPECT_NEAR(manual_to, 9.0, 0.012) << "collaboration again when the surgeon asks";
  // In the recording: once the arbiter has been FULLY_MANUAL for longer than the force ramp
  // takes (2 N at 40 N/s: 50 ms), every force on the masters is zero until it leaves that mode.
  // A force logged in the very millisecond the mode changes back belongs to the new mode (the
  // recorder may write it before the arbiter state of that millisecond), so the periods end
  // before their last millisecond.
  std::map<std::uint16_t, std::string> topics;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> manual_periods;  // [begin, end) log times
  std::vector<std::pair<std::uint64_t, std::array<double, 6>>> forces;
  bool manual = true;
  hubot::bag::scan(dir + "/trial.mcap",
                   {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
                    [&](const hubot::bag::Message& m) {
                      const std::string& topic = topics[m.channel_id];
                      if (topic == "arbiter/state") {
                        const YAML::Node s = hubot::cdr::decode(hubot::type_library(), "hubot::msg::ArbiterState", m.data.data(), m.data.size());
                        const bool now_manual = s["mode"].as<std::string>() == "MODE_FULLY_MANUAL";
                        if (now_manual && !manual) manual_periods.push_back({m.log_time, UINT64_MAX});
                        if (!now_manual && manual && !manual_periods.empty()) manual_periods.back().second = m.log_time;
                        manual = now_manual;
                      } else if (topic == "masters/servo_cf") {
                        const YAML::Node f = hubot::cdr::decode(hubot::type_library(), "hubot::msg::HapticForce", m.data.data(), m.data.size());
                        std::array<double, 6> v{};
                        for (int a = 0; a < 2; ++a)
                          for (int c = 0; c < 3; ++c) v[static_cast<std::size_t>(3 * a + c)] = f["force"][a][std::string(1, "xyz"[c])].as<double>();
                        forces.push_back({m.log_time, v});
                      }
                    }});
  int checked = 0, nonzero = 0;
  std::ostringstream seen;
  for (const auto& [t, v] : forces)
    for (const auto& [begin, end] : manual_periods) {
      if (t <= begin + 60000000 || t + 1000000 > end) continue;
      ++checked;
      for (std::size_t k = 0; k < v.size(); ++k)
        if (v[k] != 0.0 && ++nonzero <= 5)
          seen << "\n  " << (t - begin) / 1000 << " us into fully manual: component " << k << " = " << v[k] << " N";
    }
  EXPECT_GT(checked, 2000) << "about 3 s of fully manual work at 1 kHz";
  EXPECT_EQ(nonzero, 0) << seen.str();

  // Beyond the paper: stepping back. Pressed 3.5 s in (haptic guidance in the second surgeme, the
  // left tool at the object), the path index goes back to the start of the first surgeme at
  // once. That phase is automated, but a tool is within the safety distance of site 2: the
  // arbiter stays in guidance (automation only while nothing interacts), the tracker finds the
  // tools again where they are, and the task is still completed, every automated surgeme after.
  const auto b = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir +
                     "/task.yaml --arg step_back_at=3.5 --arg report=" + dir + "/back.yaml --arg record=" + dir + "/back.mcap");
  ASSERT_EQ(b.status, 0) << b.out;
  const YAML::Node back = YAML::LoadFile(dir + "/back.yaml");
  EXPECT_TRUE(back["completed"].as<bool>());
  int automated_after = 0;
  for (const auto& m : back["modes"]) automated_after += m["t"].as<double>() > 3.5 && m["mode"].as<std::string>() == "AUTOMATED";
  EXPECT_EQ(automated_after, 3) << "the hand-over's, the placing's and the way home";
  std::uint32_t highest = 0, lowest_after = 0;
  bool went_back = false;
  double stepped_s = -1, automated_s = -1, first_s = -1;
  std::map<std::uint16_t, std::string> channels;
  hubot::bag::scan(dir + "/back.mcap",
                   {nullptr, [&](const hubot::bag::Channel& c) { channels[c.id] = c.topic; },
                    [&](const hubot::bag::Message& m) {
                      if (channels[m.channel_id] != "arbiter/state") return;
                      const YAML::Node st = hubot::cdr::decode(hubot::type_library(), "hubot::msg::ArbiterState", m.data.data(), m.data.size());
                      const double t = static_cast<double>(m.log_time) * 1e-9;
                      if (first_s < 0) first_s = t;
                      if (stepped_s < 0 && st["reason"].as<std::string>() == "stepped back to the previous phase") stepped_s = t;
                      if (stepped_s > 0 && automated_s < 0 && st["mode"].as<std::string>() == "MODE_AUTOMATED") automated_s = t;
                      const auto i = st["arms"][0]["path_index"].as<std::uint32_t>();
                      if (!went_back && i + 10 < highest) {
                        went_back = true;
                        lowest_after = i;
                      }
                      highest = std::max(highest, i);
                    }});
  ASSERT_GT(stepped_s, 0) << "no step back";
  // (The trial's clock starts with the first states, a few ms after the first arbiter state.)
  EXPECT_NEAR(stepped_s - first_s, 3.5, 0.05) << "stepped back within a pedal sample and one cycle";
  EXPECT_GT(automated_s - stepped_s, 0.2) << "not automated with a tool at the object";
  EXPECT_TRUE(went_back) << "the path index never went back (highest " << highest << ")";
  EXPECT_LT(lowest_after, 10u) << "back to the start of the first surgeme";
}

}  // namespace


namespace {

/// Writes `text` to `dir/name` and returns the path.
std::string write_text(const std::string& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir + "/" + name) << text;
  return dir + "/" + name;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliFiles, OverwriteReplacesFilesOnlyInAFolderTheCommandMade) {
  // A command that names the files it writes into a folder (demo generate, bag export --csv,
  // vision simulated-endoscope) replaces them with --overwrite only in a folder it made itself:
  // in another folder a file of the same name is someone else's.
  const std::string dir = temp_path("_folders");
  const std::string theirs = dir + "/theirs";
  std::filesystem::create_directories(theirs);
  for (const char* name : {"peg_transfer_1.csv", "stereo.yaml", "robot.measured_cp.csv"})
    std::ofstream(theirs + "/" + name) << "someone else's";
  // demo generate: refused in theirs, replaces in its own.
  auto r = run("demo generate --count 1 --seed 1 --overwrite -o " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("was not made by hubot demo generate"));
  EXPECT_EQ(file_text(theirs + "/peg_transfer_1.csv"), "someone else's");
  ASSERT_EQ(run("demo generate --count 1 --seed 1 -o " + dir + "/demos").status, 0);
  EXPECT_EQ(run("demo generate --count 1 --seed 1 --overwrite -o " + dir + "/demos").status, 0) << "its own folder";
  // vision simulated-endoscope: the same.
  r = run("vision simulated-endoscope --overwrite -o " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(theirs + "/stereo.yaml"), "someone else's");
  ASSERT_EQ(run("vision simulated-endoscope -o " + dir + "/truth").status, 0);
  EXPECT_EQ(run("vision simulated-endoscope --overwrite -o " + dir + "/truth").status, 0);
  // bag export --csv: the same, on a recording of one second of the rig.
  ASSERT_EQ(run("learn " + dir + "/demos/peg_transfer_1.csv -o " + dir + "/task.yaml").status, 0);
  const std::string bag = dir + "/rig.mcap";
  run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir + "/task.yaml --arg record=" + bag +
      " --arg camera=false --arg scene=false --duration 1");  // cut at 1 s: "did not complete", and recorded
  ASSERT_TRUE(std::filesystem::exists(bag));
  r = run("bag export " + bag + " --csv " + theirs + " --overwrite");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("was not made by hubot bag export"));
  EXPECT_EQ(file_text(theirs + "/robot.measured_cp.csv"), "someone else's");
  ASSERT_EQ(run("bag export " + bag + " --csv " + dir + "/csv").status, 0);
  EXPECT_EQ(run("bag export " + bag + " --csv " + dir + "/csv --overwrite").status, 0);
  // Without --overwrite, new files go into any folder; existing ones are refused one by one.
  r = run("bag export " + bag + " --csv " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("robot.measured_cp.csv: exists"));
  remove_scratch(dir);
}

TEST(CliFiles, NoCommandDestroysAFile) {
  // Once: `learn demo1.csv -o demo1.csv` replaced the demonstration with the model, `path export
  // t.yaml -o t.yaml` replaced the model, `bag record -a -o existing.mcap` replaced a recording
  // with an empty file; all exited 0.
  const std::string dir = temp_path("_files");
  ASSERT_EQ(run("demo generate --count 3 --seed 1 -o " + dir).status, 0);
  const std::string demo = dir + "/peg_transfer_1.csv", model = dir + "/task.yaml";
  const std::string demo_text = file_text(demo);
  auto r = run("learn " + dir + "/peg_transfer_*.csv -o " + demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(demo + ": is also an input"));
  EXPECT_EQ(file_text(demo), demo_text);
  ASSERT_EQ(run("learn " + dir + "/peg_transfer_*.csv -o " + model).status, 0);
  const std::string model_text = file_text(model);
  r = run("learn " + dir + "/peg_transfer_*.csv -o " + model);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(model + ": exists; give --overwrite to replace it"));
  r = run("path export " + model + " -o " + model + " --overwrite");
  EXPECT_EQ(r.status, 2) << "an input is refused even with --overwrite: " << r.out;
  EXPECT_EQ(file_text(model), model_text);
  // --overwrite replaces; what was there stays until the new file is complete.
  ASSERT_EQ(run("path export " + model + " -o " + dir + "/path.csv").status, 0);
  EXPECT_EQ(run("path export " + model + " -o " + dir + "/path.csv").status, 2);
  EXPECT_EQ(run("path export " + model + " -o " + dir + "/path.csv --overwrite").status, 0);
  r = run("demo generate --count 3 --seed 1 -o " + dir);
  EXPECT_EQ(r.status, 2) << r.out;

  // A recording: refused, recover into itself refused, export into an existing file refused.
  const std::string bag = dir + "/existing.mcap";
  {
    std::ofstream(bag) << "not empty";
  }
  r = run("bag record -a -o " + bag + " --duration 1 --domain " + domain());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(bag + ": exists; give --overwrite to replace it"));
  EXPECT_EQ(file_text(bag), "not empty");
  r = run("bag recover " + bag + " -o " + bag + " --overwrite");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(bag), "not empty");
  r = run("bag export " + bag + " --demo " + demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(demo), demo_text);
  // The recorder of a launched graph refuses an existing output the same way.
  r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + model +
          " --arg record=" + bag + " --duration 1");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(bag + ": exists; give overwrite: true"));
  EXPECT_EQ(file_text(bag), "not empty");
  // No temporary file is left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace

namespace {

TEST(CliFiles, InputsAreRegularFilesOfBoundedSizeAndYamlIsPlain) {
  // Once: a 513-byte alias bomb in a graph's params used 10 GB and ran on past 60 s;
  // `include: /dev/zero`, `graph check /dev/zero` and `learn /dev/zero` read without limit.
  const std::string dir = temp_path("_inputs");
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) { return write_text(dir, name, text); };
  std::string bomb = "graph: bomb\ncomponents:\n  - name: m\n    type: motion_generator\n    params:\n      a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i < 9; ++i) {
    bomb += "      a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
    bomb += "]\n";
  }
  auto r = run("graph check " + write("bomb.yaml", bomb));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("expands to more than 200000 YAML nodes"));

  r = run("graph check " + write("zero.yaml", "graph: z\ncomponents:\n  - include: /dev/zero\n"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("zero.yaml:3:14: cannot include: /dev/zero: is not a regular file"));
  r = run("graph check " + write("folder.yaml", "graph: z\ncomponents:\n  - include: " + dir + "\n"));
  EXPECT_THAT(r.out, HasSubstr("folder.yaml:3:14: cannot include: " + dir + ": is a folder")) << r.out;
  r = run("graph check /dev/zero");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/zero: cannot read the graph file: is not a regular file"));
  r = run("learn /dev/zero -o " + dir + "/m.yaml");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/zero: is not a regular file"));
  r = run("path export /dev/urandom -o " + dir + "/p.csv");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/urandom: is not a regular file"));

  // Includes nested deeper than 16.
  for (int i = 0; i < 20; ++i)
    write("deep" + std::to_string(i) + ".yaml",
          i == 19 ? "components: []\n" : "components:\n  - include: deep" + std::to_string(i + 1) + ".yaml\n");
  write("deep.yaml", "graph: deep\ncomponents:\n  - include: deep0.yaml\n");
  r = run("graph check " + dir + "/deep.yaml");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("includes nested deeper than 16"));

  // Plain YAML only: a key twice, a second document, a tag.
  const std::string base = "graph: g\ncomponents:\n  - name: m\n    type: motion_generator\n";
  // Deep nesting: said so, not "bad file".
  r = run("graph check " + write("deep.yaml", "graph: g\ncomponents: " + std::string(5000, '[') + std::string(5000, ']') + "\n"));
  EXPECT_THAT(r.out, HasSubstr("deep.yaml:2:77: YAML nested deeper than 64 levels")) << r.out;
  r = run("graph check " + write("twice.yaml", base + "    params: {rate: 10, rate: 20}\n"));
  EXPECT_THAT(r.out, HasSubstr("twice.yaml:5:24: key 'rate' is given twice")) << r.out;
  r = run("graph check " + write("docs.yaml", base + "---\ngraph: other\n"));
  EXPECT_THAT(r.out, HasSubstr("docs.yaml:5:1: a second YAML document")) << r.out;
  r = run("graph check " + write("tag.yaml", base + "    params: {rate: !!python/object:os.system 10}\n"));
  EXPECT_THAT(r.out, HasSubstr("YAML tag 'tag:yaml.org,2002:python/object:os.system' is not allowed")) << r.out;
  r = run("graph check " + write("binary.yaml", base + "    params: {rate: !!binary aGVsbG8=}\n"));
  EXPECT_THAT(r.out, HasSubstr("is not allowed")) << r.out;
}

}  // namespace

namespace {

std::vector<pid_t> children_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  std::vector<pid_t> out;
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

bool gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';  // a zombie has ended
}

TEST(CliLaunch, ProcessGroupsDieWithTheirLaunchEvenAfterKillNine) {
  // Once: after `kill -9` of a multi-process launch its groups ran on, adopted by init.
  Background launch("launch " + kGraphs + "/two_processes.yaml --duration 60 --arg TEST_DOMAIN=" + domain());
  std::vector<pid_t> children;
  for (int i = 0; i < 100 && children.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    children = children_of(launch.pid());
  }
  ASSERT_EQ(children.size(), 2u) << "two process groups expected";
  launch.kill_hard();
  bool all_gone = false;
  for (int i = 0; i < 100 && !all_gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    all_gone = std::all_of(children.begin(), children.end(), gone);
  }
  EXPECT_TRUE(all_gone) << "a process group outlived its launch";
  for (pid_t c : children)
    if (!gone(c)) kill(c, SIGKILL);
}

}  // namespace

namespace {

/// `text` with its `line`-th line (1-based) passed through `edit`.
std::string with_line(const std::string& text, int line, const std::function<std::string(std::string)>& edit) {
  std::istringstream in(text);
  std::string out, l;
  for (int i = 1; std::getline(in, l); ++i) out += (i == line ? edit(l) : l) + "\n";
  return out;
}

/// Replaces the `column`-th comma-separated field (0-based) of a CSV line.
std::string field(std::string line, int column, const std::string& value) {
  std::size_t b = 0;
  for (int c = 0; c < column; ++c) b = line.find(',', b) + 1;
  const std::size_t e = line.find(',', b);
  return line.replace(b, e == std::string::npos ? std::string::npos : e - b, value);
}

TEST(CliLearn, ModelsAndDemonstrationsThatMakeNoPhysicalSenseAreRefused) {
  const std::string dir = temp_path("_physics");
  ASSERT_EQ(run("demo generate --count 4 --seed 1 -o " + dir).status, 0);
  const std::string demo = file_text(dir + "/peg_transfer_1.csv");
  auto learn_from = [&](const std::string& text) {
    const std::string f = temp_path(".csv");
    std::ofstream(f) << text;
    return run("learn " + f + " " + dir + "/peg_transfer_2.csv -o " + temp_path(".yaml"));
  };
  // Columns: t, l_x, l_y, l_z, l_qx, l_qy, l_qz, l_qw, l_grasp, r_...
  struct Case {
    std::string what, expect;
    std::function<std::string(std::string)> edit;
    int line;
  };
  const std::vector<Case> cases = {
      {"a 1e6 s gap", "s after the previous sample (at most 1.000000 s)", [](std::string l) { return field(l, 0, "1000001"); }, 0},
      {"qw = 5", "not a unit quaternion", [](std::string l) { return field(l, 7, "5"); }, 30},
      {"all-zero quaternion", "not a unit quaternion",
       [](std::string l) { return field(field(field(field(l, 4, "0"), 5, "0"), 6, "0"), 7, "0"); }, 30},
      {"grasp 1e30", "the jaw angle is out of range (-0.175000 to 1.571000 rad) (column 'l_grasp')", [](std::string l) { return field(l, 8, "1e30"); }, 30},
      {"a tool at 1e30 m", "outside the green arm's workspace (rig 'sim_raven') (column 'r_x')", [](std::string l) { return field(l, 9, "1e30"); }, 30},
      // The column that is out, not its arm's first (l_x was named for a bad l_z).
      {"l_z at 1 m", "outside the gold arm's workspace (rig 'sim_raven') (column 'l_z')", [](std::string l) { return field(l, 3, "1"); }, 30},
  };
  const int lines = static_cast<int>(std::count(demo.begin(), demo.end(), '\n'));
  for (const auto& c : cases) {
    const int line = c.line ? c.line : lines;  // the gap: the last sample
    const auto r = learn_from(with_line(demo, line, c.edit));
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(":" + std::to_string(line) + ":")) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(c.expect)) << c.what << ": " << r.out;
  }
  // A byte-order mark is not part of the header.
  EXPECT_EQ(learn_from("\xEF\xBB\xBF" + demo).status, 0);
  for (const char* bad : {"--safety-mm nan", "--hysteresis-mm nan", "--safety-mm 5 --hysteresis-mm 7"}) {
    const auto r = run("learn " + dir + "/peg_transfer_1.csv " + dir + "/peg_transfer_2.csv -o " + temp_path(".yaml") + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
  }

  // Models: each edit of a good model is refused by `path export` with the entry named.
  const std::string model = dir + "/task.yaml";
  ASSERT_EQ(run("learn " + dir + "/peg_transfer_*.csv -o " + model).status, 0);
  struct ModelCase {
    std::string what, expect;
    std::function<void(YAML::Node&)> edit;
  };
  const std::vector<ModelCase> models = {
      {"safety_mm: -20", "segmentation.safety_mm: must be positive", [](YAML::Node& m) { m["segmentation"]["safety_mm"] = -20; }},
      {"times going back", "surgemes[0].path.time[3]: times must be at least 0 and increasing",
       [](YAML::Node& m) { m["surgemes"][0]["path"]["time"][3] = -1.0; }},
      {"a negative grasp variance", "surgemes[1].path.grasp_variance[2]: a variance is negative",
       [](YAML::Node& m) { m["surgemes"][1]["path"]["grasp_variance"][2][0] = -0.1; }},
      {"a zero quaternion", "surgemes[0].path.mean[4]: the orientation is not a unit quaternion", [](YAML::Node& m) {
         for (int k = 3; k < 7; ++k) m["surgemes"][0]["path"]["mean"][4][k] = 0.0;
       }},
      {"a 50 cm jump", "surgemes[2].path.mean[5]: a position is further than", [](YAML::Node& m) {
         m["surgemes"][2]["path"]["mean"][5][1] = m["surgemes"][2]["path"]["mean"][5][1].as<double>() + 0.5;
       }},
      {"a 5 cm jump", "surgemes[2].path.mean[5]: a step of", [](YAML::Node& m) {
         m["surgemes"][2]["path"]["mean"][5][1] = m["surgemes"][2]["path"]["mean"][5][1].as<double>() + 0.05;
       }},
      {"a coordinate of 1e300", "is further than", [](YAML::Node& m) { m["surgemes"][0]["path"]["mean"][0][0] = 1e300; }},
      {"a demonstrated landmark at 1e6 m", "demonstrated_landmarks.lm2: is where no tool of the rig 'sim_raven' can reach",
       [](YAML::Node& m) { m["demonstrated_landmarks"]["lm2"][0] = 1e6; }},
  };
  for (const auto& c : models) {
    YAML::Node m = YAML::LoadFile(model);
    c.edit(m);
    const std::string f = temp_path(".yaml");
    YAML::Emitter e;
    e.SetDoublePrecision(17);
    e << m;
    std::ofstream(f) << e.c_str();
    const auto r = run("path export " + f + " -o " + temp_path(".csv"));
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(f + ":")) << c.what;
    EXPECT_THAT(r.out, HasSubstr(c.expect)) << c.what << ": " << r.out;
  }
  // Anchored on a landmark at 1e6 m: refused, naming the landmarks file.
  const std::string lm = temp_path(".yaml");
  std::ofstream(lm) << "lm2: [1e6, 0, -0.1]\nlm3: [0.05, 0.0, -0.1]\n";
  const auto r = run("path export " + model + " --landmarks " + lm + " -o " + temp_path(".csv"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(lm + ": lm2 (1000000.000000, 0.000000, -0.100000) m is where no tool can reach"));
}

}  // namespace

namespace {

TEST(CliBag, ExportSkipsAndNamesMessagesThatDoNotDecodeAndExportsTheRest) {
  // Once: a truncated payload gave an error without its topic, and one bad boolean byte made
  // `bag export --csv` write nothing for every topic.
  const std::string file = temp_path("_bad_payloads.mcap");
  {
    hubot::bag::McapWriter w(file);
    const auto* pedals = hubot::find_type("hubot::msg::Pedals");
    const auto* state = hubot::find_type("hubot::msg::RobotState");
    const auto cp = w.add_channel(w.add_schema(pedals->name, "omgidl", pedals->idl), "console/pedals", "cdr");
    const auto cs = w.add_channel(w.add_schema(state->name, "omgidl", state->idl), "robot/measured_cp", "cdr");
    YAML::Node p = hubot::cdr::zero_value(hubot::type_library(), pedals->name);
    p["engage"] = true;
    const auto good = hubot::cdr::encode(hubot::type_library(), pedals->name, p);
    auto bad_bool = good;
    bad_bool[good.size() - 4] = 7;  // the engage byte: neither 0 nor 1
    const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + 6);
    const auto robot = hubot::cdr::encode(hubot::type_library(), state->name, hubot::cdr::zero_value(hubot::type_library(), state->name));
    std::uint32_t seq = 0;
    const std::vector<const std::vector<std::uint8_t>*> payloads = {&good, &bad_bool, &truncated, &good};
    for (const auto* payload : payloads) {
      hubot::bag::Message m;
      m.channel_id = cp;
      m.sequence = ++seq;
      m.log_time = m.publish_time = 1000 * seq;
      m.data = *payload;
      w.write(m);
      m.channel_id = cs;
      m.data = robot;
      w.write(m);
    }
    w.close();
  }
  const std::string dir = temp_path("_export");
  const auto r = run("bag export " + file + " --csv " + dir);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("console/pedals at log time 2000 ns: "));
  EXPECT_THAT(r.out, HasSubstr("boolean byte 7 is neither 0 nor 1"));
  EXPECT_THAT(r.out, HasSubstr("console/pedals at log time 3000 ns: "));
  EXPECT_THAT(r.out, HasSubstr("2 message(s) could not be decoded and were skipped"));
  EXPECT_THAT(r.out, HasSubstr("console/pedals: 2 rows"));
  EXPECT_THAT(r.out, HasSubstr("robot/measured_cp: 4 rows"));
}

TEST(CliBag, ExportGivesAnImageAsItsSize) {
  // The export's table holds no image bytes: `data.size`, and every other field spelt out.
  const std::string file = temp_path("_images.mcap");
  const auto* type = hubot::find_type("hubot::msg::CompressedImage");
  {
    hubot::bag::McapWriter w(file);
    const auto ch = w.add_channel(w.add_schema(type->name, "omgidl", type->idl), "vision/overlay/compressed", "cdr");
    YAML::Node image = hubot::cdr::zero_value(hubot::type_library(), type->name);
    image["format"] = "jpeg";
    image["header"]["frame_id"] = "camera_left";
    for (std::uint32_t i = 1; i <= 20; ++i) {
      image["data"] = YAML::Node(YAML::NodeType::Sequence);
      for (std::uint32_t b = 0; b < 5000 + i; ++b) image["data"].push_back(b % 251);
      hubot::bag::Message m;
      m.channel_id = ch;
      m.sequence = i;
      m.log_time = m.publish_time = 1000 * i;
      m.data = hubot::cdr::encode(hubot::type_library(), type->name, image);
      w.write(m);
    }
    w.close();
  }
  const std::string dir = temp_path("_export");
  ASSERT_EQ(run("bag export " + file + " --csv " + dir).status, 0);
  const auto rows = read_csv(dir + "/vision.overlay.compressed.csv");
  ASSERT_EQ(rows.size(), 21u);
  const std::size_t size = column(rows[0], "data.size"), format = column(rows[0], "format");
  EXPECT_EQ(rows[0].size(), 3u + 4u + 1u + 1u) << "times, sequence; header (stamp.sec, stamp.nsec, seq, frame_id); format; data.size";
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][size], std::to_string(5000 + i));
    EXPECT_EQ(rows[i][format], "jpeg");
  }
}

}  // namespace

namespace {

TEST(CliGraph, WhatWasSilentlyAcceptedOrVagueIsAClearError) {
  const std::string dir = temp_path("_silent");
  std::filesystem::create_directories(dir);
  auto graph = [&](const std::string& name, const std::string& text) { return run("graph check " + write_text(dir, name, text)); };
  const std::string talker = "  - {name: m, type: motion_generator}\n";
  auto r = graph("empty_type.yaml", "graph: g\ncomponents:\n  - {name: m, type: ''}\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("empty_type.yaml:3:21: component 'm' has an empty 'type:'")) << r.out;
  r = graph("dash.yaml", "graph: g\ncomponents:\n  - {name: m, type: motion_generator, params: {rate: '${:-5}'}}\n");
  EXPECT_THAT(r.out, HasSubstr("'${:-5}' names no argument")) << r.out;
  r = graph("braces.yaml", "graph: g\ncomponents:\n  - {name: m, type: motion_generator, params: {rate: '${}'}}\n");
  EXPECT_THAT(r.out, HasSubstr("'${}' names no argument")) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("--arg =VALUE")));
  r = graph("override.yaml", "graph: g\nqos_overrides: {no/such_topic: sensor}\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("override.yaml:2:17: qos override of 'no/such_topic': no component of the graph reads or writes it")) << r.out;
  r = graph("external.yaml", "graph: g\nexternal: [robot/measured_cp]\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("external.yaml:2:12: 'robot/measured_cp' is declared external, but 'm' of the graph publishes it")) << r.out;
  r = graph("cycle.yaml", "graph: g\nqos_profiles:\n  a: {base: b}\n  b: {base: a}\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("QoS profile 'a': its base 'b' is defined after it (a cycle?)")) << r.out;
  r = graph("home.yaml", "graph: g\ncomponents:\n  - {name: r, type: sim_raven, params: {left_home: [0.02, 0.09]}}\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("home.yaml:3:41: parameter 'left_home' of component 'r' (sim_raven) must hold 3 numbers, not 2")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("must hold 3 numbers, not 2")) << r.out;
  // A list through an argument: `--arg home=[x, y, z]` gives the list, checked like one.
  const std::string listed = write_text(dir, "listed.yaml", "graph: g\nargs: {home: '[0.02, 0.09, -0.06]'}\ncomponents:\n"
                                                            "  - {name: r, type: sim_raven, params: {left_home: '${home}'}}\n");
  EXPECT_EQ(run("graph check " + listed).status, 0);
  EXPECT_EQ(run("graph check " + listed + " --arg 'home=[0.03, 0.08, -0.07]'").status, 0);
  r = run("graph check " + listed + " --arg 'home=[0.03, 0.08]'");
  EXPECT_THAT(r.out, HasSubstr("must hold 3 numbers, not 2")) << r.out;
  r = run("graph check " + listed + " --arg 'home=[0.03, 0.08'");
  EXPECT_THAT(r.out, HasSubstr("must be a list of numbers, got '[0.03, 0.08'")) << r.out;

  // The command line.
  const std::string demo = std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml";
  for (const char* d : {"nan", "1e300", "0", "-1"}) {
    r = run("launch " + demo + " --duration " + d);
    EXPECT_EQ(r.status, 2) << d << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr("seconds: a number above 0 to 1e+07, not '" + std::string(d) + "'")) << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("1.79769")));
  }
  r = run("launch " + demo + " --duration 1 --arg rate=10 --arg rate=20");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--arg rate is given twice"));
  r = run("demo generate --seed -1 -o " + dir + "/d");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("a whole number from 0"));
  r = run("learn x.csv -o y.yaml --safety-mm nan");
  EXPECT_EQ(r.status, 2);
  r = run("topic pub vision/landmarks hubot::msg::Landmarks '{items: [{id: 2, confidence: 1e300}]}' --domain " + domain());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("1e300 does not fit a float32")) << r.out;
}

}  // namespace

// The rig on two machines, as a user checks and starts it (the namespace tests run it).
TEST(CliHosts, GraphCheckSaysWhatCrossesBetweenHostsAndAtWhatRate) {
  for (const char* f : {"sim_peg_transfer.yaml", "sim_two_hosts.yaml"}) {
    const auto r = run("graph check " + std::string(HUBOT_LAUNCH_CONFIGS) + "/" + f);
    EXPECT_EQ(r.status, 0) << f << ": " << r.out;
  }
  const auto rig = run("graph check " + std::string(HUBOT_LAUNCH_CONFIGS) + "/rig.yaml");
  ASSERT_EQ(rig.status, 0) << rig.out;
  EXPECT_THAT(rig.out, HasSubstr("console      192.168.50.1     6 components"));
  EXPECT_THAT(rig.out, HasSubstr("discovery: server 0 on host 'console' at 192.168.50.1:11811, run by 'hubot launch --host console'"));
  EXPECT_THAT(rig.out, MatchesRegex("(.|\n)*vision/landmarks +vision -> console +sensor +30 Hz x 200 B +6.0 kB/s(.|\n)*"));
  EXPECT_THAT(rig.out, Not(HasSubstr("camera/stereo"))) << "the raw images stay on the vision machine";
  const auto moved = run("graph check " + std::string(HUBOT_LAUNCH_CONFIGS) + "/rig.yaml --host-address console=10.1.2.3 --arg discovery_server=");
  ASSERT_EQ(moved.status, 0) << moved.out;
  EXPECT_THAT(moved.out, HasSubstr("console      10.1.2.3"));
  EXPECT_THAT(moved.out, HasSubstr("discovery: multicast"));
  // Raw stereo pairs recorded on the other machine: said, with the remedy.
  const std::string g = temp_path(".yaml");
  std::ofstream(g) << "graph: g\nhosts: {a: 10.0.0.1, b: 10.0.0.2}\ncomponents:\n"
                      "  - {name: cam, type: sim_camera, host: a}\n"
                      "  - {name: rec, type: recorder, host: b, params: {output: x.mcap, all: true}}\n";
  const auto raw = run("graph check " + g);
  ASSERT_EQ(raw.status, 0) << raw.out;
  EXPECT_THAT(raw.out, HasSubstr("warning: camera/stereo takes 55.3 MB/s across the link: send images compressed (jpeg_quality)"));
}

// The masters' driver is a plugin kind: its parameters declared by the driver, listed by
// `component describe`, checked by `graph check` where the driver is (the rig's Touch driver
// here is the one built against the test stand-in for the HD library).
TEST(CliHosts, TheMastersDriverParametersAreDescribedAndCheckedWhereTheDriverIs) {
  const std::string rig = std::string(HUBOT_LAUNCH_CONFIGS) + "/rig.yaml";
  const std::string with_driver = std::string("env HUBOT_COMPONENT_PATH=") + HUBOT_TEST_DRIVER_DIR;
  auto r = run("graph check " + rig);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, ContainsRegex("warning: .*rig.yaml:[0-9]+:[0-9]+: component 'masters' \\(haptic_renderer\\): device 'openhaptics': "
                                   "no libhubot_haptic_openhaptics.so in .*: its parameters are not checked here"));
  r = run("graph check " + rig, with_driver);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("warning: "))) << "checked";
  r = run("graph check " + rig + " --arg 'right_master=Left Device' --arg haptic_device=sim_touch");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("component 'masters' (haptic_renderer): device_params: sim_touch has no parameter 'left' "
                               "(parameters: hand_stiffness, lag, max_force, workspace)"));
  const std::string g = temp_path(".yaml");
  std::ofstream(g) << "graph: g\ncomponents:\n"
                      "  - {name: m, type: haptic_renderer, params: {device: openhaptics, device_params: [max_force=9]}}\n";
  r = run("graph check " + g, with_driver);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(".yaml:3:68: component 'm' (haptic_renderer): device_params: openhaptics parameter 'max_force' is 9, "
                               "outside the allowed range [0, 3.3] N"));
  r = run("component describe haptic_renderer", with_driver);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("device: the drivers on this machine (libhubot_haptic_*.so), their parameters set in device_params:"));
  EXPECT_THAT(r.out, HasSubstr("  openhaptics: two Geomagic Touch masters through the OpenHaptics HD API"));
  EXPECT_THAT(r.out, ContainsRegex("    left +string +default Left Device +the left Touch's name in Touch Setup"));
  EXPECT_THAT(r.out, HasSubstr("  sim_touch: two simulated Geomagic Touch masters"));
}

// Another host's clock set apart (faketime moves the system clock of the one process it runs):
// its samples arrive "before" they were stamped, and the receiving graph says so, once, with
// the remedy. The same samples from a clock that agrees: nothing said.
TEST(CliHosts, AWriterWhoseClockIsAheadIsNamedAtLaunch) {
  const std::string g = temp_path(".yaml");
  const std::string d = std::to_string(hubot::testing::isolated_domain());
  std::ofstream(g) << "graph: g\nclock: wall\ndomain: " << d << "\nexternal: [robot/measured_cp]\ncomponents:\n"
                      "  - {name: monitor, type: motion_monitor}\n";
  const std::string sample = "robot/measured_cp hubot::msg::RobotState '{valid: true}' --rate 100 --count 300 --domain " + d;
  for (const bool apart : {true, false}) {
    Background graph("launch " + g + " --duration 6");
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    const auto pub = run("topic pub " + sample, apart ? "faketime -f +2s" : "");
    ASSERT_EQ(pub.status, 0) << pub.out;
    graph.wait();
    const std::string log = graph.output();
    if (apart) {
      EXPECT_THAT(log, ContainsRegex("clock: the samples of 'robot/measured_cp' arrive (19|20)[0-9][0-9] ms before their writer stamped them: "
                                     "its host's clock is ahead of this one's by at least that"))
          << log;
      EXPECT_THAT(log, HasSubstr("synchronise them, docs/deployment.md, \"Clocks\"")) << log;
    } else {
      EXPECT_THAT(log, Not(HasSubstr("clock: the samples"))) << log;
    }
  }
}

TEST(CliHosts, AHostsAddressThatThisMachineLacksOrAMalformedOneIsAClearError) {
  const std::string graph = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_two_hosts.yaml";
  auto r = run("launch " + graph + " --host vision --duration 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("host 'vision' is at 10.77.0.2 in " + graph + ", but this machine has no such address"));
  EXPECT_THAT(r.out, HasSubstr("give --host-address vision=ADDR"));
  r = run("launch " + graph + " --host vision --host-address vision");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--host-address 'vision' is not NAME=ADDR"));
  r = run("launch " + graph + " --host vision --host-address visoin=127.0.0.1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--host-address visoin=127.0.0.1: the graph names no host 'visoin' (hosts: console, vision)"));
  r = run("launch " + graph + " --host lab");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("no component is placed on host 'lab' (hosts: console, vision)"));
  r = run("discovery server --address 10.255.255.254 --port 11899");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("discovery server: this machine has no address 10.255.255.254"));
}

// hubot pedals test, on two named pipes of input_event records as the pedals' devices give
// them: each key event named with its code and pedal, the pedals down after the debounce, a key
// that is no pedal said to be none, and a device gone ends it with status 1.
TEST(CliPedals, TheTestShowsEachKeyAndPedalLiveAndADeviceGone) {
  const std::string unit = temp_path(".pipe"), engage = temp_path(".pipe");
  ASSERT_EQ(mkfifo(unit.c_str(), 0600), 0);
  ASSERT_EQ(mkfifo(engage.c_str(), 0600), 0);
  Background test("pedals test " + unit + " " + engage + " --kind pipe --engage-key 97 --duration 20");
  // The writers' ends, once the test has opened the readers' (ENXIO until then).
  auto writer = [](const std::string& path) {
    for (int i = 0; i < 1000; ++i) {
      const int fd = open(path.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0 || errno != ENXIO) return fd;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  };
  const int a = writer(unit), b = writer(engage);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  auto key = [](int fd, int code, int value) {
    input_event ev[2] = {};
    ev[0].type = EV_KEY;
    ev[0].code = static_cast<std::uint16_t>(code);
    ev[0].value = value;
    ev[1].type = EV_SYN;
    ASSERT_EQ(write(fd, ev, sizeof ev), static_cast<ssize_t>(sizeof ev));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  };
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  key(a, KEY_B, 1);
  key(b, KEY_RIGHTCTRL, 1);  // 97: the engage pedal, on the second device
  key(a, KEY_Q, 1);
  key(a, KEY_B, 0);
  close(b);  // the engage pedal unplugged
  EXPECT_EQ(test.wait(), 1);
  close(a);
  const std::string out = test.output();
  EXPECT_THAT(out, HasSubstr(unit + ": open"));
  EXPECT_THAT(out, HasSubstr("down: none   (press each pedal; Ctrl-C ends)"));
  EXPECT_THAT(out, HasSubstr("key 48 down on " + unit + ": collaborate\ndown: collaborate\n"));
  EXPECT_THAT(out, HasSubstr("key 97 down on " + engage + ": engage\ndown: collaborate, engage\n"));
  EXPECT_THAT(out, HasSubstr("key 16 down on " + unit + ": no pedal (give it with --takeover-key, ...)"));
  EXPECT_THAT(out, HasSubstr("key 48 up on " + unit + ": collaborate\ndown: engage\n"));
  EXPECT_THAT(out, HasSubstr(engage + " lost: end of input\ndown: (a device is gone: takeover)"));
  const auto bad = run("pedals test " + unit + " --takeover-key 48");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("hubot: pedals test: two pedals on key 48: takeover and collaborate"));
  const auto none = run("pedals test " + unit + ".missing");
  EXPECT_EQ(none.status, 1) << none.out;
  EXPECT_THAT(none.out, HasSubstr("'" + unit + ".missing' cannot be opened: No such file or directory"));
}
