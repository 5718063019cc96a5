// Launching through the hubot command line: process groups that die with their launch, graphs
// whose errors are clear, hosts (what crosses between them, their clocks, their addresses),
// and the pedals' test.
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
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/runtime/testing/harness.hpp"

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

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
  return close != std::string::npos && close + 2 < line.size() &&
         line[close + 2] == 'Z';  // a zombie has ended
}

TEST(CliLaunch, ProcessGroupsDieWithTheirLaunchEvenAfterKillNine) {
  // Once: after `kill -9` of a multi-process launch its groups ran on, adopted by init.
  Background launch("launch " + kGraphs +
                    "/two_processes.yaml --duration 60 --arg TEST_DOMAIN=" + domain());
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

TEST(CliGraph, WhatWasSilentlyAcceptedOrVagueIsAClearError) {
  const std::string dir = temp_path("_silent");
  std::filesystem::create_directories(dir);
  auto graph = [&](const std::string& name, const std::string& text) {
    return run("graph check " + write_text(dir, name, text));
  };
  const std::string talker = "  - {name: m, type: motion_generator}\n";
  auto r = graph("empty_type.yaml", "graph: g\ncomponents:\n  - {name: m, type: ''}\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("empty_type.yaml:3:21: component 'm' has an empty 'type:'"))
      << r.out;
  r = graph(
      "dash.yaml",
      "graph: g\ncomponents:\n  - {name: m, type: motion_generator, params: {rate: '${:-5}'}}\n");
  EXPECT_THAT(r.out, HasSubstr("'${:-5}' names no argument")) << r.out;
  r = graph(
      "braces.yaml",
      "graph: g\ncomponents:\n  - {name: m, type: motion_generator, params: {rate: '${}'}}\n");
  EXPECT_THAT(r.out, HasSubstr("'${}' names no argument")) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("--arg =VALUE")));
  r = graph("override.yaml",
            "graph: g\nqos_overrides: {no/such_topic: sensor}\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("override.yaml:2:17: qos override of 'no/such_topic': no component "
                               "of the graph reads or writes it"))
      << r.out;
  r = graph("external.yaml", "graph: g\nexternal: [robot/measured_cp]\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("external.yaml:2:12: 'robot/measured_cp' is declared external, but "
                               "'m' of the graph publishes it"))
      << r.out;
  r = graph("cycle.yaml",
            "graph: g\nqos_profiles:\n  a: {base: b}\n  b: {base: a}\ncomponents:\n" + talker);
  EXPECT_THAT(r.out, HasSubstr("QoS profile 'a': its base 'b' is defined after it (a cycle?)"))
      << r.out;
  r = graph(
      "home.yaml",
      "graph: g\ncomponents:\n  - {name: r, type: sim_raven, params: {left_home: [0.02, 0.09]}}\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("home.yaml:3:41: parameter 'left_home' of component 'r' (sim_raven) "
                               "must hold 3 numbers, not 2"))
      << r.out;
  EXPECT_THAT(r.out, HasSubstr("must hold 3 numbers, not 2")) << r.out;
  // A list through an argument: `--arg home=[x, y, z]` gives the list, checked like one.
  const std::string listed =
      write_text(dir, "listed.yaml",
                 "graph: g\nargs: {home: '[0.02, 0.09, -0.06]'}\ncomponents:\n"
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
    EXPECT_THAT(r.out,
                HasSubstr("seconds: a number above 0 to 1e+07, not '" + std::string(d) + "'"))
        << r.out;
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
  r =
      run("topic pub vision/landmarks hubot::msg::Landmarks '{items: [{id: 2, confidence: "
          "1e300}]}' --domain " +
          domain());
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
  EXPECT_THAT(rig.out, HasSubstr("discovery: server 0 on host 'console' at 192.168.50.1:11811, run "
                                 "by 'hubot launch --host console'"));
  EXPECT_THAT(
      rig.out,
      MatchesRegex(
          "(.|\n)*vision/landmarks +vision -> console +sensor +30 Hz x 200 B +6.0 kB/s(.|\n)*"));
  EXPECT_THAT(rig.out, Not(HasSubstr("camera/stereo")))
      << "the raw images stay on the vision machine";
  const auto moved = run("graph check " + std::string(HUBOT_LAUNCH_CONFIGS) +
                         "/rig.yaml --host-address console=10.1.2.3 --arg discovery_server=");
  ASSERT_EQ(moved.status, 0) << moved.out;
  EXPECT_THAT(moved.out, HasSubstr("console      10.1.2.3"));
  EXPECT_THAT(moved.out, HasSubstr("discovery: multicast"));
  // Raw stereo pairs recorded on the other machine: said, with the remedy.
  const std::string g = temp_path(".yaml");
  std::ofstream(g)
      << "graph: g\nhosts: {a: 10.0.0.1, b: 10.0.0.2}\ncomponents:\n"
         "  - {name: cam, type: sim_camera, host: a}\n"
         "  - {name: rec, type: recorder, host: b, params: {output: x.mcap, all: true}}\n";
  const auto raw = run("graph check " + g);
  ASSERT_EQ(raw.status, 0) << raw.out;
  EXPECT_THAT(raw.out, HasSubstr("warning: camera/stereo takes 55.3 MB/s across the link: send "
                                 "images compressed (jpeg_quality)"));
}

