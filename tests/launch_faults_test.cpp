// A launch that survives its helpers: each process group's death handled by its policy
// (`processes:`, on_exit alarm | restart | stop_graph), a process that never started stopping the
// launch, a discovery server that does not start stopping it before any component, and the
// recorder naming each session (and each restart) by its start. Processes killed with SIGKILL,
// as a crash or `kill -9` does.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <chrono>
#include <regex>
#include <thread>

#include "cli_support.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

std::string write_graph(const std::string& text) {
  const std::string f = temp_path(".yaml");
  std::ofstream(f) << text;
  return f;
}

/// A talker in `control` and a listener in `helper`, with the given `processes:` section.
std::string helper_graph(const std::string& processes) {
  return write_graph(
      "graph: faults\ndomain: " + domain() + "\n" + processes +
      "components:\n"
      "  - {name: talker, type: test_talker, process: control, params: {rate: 100}}\n"
      "  - {name: listener, type: test_listener, process: helper}\n");
}

/// Waits (up to 20 s) until the launch's output says `what`.
bool wait_for(const Background& b, const std::string& what) {
  for (int i = 0; i < 400; ++i) {
    if (b.output().find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

/// Waits (up to 30 s) until the launch's output says `what` `n` times.
bool wait_for_count(const Background& b, const std::string& what, int n) {
  for (int i = 0; i < 600; ++i) {
    const std::string out = b.output();
    int seen = 0;
    for (auto at = out.find(what); at != std::string::npos; at = out.find(what, at + 1)) ++seen;
    if (seen >= n) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

pid_t wait_child(const Background& b, const std::string& group) {
  for (int i = 0; i < 400; ++i) {
    if (const pid_t p = child_running(b.pid(), group); p > 0) return p;
    std::this_thread::sleep_for(50ms);
  }
  return -1;
}

TEST(LaunchFaults, AHelperKilledHardIsAnAlarmAndTheRestOfTheGraphRunsOn) {
  // Once, any process ending ended every other: a recorder killed took teleoperation with it.
  Background launch("launch " + helper_graph("") + " --duration 6");
  ASSERT_TRUE(wait_for(launch, "process 'helper': 1 components running")) << launch.output();
  const pid_t helper = wait_child(launch, "local/helper");
  ASSERT_GT(helper, 0) << launch.output();
  std::this_thread::sleep_for(1s);
  ::kill(helper, SIGKILL);
  ASSERT_TRUE(wait_for(launch,
                       "ALARM: process 'local/helper' died (killed by signal 9 (Killed)); the rest "
                       "of the graph runs "
                       "on without it"))
      << launch.output();
  EXPECT_GT(child_running(launch.pid(), "local/control"), 0) << "the control process runs on";
  const int status = launch.wait();
  const std::string out = launch.output();
  EXPECT_EQ(status, 137) << "the launch says something died: " << out;
  // The control process ran its whole duration, and ended by it.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m, std::regex("process 'control', wall clock, ([0-9.]+) s graph time")))
      << out;
  EXPECT_GT(std::stod(m[1]), 5.5) << out;
  EXPECT_THAT(
      out,
      HasSubstr("launch processes: 'local/helper' died 1 time(s), restarted 0 (on_exit: alarm)"));
}

TEST(LaunchFaults, AHelperThatRestartsIsStartedAgainUpToItsLimit) {
  Background launch("launch " +
                    helper_graph("processes:\n  helper: {on_exit: restart, max_restarts: 1}\n") +
                    " --duration 20");
  ASSERT_TRUE(wait_for(launch, "process 'helper': 1 components running")) << launch.output();
  const pid_t first = wait_child(launch, "local/helper");
  ASSERT_GT(first, 0);
  ::kill(first, SIGKILL);
  ASSERT_TRUE(wait_for(launch,
                       "died (killed by signal 9 (Killed)); restarting it (restart 1 of 1); the "
                       "rest of the graph runs on"))
      << launch.output();
  // Started again: a new process, running.
  pid_t second = -1;
  for (int i = 0; i < 400 && (second <= 0 || second == first); ++i) {
    second = child_running(launch.pid(), "local/helper");
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_GT(second, 0);
  ASSERT_NE(second, first);
  // Once it runs again (it said so after its handshake), kill it again: no restart is left.
  ASSERT_TRUE(wait_for_count(launch, "process 'helper': 1 components running", 2))
      << launch.output();
  ::kill(second, SIGKILL);
  ASSERT_TRUE(wait_for(launch,
                       "died (killed by signal 9 (Killed)) after 1 restarts; the rest of the graph "
                       "runs on without it"))
      << launch.output();
  EXPECT_GT(child_running(launch.pid(), "local/control"), 0);
  launch.stop();
  EXPECT_THAT(
      launch.output(),
      HasSubstr("launch processes: 'local/helper' died 2 time(s), restarted 1 (on_exit: restart)"));
}

TEST(LaunchFaults, AProcessWhosePolicyIsStopGraphStopsTheGraph) {
  Background launch("launch " +
                    helper_graph("processes:\n  local/control: {on_exit: stop_graph}\n") +
                    " --duration 30");
  ASSERT_TRUE(wait_for(launch, "process 'control': 1 components running")) << launch.output();
  ASSERT_TRUE(wait_for(launch, "process 'helper': 1 components running"))
      << "both run before one is killed: " << launch.output();
  const pid_t control = wait_child(launch, "local/control");
  ASSERT_GT(control, 0);
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(control, SIGKILL);
  EXPECT_EQ(launch.wait(), 137);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s)
      << "the helper was stopped, not left for the duration";
  EXPECT_THAT(launch.output(), HasSubstr("ALARM: process 'local/control' died (killed by signal 9 "
                                         "(Killed)); on_exit: stop_graph stops the graph"));
  EXPECT_THAT(launch.output(), HasSubstr("process 'helper', wall clock"))
      << "the helper stopped cleanly, with its summary";
}

TEST(LaunchFaults, AProcessThatNeverStartsStopsTheLaunchWhateverItsPolicy) {
  const std::string g =
      write_graph("graph: faults\ndomain: " + domain() +
                  "\nprocesses:\n  slow: {on_exit: restart}\n"
                  "components:\n"
                  "  - {name: talker, type: test_talker, process: control, params: {rate: 100}}\n"
                  "  - {name: rec, type: recorder, process: slow, params: {output: " +
                  scratch_dir() + "/no/such/folder/r.mcap, all: true}}\n");
  const auto r = run("launch " + g + " --duration 20");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("process 'local/slow' ended before it started (exit 1): launch stopped"));
  EXPECT_THAT(r.out, Not(HasSubstr("restarting it")));
}

TEST(LaunchFaults, AGraphNamesAProcessPolicyOnlyForAProcessItHas) {
  const auto r =
      run("graph check " +
          helper_graph("processes:\n  slwo: {on_exit: restart}\n  helper: {on_exit: reboot}\n"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(
      r.out,
      HasSubstr(
          ":5:21: process 'helper': on_exit must be restart, alarm or stop_graph, got 'reboot'"));
  EXPECT_THAT(
      r.out,
      HasSubstr(
          ":4:3: processes: no process 'slwo' in the graph (its processes: control, helper)"));
}

TEST(LaunchFaults, ADiscoveryServerThatCannotStartStopsTheLaunchByNameBeforeAnyComponent) {
  // Its port taken by another program: once, the launch went on, and no participant found another.
  const int taken = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(taken, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ASSERT_EQ(::bind(taken, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ASSERT_EQ(::getsockname(taken, reinterpret_cast<sockaddr*>(&a), &len), 0);
  const int port = ntohs(a.sin_port);
  const std::string g =
      write_graph("graph: faults\ndomain: " + domain() +
                  "\nhosts:\n  console: {address: 127.0.0.1}\n"
                  "discovery: {server: console, port: " +
                  std::to_string(port) +
                  "}\n"
                  "components:\n"
                  "  - {name: talker, type: test_talker, host: console, process: control, params: "
                  "{rate: 100}}\n"
                  "  - {name: listener, type: test_listener, host: console, process: helper}\n");
  const auto r = run("launch " + g + " --duration 10");
  ::close(taken);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(
      r.out, HasSubstr("the discovery server on host 'console' (127.0.0.1:" + std::to_string(port) +
                       ") did not start (exit 1): launch stopped before any component"));
  EXPECT_THAT(r.out, Not(HasSubstr("components running")));
}

TEST(LaunchFaults, TheRecorderNamesEachSessionAndEachRestartByItsStart) {
  const std::string dir = scratch_dir() + "/sessions";
  std::filesystem::create_directories(dir);
  const std::string g =
      write_graph("graph: faults\ndomain: " + domain() + "\nclock: sim\n" +
                  "components:\n"
                  "  - {name: talker, type: test_talker, params: {rate: 100, count: 20}}\n"
                  "  - {name: rec, type: recorder, params: {output: \"" +
                  dir + "/rig_{stamp}.mcap\", all: true}}\n");
  // Two sessions that start in the same second of the graph's clock: two files, neither refused.
  for (int i = 0; i < 2; ++i) {
    const auto r = run("launch " + g + " --duration 1 --clock-origin 2026-12-24T19:30:05Z");
    EXPECT_EQ(r.status, 0) << r.out;
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/rig_20261224_193005.mcap"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/rig_20261224_193005_2.mcap"));
}

}  // namespace

namespace {

TEST(LaunchFaults, AHostOfOneProcessThatRestartsIsSupervisedToo) {
  // The vision machine runs one process: restarted when it dies, as its policy says.
  const std::string g = write_graph("graph: faults\ndomain: " + domain() +
                                    "\nprocesses:\n  main: {on_exit: restart, max_restarts: 2}\n"
                                    "components:\n"
                                    "  - {name: talker, type: test_talker, params: {rate: 100}}\n");
  Background launch("launch " + g + " --duration 20");
  ASSERT_TRUE(wait_for(launch, "process 'main': 1 components running")) << launch.output();
  const pid_t first = wait_child(launch, "local/main");
  ASSERT_GT(first, 0) << "supervised by the launch: " << launch.output();
  ::kill(first, SIGKILL);
  ASSERT_TRUE(wait_for(launch, "restarting it (restart 1 of 2)")) << launch.output();
  launch.stop();
}

}  // namespace
