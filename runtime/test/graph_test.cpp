// Graph files: every validation error class (a faulty graph each, asserting the message
// and its FILE:LINE:COL), and the features: includes, arguments, namespaces, QoS.
#include "hubot/runtime/graph.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"

using namespace hubot;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

const Catalog& catalog() {
  static const Catalog c = Catalog::load();
  return c;
}

const std::string kDir = HUBOT_TEST_GRAPHS;

std::vector<std::string> problems(const std::string& name, const GraphArgs& args = {}) {
  const auto g = check_graph_file(kDir + "/" + name, args, catalog());
  std::vector<std::string> out;
  for (const auto& p : g.problems) {
    auto s = p.str();
    // Relative to the graphs folder, so expectations read like what a user sees.
    const auto pos = s.find(kDir + "/");
    if (pos == 0) s.erase(0, kDir.size() + 1);
    out.push_back(s);
  }
  return out;
}

TEST(GraphCheck, YamlSyntax) {
  EXPECT_THAT(problems("bad_yaml.yaml"),
              ElementsAre("bad_yaml.yaml:5:1: YAML syntax error: end of sequence flow not found"));
}

TEST(GraphCheck, UnknownComponentTypeListsTheAvailableOnes) {
  const auto p = problems("unknown_type.yaml");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_THAT(
      p[0],
      StartsWith("unknown_type.yaml:4:11: unknown component type 'ravn_bridge' (available: "));
  EXPECT_THAT(p[0], HasSubstr("motion_generator"));
  EXPECT_THAT(p[0], HasSubstr("test_talker"));
}

TEST(GraphCheck, UnknownParameter) {
  EXPECT_THAT(problems("unknown_param.yaml"),
              ElementsAre("unknown_param.yaml:5:24: component 'talker' (test_talker) has no "
                          "parameter 'sped' (parameters: burst, count, log_directly, log_every, "
                          "own_thread_hint, queue, rate, realtime, tag_thread)"));
}

TEST(GraphCheck, MistypedParameters) {
  EXPECT_THAT(problems("mistyped_param.yaml"),
              ElementsAre("mistyped_param.yaml:6:7: parameter 'rate' of component 'talker' "
                          "(test_talker) must be a number, got 'fast'",
                          "mistyped_param.yaml:7:7: parameter 'count' of component 'talker' "
                          "(test_talker) must be an integer, got '2.5'",
                          "mistyped_param.yaml:8:7: parameter 'own_thread_hint' of component "
                          "'talker' (test_talker) must be true or false, got 'perhaps'"));
}

TEST(GraphCheck, OutOfRangeParameter) {
  EXPECT_THAT(problems("out_of_range_param.yaml"),
              ElementsAre("out_of_range_param.yaml:6:7: parameter 'rate' of component 'talker' "
                          "(test_talker) is 0, outside the allowed range [0.1, 100000] Hz"));
}

TEST(GraphCheck, DuplicateInstanceNames) {
  EXPECT_THAT(problems("duplicate_names.yaml"),
              ElementsAre("duplicate_names.yaml:5:5: duplicate component name 'talker' (first "
                          "defined at " +
                          kDir + "/duplicate_names.yaml:3:5)"));
}

TEST(GraphCheck, SubscriptionWithoutPublisher) {
  // chatter2 is optional: only chatter is reported.
  EXPECT_THAT(problems("no_publisher.yaml"),
              ElementsAre("no_publisher.yaml:3:5: topic 'chatter' subscribed by 'listener' has "
                          "no publisher in the graph (declare it under 'external:' if it comes "
                          "from outside)"));
}

TEST(GraphCheck, PublisherAndSubscriberTypesDiffer) {
  EXPECT_THAT(problems("type_mismatch.yaml"),
              ElementsAre("type_mismatch.yaml:8:7: topic 'chatter' is published by 'talker' as "
                          "hubot::msg::PoseStamped but subscribed by 'monitor' as "
                          "hubot::msg::RobotState"));
}

TEST(GraphCheck, IncompatibleQos) {
  EXPECT_THAT(problems("incompatible_qos.yaml"),
              ElementsAre("incompatible_qos.yaml:6:5: incompatible QoS on topic 'chatter': "
                          "'talker' offers best_effort but the reader requests reliable "
                          "'listener'"));
}