// The masters' driver is a plugin kind: its parameters declared by the driver, listed by
// `component describe`, checked by `graph check` where the driver is (the rig's Touch driver
// here is the one built against the test stand-in for the HD library).
TEST(CliHosts, TheMastersDriverParametersAreDescribedAndCheckedWhereTheDriverIs) {
  const std::string rig = std::string(HUBOT_LAUNCH_CONFIGS) + "/rig.yaml";
  const std::string with_driver = std::string("env HUBOT_COMPONENT_PATH=") + HUBOT_TEST_DRIVER_DIR;
  auto r = run("graph check " + rig);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              ContainsRegex(
                  "warning: .*rig.yaml:[0-9]+:[0-9]+: component 'masters' \\(haptic_renderer\\): "
                  "device 'openhaptics': "
                  "no libhubot_haptic_openhaptics.so in .*: its parameters are not checked here"));
  r = run("graph check " + rig, with_driver);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("warning: "))) << "checked";
  r = run("graph check " + rig + " --arg 'right_master=Left Device' --arg haptic_device=sim_touch");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(
      r.out,
      HasSubstr(
          "component 'masters' (haptic_renderer): device_params: sim_touch has no parameter 'left' "
          "(parameters: hand_stiffness, lag, max_force, workspace)"));
  const std::string g = temp_path(".yaml");
  std::ofstream(g) << "graph: g\ncomponents:\n"
                      "  - {name: m, type: haptic_renderer, params: {device: openhaptics, "
                      "device_params: [max_force=9]}}\n";
  r = run("graph check " + g, with_driver);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr(".yaml:3:68: component 'm' (haptic_renderer): device_params: "
                               "openhaptics parameter 'max_force' is 9, "
                               "outside the allowed range [0, 3.3] N"));
  r = run("component describe haptic_renderer", with_driver);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("device: the drivers on this machine (libhubot_haptic_*.so), their "
                               "parameters set in device_params:"));
  EXPECT_THAT(
      r.out, HasSubstr("  openhaptics: two Geomagic Touch masters through the OpenHaptics HD API"));
  EXPECT_THAT(
      r.out,
      ContainsRegex("    left +string +default Left Device +the left Touch's name in Touch Setup"));
  EXPECT_THAT(r.out, HasSubstr("  sim_touch: two simulated Geomagic Touch masters"));
}

// Another host's clock set apart (faketime moves the system clock of the one process it runs):
// its samples arrive "before" they were stamped, and the receiving graph says so, once, with
// the remedy. The same samples from a clock that agrees: nothing said.
TEST(CliHosts, AWriterWhoseClockIsAheadIsNamedAtLaunch) {
  const std::string g = temp_path(".yaml");
  const std::string d = std::to_string(hubot::testing::isolated_domain());
  std::ofstream(g) << "graph: g\nclock: wall\ndomain: " << d
                   << "\nexternal: [robot/measured_cp]\ncomponents:\n"
                      "  - {name: monitor, type: motion_monitor}\n";
  const std::string sample =
      "robot/measured_cp hubot::msg::RobotState '{valid: true}' --rate 100 --count 300 --domain " +
      d;
  for (const bool apart : {true, false}) {
    Background graph("launch " + g + " --duration 6");
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    const auto pub = run("topic pub " + sample, apart ? "faketime -f +2s" : "");
    ASSERT_EQ(pub.status, 0) << pub.out;
    graph.wait();
    const std::string log = graph.output();
    if (apart) {
      EXPECT_THAT(log, ContainsRegex("clock: the samples of 'robot/measured_cp' arrive "
                                     "(19|20)[0-9][0-9] ms before their writer stamped them: "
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
  EXPECT_THAT(r.out, HasSubstr("host 'vision' is at 10.77.0.2 in " + graph +
                               ", but this machine has no such address"));
  EXPECT_THAT(r.out, HasSubstr("give --host-address vision=ADDR"));
  r = run("launch " + graph + " --host vision --host-address vision");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--host-address 'vision' is not NAME=ADDR"));
  r = run("launch " + graph + " --host vision --host-address visoin=127.0.0.1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--host-address visoin=127.0.0.1: the graph names no host 'visoin' "
                               "(hosts: console, vision)"));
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
  Background test("pedals test " + unit + " " + engage +
                  " --kind pipe --engage-key 97 --duration 20");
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
  EXPECT_THAT(
      out, HasSubstr("key 16 down on " + unit + ": no pedal (give it with --takeover-key, ...)"));
  EXPECT_THAT(out, HasSubstr("key 48 up on " + unit + ": collaborate\ndown: engage\n"));
  EXPECT_THAT(out, HasSubstr(engage + " lost: end of input\ndown: (a device is gone: takeover)"));
  const auto bad = run("pedals test " + unit + " --takeover-key 48");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_THAT(bad.out,
              HasSubstr("hubot: pedals test: two pedals on key 48: takeover and collaborate"));
  const auto none = run("pedals test " + unit + ".missing");
  EXPECT_EQ(none.status, 1) << none.out;
  EXPECT_THAT(none.out,
              HasSubstr("'" + unit + ".missing' cannot be opened: No such file or directory"));
}