TEST(GraphCheck, MoreThanOneWriterOfACommandTopic) {
  EXPECT_THAT(problems("two_command_writers.yaml"),
              ElementsAre("two_command_writers.yaml:6:5: topic 'robot/command' "
                          "takes a single writer (its QoS, or its writer's declaration) but has 2 "
                          "writers: 'left_hand', 'right_hand'"));
}

TEST(GraphCheck, UnknownKeysAreTypos) {
  const auto p = problems("unknown_key.yaml");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_THAT(p[0], StartsWith("unknown_key.yaml:2:1: unknown key 'domian' (expected one of: "));
  EXPECT_THAT(p[1], StartsWith("unknown_key.yaml:6:5: unknown key 'parms' in a component entry"));
}

TEST(GraphCheck, IncludeProblems) {
  EXPECT_THAT(problems("include_missing.yaml"),
              ElementsAre("include_missing.yaml:3:14: cannot include: " + kDir +
                          "/no_such_part.yaml: cannot read: No such file or directory"));
  EXPECT_THAT(problems("include_cycle.yaml"),
              ElementsAre("include_cycle_b.yaml:2:14: include cycle: '" + kDir +
                          "/include_cycle_b.yaml' includes itself"));
}

TEST(GraphCheck, UnresolvedSubstitution) {
  unsetenv("TALK_RATE_NOT_SET_ANYWHERE");
  const auto p = problems("unresolved_arg.yaml");
  ASSERT_GE(p.size(), 1u);
  EXPECT_THAT(p[0],
              StartsWith("unresolved_arg.yaml:5:20: '${TALK_RATE_NOT_SET_ANYWHERE}' is not set"));
  // Given on the command line, it resolves.
  EXPECT_TRUE(problems("unresolved_arg.yaml", {{"TALK_RATE_NOT_SET_ANYWHERE", "20"}}).empty());
  // And from the environment.
  setenv("TALK_RATE_NOT_SET_ANYWHERE", "30", 1);
  EXPECT_TRUE(problems("unresolved_arg.yaml").empty());
  unsetenv("TALK_RATE_NOT_SET_ANYWHERE");
}

TEST(GraphCheck, UndeclaredCommandLineArgument) {
  EXPECT_THAT(problems("good_include.yaml", {{"rtae", "3"}}),
              ElementsAre(StartsWith("good_include.yaml: argument 'rtae' given with --arg is not "
                                     "declared under 'args:' (declared: rate)")));
}

TEST(GraphCheck, SimulatedClockNeedsOneProcess) {
  EXPECT_THAT(problems("sim_two_processes.yaml"),
              ElementsAre("sim_two_processes.yaml: a graph on the simulated clock runs in one "
                          "process, but its components are placed in 2 (host/process): local/a, "
                          "local/b"));
}

TEST(GraphLoad, IncludesNamespacesArgumentsAndQos) {
  unsetenv("TEST_DOMAIN");
  const auto g = check_graph_file(kDir + "/good_include.yaml", {}, catalog());
  ASSERT_TRUE(g.ok()) << g.problems.front().str();
  EXPECT_EQ(g.graph.domain, 7);  // ${TEST_DOMAIN:-7}
  std::map<std::string, const ResolvedComponent*> by;
  for (const auto& c : g.components) by[c.entry->full_name()] = &c;
  ASSERT_EQ(by.size(), 5u);
  // Include args override the part's defaults; the part's default applies otherwise.
  EXPECT_EQ(std::get<double>(by.at("left/talker")->params.at("rate")), 200.0);
  EXPECT_EQ(std::get<double>(by.at("right/talker")->params.at("rate")), 50.0);
  // Namespaces prefix relative topics; a leading '/' is absolute.
  EXPECT_EQ(by.at("left/talker")->ports[0].topic, "left/chatter");
  EXPECT_EQ(by.at("right/listener")->ports[0].topic, "right/chatter");
  EXPECT_EQ(by.at("commander")->ports[0].topic, "rig/robot/command");
  // Placement from the include; default host otherwise.
  EXPECT_EQ(by.at("right/talker")->entry->host, "arm_pc");
  EXPECT_EQ(by.at("left/talker")->entry->host, "local");
  // Per-topic QoS override with a graph-defined profile.
  const auto& echo = by.at("left/listener")->ports[2];
  EXPECT_EQ(echo.topic, "left/echo");
  EXPECT_EQ(echo.qos.reliability, QosProfile::Reliability::kBestEffort);
  EXPECT_EQ(echo.qos.depth, 1);
  EXPECT_EQ(by.at("right/listener")->ports[2].qos.reliability, QosProfile::Reliability::kReliable);
  // The environment beats the default.
  setenv("TEST_DOMAIN", "9", 1);
  EXPECT_EQ(check_graph_file(kDir + "/good_include.yaml", {}, catalog()).graph.domain, 9);
  unsetenv("TEST_DOMAIN");
}

TEST(GraphLoad, QosProfilesParse) {
  std::string err;
  auto q = parse_qos(YAML::Load("{base: latched, deadline_ms: 20, single_writer: true}"),
                     builtin_qos_profiles(), err);
  ASSERT_TRUE(q) << err;
  EXPECT_EQ(q->durability, QosProfile::Durability::kTransientLocal);
  EXPECT_EQ(q->deadline, std::chrono::milliseconds(20));
  EXPECT_TRUE(q->single_writer);
  EXPECT_FALSE(parse_qos(YAML::Load("{reliability: sometimes}"), builtin_qos_profiles(), err));
  EXPECT_EQ(err, "reliability must be reliable or best_effort, got 'sometimes'");
  EXPECT_FALSE(parse_qos(YAML::Load("turbo"), builtin_qos_profiles(), err));
  EXPECT_EQ(err, "unknown QoS profile 'turbo' (known: command, default, latched, sensor)");
}

TEST(GraphLoad, QosRequestOfferedRules) {
  const auto& p = builtin_qos_profiles();
  EXPECT_FALSE(qos_incompatibility(p.at("default"), p.at("sensor")));
  EXPECT_TRUE(qos_incompatibility(p.at("sensor"), p.at("default")));
  EXPECT_TRUE(qos_incompatibility(p.at("default"), p.at("latched")));
  EXPECT_FALSE(qos_incompatibility(p.at("latched"), p.at("default")));
  // A reader asking for a deadline needs a writer promising one at least as tight.
  EXPECT_TRUE(qos_incompatibility(p.at("default"), p.at("command")));
  EXPECT_FALSE(qos_incompatibility(p.at("command"), p.at("command")));
}

TEST(GraphLoad, ShowsAsDot) {
  const auto g = check_graph_file(kDir + "/good_include.yaml", {}, catalog());
  const auto dot = to_dot(g);
  EXPECT_THAT(dot, HasSubstr("digraph \"good_include\""));
  EXPECT_THAT(dot, HasSubstr("\"c:left/talker\" -> \"t:left/chatter\""));
  EXPECT_THAT(dot, HasSubstr("label=\"host: arm_pc\""));
}

TEST(GraphLoad, ShippedLaunchConfigsAreValid) {
  // (The rig's graphs, whose components this test does not build: CliHosts.GraphCheck...)
  for (const char* f : {"demo_motion.yaml", "raven_bridge.yaml", "sim_raven.yaml"}) {
    const auto g = check_graph_file(std::string(HUBOT_LAUNCH_CONFIGS) + "/" + f, {}, catalog());
    EXPECT_TRUE(g.ok()) << f << ": " << (g.ok() ? "" : g.problems.front().str());
  }
}

// A graph-level parameter section (ComponentSpec::graph_section; the rig's teleoperation
// geometry is one): set once for the whole graph, read by every component that declares it; a
// component entry that sets it (where the rig could disagree with itself) is refused, as are a
// key the section does not hold, a value its declaration refuses, and a section no component
// declares. The runtime knows no section by name: the test commander declares `geometry:`.
CheckedGraph commanders(const std::string& extra, const std::string& first_params = "{}") {
  return check_graph_text("graph: g\n" + extra +
                              "components:\n"
                              "  - {name: a, type: test_commander, params: " +
                              first_params +
                              "}\n"
                              "  - {name: b, type: test_commander, namespace: other}\n",
                          "g.yaml", {}, catalog());
}

TEST(GraphCheck, AGraphSectionIsSetOnceForEveryComponentThatDeclaresIt) {
  const auto g = commanders("geometry:\n  gain: 0.5\n");
  ASSERT_TRUE(g.ok()) << g.problems[0].str();
  ASSERT_EQ(g.components.size(), 2u);
  for (const auto& c : g.components) {
    EXPECT_EQ(std::get<double>(c.params.at("gain")), 0.5);
    EXPECT_EQ(std::get<std::vector<double>>(c.params.at("frame")),
              (std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1}))
        << "the declaration's default";
  }
}

TEST(GraphCheck, TheRigFileIsNamedOnceCheckedAndGivenToEveryComponentThatDeclaresIt) {
  const std::string rig = std::string(HUBOT_LAUNCH_CONFIGS) + "/rigs/raven_ii.yaml";
  const auto g = commanders("rig: " + rig + "\n");
  ASSERT_TRUE(g.ok()) << g.problems[0].str();
  for (const auto& c : g.components) EXPECT_EQ(std::get<std::string>(c.params.at("rig")), rig);
  // None named: empty, the simulated Raven's.
  for (const auto& c : commanders("").components)
    EXPECT_EQ(std::get<std::string>(c.params.at("rig")), "");
}

TEST(GraphCheck, ABadRigFileOrARigSetByAComponentIsRefusedWhereItIsNamed) {
  auto g = commanders("rig: /nonexistent/rig.yaml\n");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_EQ(g.problems[0].str(),
            "g.yaml:2:6: rig file /nonexistent/rig.yaml: cannot read: No such file or directory");
  const std::string bad = std::string(HUBOT_TEST_GRAPHS) + "/bad_rig.yaml";
  g = commanders("rig: " + bad + "\n");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_THAT(g.problems[0].str(), StartsWith("g.yaml:2:6: " + bad + ":2:"));
  EXPECT_THAT(g.problems[0].str(), HasSubstr(": arms.gold.frame: missing"));
  g = commanders("", "{rig: x.yaml}");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_EQ(g.problems[0].str(),
            "g.yaml:3:46: parameter 'rig' of component 'a' (test_commander) is the graph's rig "
            "file, one for "
            "every component: name it once as 'rig: FILE'");
}

TEST(GraphCheck, AComponentThatSetsAGraphSectionsParameterItselfIsRefused) {
  const auto g = commanders("", "{gain: 0.4}");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_EQ(g.problems[0].str(),
            "g.yaml:3:46: parameter 'gain' of component 'a' (test_commander) is the graph's "
            "'geometry' section's, one for every component: set it once under 'geometry:'");
}

TEST(GraphCheck, AGraphSectionHoldsOnlyItsParametersWithinTheirRanges) {
  const auto g = commanders("geometry:\n  gains: 0.5\n  gain: 50\n  frame: [1, 0, 0]\n");
  ASSERT_EQ(g.problems.size(), 3u);
  EXPECT_THAT(
      g.problems[0].str(),
      StartsWith("g.yaml:3:3: 'geometry' has no parameter 'gains' (it holds: frame, gain)"));
  EXPECT_THAT(g.problems[1].str(), StartsWith("g.yaml:4:3: geometry parameter 'gain' "));
  EXPECT_THAT(g.problems[2].str(), StartsWith("g.yaml:5:3: geometry parameter 'frame' "));
}

TEST(GraphCheck, ASectionNoComponentDeclaresOrAScalarUnknownKeyIsRefused) {
  auto g = commanders("geometri:\n  gain: 0.5\n");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_THAT(
      g.problems[0].str(),
      StartsWith("g.yaml:2:1: unknown key 'geometri': no component declares a section of that "
                 "name (the sections: geometry"));
  g = commanders("geometri: 0.5\n");
  ASSERT_EQ(g.problems.size(), 1u);
  EXPECT_THAT(g.problems[0].str(),
              StartsWith("g.yaml:2:1: unknown key 'geometri' (expected one of: "));
}

// Graphs across machines: hosts with addresses, discovery, and what crosses between hosts.
std::vector<std::string> text_problems(const std::string& text, CheckedGraph* out = nullptr) {
  auto g = check_graph_text(text, "g.yaml", {}, catalog());
  std::vector<std::string> p;
  for (const auto& x : g.problems) p.push_back(x.str());
  if (out) *out = std::move(g);
  return p;
}

const std::string kTwoHosts =
    "graph: g\n"
    "hosts:\n  rig: 10.0.0.1\n  lab: {address: 10.0.0.2, description: the other machine}\n"
    "components:\n"
    "  - {name: gen, type: motion_generator, host: rig, params: {rate: 500}}\n"
    "  - {name: monitor, type: motion_monitor, host: lab}\n";

TEST(GraphHosts, HostsAndTheirAddressesAreChecked) {
  EXPECT_THAT(
      text_problems("graph: g\nhosts: {rig: 10.0.0.300}\ncomponents:\n  - {name: gen, type: "
                    "motion_generator, host: rig}\n"),
      ElementsAre(
          "g.yaml:2:14: host 'rig': address '10.0.0.300' is not an IPv4 address (a.b.c.d)"));
  EXPECT_THAT(text_problems("graph: g\nhosts: {rig: 10.0.0.1}\ncomponents:\n  - {name: gen, type: "
                            "motion_generator, host: rgi}\n"),
              ElementsAre("g.yaml:4:5: component 'gen' is placed on host 'rgi', which 'hosts:' "
                          "does not name (hosts: rig)"));
  EXPECT_THAT(
      text_problems("graph: g\nhosts: {rig: {address: 10.0.0.1, adress: x}}\ncomponents: []\n"),
      ElementsAre("g.yaml:2:34: unknown key 'adress' in host 'rig' (expected one of: address, "
                  "description)"));
}

TEST(GraphHosts, TheDiscoveryServerIsOnANamedHostWithAnAddress) {
  EXPECT_THAT(text_problems(kTwoHosts + "discovery: {server: console}\n"),
              ElementsAre(HasSubstr("g.yaml:8:12: discovery: the server's host 'console' is not "
                                    "named under 'hosts:' (hosts: lab, rig)")));
  EXPECT_THAT(text_problems("graph: g\nhosts: {rig: ~}\ndiscovery: {server: rig}\ncomponents:\n  - "
                            "{name: gen, type: motion_generator, host: rig}\n"),
              ElementsAre("g.yaml:3:12: discovery: the server's host 'rig' has no address (every "
                          "participant must reach it)"));
  EXPECT_THAT(
      text_problems(kTwoHosts + "discovery: {server: rig, port: 0}\n"),
      ElementsAre("g.yaml:8:32: discovery: 'port' must be an integer in [1, 65535], got '0'"));
  CheckedGraph g;
  EXPECT_TRUE(text_problems(
                  kTwoHosts + "discovery: {server: rig, port: 11812, id: 2, external: true}\n", &g)
                  .empty());
  EXPECT_EQ(g.graph.discovery.server_host, "rig");
  EXPECT_EQ(g.graph.discovery.port, 11812);
  EXPECT_EQ(g.graph.discovery.id, 2);
  EXPECT_TRUE(g.graph.discovery.external);
  EXPECT_TRUE(text_problems(kTwoHosts + "discovery: {server: ''}\n", &g).empty())
      << "empty: multicast";
  EXPECT_TRUE(g.graph.discovery.server_host.empty());
}

TEST(GraphSecurity, TheKeysFolderIsReadAndRefusedWhereItCannotApply) {
  CheckedGraph g;
  EXPECT_TRUE(text_problems("graph: g\nsecurity: {keys: /etc/hubot/keys}\ncomponents:\n  - {name: "
                            "gen, type: motion_generator}\n",
                            &g)
                  .empty());
  EXPECT_EQ(g.graph.security.keys, "/etc/hubot/keys");
  EXPECT_TRUE(text_problems("graph: g\nsecurity: {keys: ''}\ncomponents: []\n", &g).empty())
      << "empty: not secured";
  EXPECT_TRUE(g.graph.security.keys.empty());
  EXPECT_THAT(text_problems("graph: g\nsecurity: {key: k}\ncomponents: []\n"),
              ElementsAre("g.yaml:2:12: unknown key 'key' in 'security' (expected one of: keys)"));
  EXPECT_THAT(text_problems("graph: g\nsecurity: k\ncomponents: []\n"),
              ElementsAre(HasSubstr("g.yaml:2:11: 'security' is a map: keys")));
  EXPECT_THAT(
      text_problems("graph: g\nclock: sim\nduration: 1\nsecurity: {keys: k}\ncomponents: []\n"),
      ElementsAre(HasSubstr(
          "g.yaml:4:11: security: a graph on the simulated clock is one closed process")));
  if (!secure_discovery_server_unsupported().empty()) {
    EXPECT_THAT(text_problems(kTwoHosts + "discovery: {server: rig}\nsecurity: {keys: k}\n"),
                ElementsAre(HasSubstr(
                    "security: Fast DDS 2.9 cannot secure discovery through a discovery server")));
  }
}

TEST(GraphHosts, HostAddressesGivenAtLaunchReplaceTheGraphs) {
  CheckedGraph g;
  ASSERT_TRUE(text_problems(kTwoHosts, &g).empty());
  EXPECT_TRUE(set_host_addresses(g, {{"lab", "192.168.7.2"}}).empty());
  EXPECT_EQ(host_address(g.graph, "lab"), "192.168.7.2");
  EXPECT_EQ(host_address(g.graph, "rig"), "10.0.0.1");
  auto p = set_host_addresses(g, {{"labb", "192.168.7.2"}, {"rig", "localhost"}});
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].message,
            "--host-address labb=192.168.7.2: the graph names no host 'labb' (hosts: lab, rig)");
  EXPECT_EQ(p[1].message,
            "--host-address rig=localhost: 'localhost' is not an IPv4 address (a.b.c.d)");
}

TEST(GraphHosts, TopicsThatCrossBetweenHostsAndTheirDeclaredBandwidth) {
  CheckedGraph g;
  ASSERT_TRUE(text_problems(kTwoHosts, &g).empty());
  const auto c = crossings(g);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].topic, "robot/measured_cp");
  EXPECT_THAT(c[0].from, ElementsAre("rig"));
  EXPECT_THAT(c[0].to, ElementsAre("lab"));
  EXPECT_EQ(c[0].hz, 500.0) << "the generator's rate parameter";
  EXPECT_GT(c[0].bytes, 100.0) << "a robot state's fixed part";
  EXPECT_DOUBLE_EQ(c[0].bytes_per_second(), 500.0 * c[0].bytes);
  EXPECT_GT(c[0].wire_bytes_per_second(), c[0].bytes_per_second()) << "headers on the wire";
  // The same host: nothing crosses.
  ASSERT_TRUE(text_problems("graph: g\ncomponents:\n  - {name: gen, type: motion_generator}\n  - "
                            "{name: monitor, type: motion_monitor}\n",
                            &g)
                  .empty());
  EXPECT_TRUE(crossings(g).empty());
}

TEST(GraphHosts, ARecorderOnAnotherHostReadsWhatItsParametersChoose) {
  CheckedGraph g;
  ASSERT_TRUE(
      text_problems(
          "graph: g\nhosts: {rig: 10.0.0.1, lab: 10.0.0.2}\ncomponents:\n"
          "  - {name: gen, type: motion_generator, host: rig}\n"
          "  - {name: rec, type: recorder, host: lab, params: {output: x.mcap, all: true}}\n",
          &g)
          .empty());
  ASSERT_EQ(crossings(g).size(), 1u);
  EXPECT_EQ(crossings(g)[0].topic, "robot/measured_cp");
  ASSERT_TRUE(text_problems("graph: g\nhosts: {rig: 10.0.0.1, lab: 10.0.0.2}\ncomponents:\n"
                            "  - {name: gen, type: motion_generator, host: rig}\n"
                            "  - {name: rec, type: recorder, host: lab, params: {output: x.mcap, "
                            "all: true, exclude: 'robot/.*'}}\n",
                            &g)
                  .empty());
  EXPECT_TRUE(crossings(g).empty()) << "excluded";
}
}  // namespace

TEST(GraphCheck, ADurationBeyondTheClocksRangeIsRefused) {
  // 1e308 s once became a run of 0 s that exited 0 (the nanosecond count overflowed).
  for (const std::string d : {"1e308", "1e10", ".inf", "nan", "-1", "0"})
    EXPECT_THAT(
        text_problems("graph: g\nclock: sim\nduration: " + d + "\ncomponents: []\n"),
        ElementsAre(HasSubstr(
            "g.yaml:3:11: duration must be a positive number of seconds, at most 1000000000")))
        << d;
  CheckedGraph g;
  ASSERT_TRUE(text_problems("graph: g\nclock: sim\nduration: 1e9\ncomponents: []\n", &g).empty());
  EXPECT_EQ(g.graph.duration, std::chrono::seconds(1000000000));
}

TEST(GraphCheck, AnArgumentsDefaultIsSubstitutedAndOneUnsetIsAnError) {
  unsetenv("HUBOT_TEST_NOPE_UNSET");
  // It stayed literal: a recording named rec_${HUBOT_TEST_NOPE_UNSET}.mcap.
  const std::string text =
      "graph: g\nargs:\n  out: {default: 'rec_${HUBOT_TEST_NOPE_UNSET}.mcap'}\n"
      "components:\n  - {name: gen, type: motion_generator, params: {frame: '${out}'}}\n";
  EXPECT_THAT(text_problems(text),
              ElementsAre(StartsWith("g.yaml:3:18: '${HUBOT_TEST_NOPE_UNSET}' is not set")));
  setenv("HUBOT_TEST_NOPE_UNSET", "7", 1);
  CheckedGraph g;
  EXPECT_TRUE(text_problems(text, &g).empty());
  unsetenv("HUBOT_TEST_NOPE_UNSET");
  ASSERT_EQ(g.graph.components.size(), 1u);
  EXPECT_EQ(g.graph.components[0].params.at(0).value.Scalar(), "rec_7.mcap");
  // An argument before it, and a default of its own, resolve it; given on the command line, the
  // default is not read at all.
  EXPECT_TRUE(
      text_problems(
          "graph: g\nargs:\n  n: 7\n  out: {default: 'rec_${n}_${m:-x}.mcap'}\n"
          "components:\n  - {name: gen, type: motion_generator, params: {frame: '${out}'}}\n",
          &g)
          .empty());
  EXPECT_EQ(g.graph.components.at(0).params.at(0).value.Scalar(), "rec_7_x.mcap");
  auto given = check_graph_text(text, "g.yaml", {{"out", "r.mcap"}}, catalog());
  EXPECT_TRUE(given.problems.empty());
  EXPECT_EQ(given.graph.components.at(0).params.at(0).value.Scalar(), "r.mcap");
}

TEST(GraphCheck, ASoleWriterDeclaredInItsSpecGuardsEveryReaderAndRefusesASecondWriter) {
  // arbiter/state: the arbiter declares itself its one writer. A second writer in the graph is
  // refused; every reader of it, in the graph or not, guards it.
  const std::string two =
      "graph: g\ncomponents:\n  - {name: arbiter, type: arbiter}\n  - {name: other, type: "
      "arbiter}\n";
  EXPECT_THAT(text_problems(two),
              Contains(HasSubstr("topic 'arbiter/state' takes a single writer (its QoS, or its "
                                 "writer's declaration) but has 2 writers: 'arbiter', 'other'")));
  CheckedGraph g;
  EXPECT_THAT(text_problems("graph: g\nexternal: [arbiter/state, robot/measured_cp]\ncomponents:\n "
                            " - {name: renderer, type: haptic_renderer}\n",
                            &g),
              ElementsAre());
  bool guarded = false, servo_guarded = false;
  for (const auto& c : g.components)
    for (const auto& port : c.ports) {
      if (port.topic == "arbiter/state") guarded = port.qos.single_writer;
      if (port.topic == "masters/servo_cf") servo_guarded = port.qos.single_writer;
    }
  EXPECT_TRUE(guarded) << "the renderer reads arbiter/state guarded, with no arbiter in the graph";
  EXPECT_TRUE(servo_guarded) << "its own masters/servo_cf, declared sole";
}
