// The fault rehearsal of the rig's process split (launch_configs/sim_rig_split.yaml, as
// rig.yaml): each process killed with SIGKILL mid-trial on the simulated rig, on the wall clock.
// The control process keeps teleoperation unless it is the one killed; a helper is restarted;
// the recording survives or is recoverable; the arbiter says what happened. Whole graphs in real
// time: REAL_TIME (tests/CMakeLists.txt).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <functional>
#include <map>
#include <regex>
#include <thread>

#include "cli_run.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

bool wait_for(const Background& b, const std::string& what, std::chrono::seconds within = 60s) {
  const auto end = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < end) {
    if (b.output().find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

/// What the arbiter published, as a recording has it: `what` of each state, each change once.
std::vector<std::string> arbiter_says(const std::string& file,
                                      const std::function<std::string(const YAML::Node&)>& what) {
  std::vector<std::string> out;
  std::map<std::uint16_t, std::string> topics;
  hubot::bag::scan(file, {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
                          [&](const hubot::bag::Message& m) {
                            if (topics[m.channel_id] != "arbiter/state") return;
                            const std::string said = what(hubot::cdr::decode(
                                hubot::type_library(), "hubot::msg::ArbiterState", m.data.data(),
                                m.data.size()));
                            if (out.empty() || out.back() != said) out.push_back(said);
                          }});
  return out;
}

/// Its modes and reasons.
std::vector<std::string> reasons_in(const std::string& file) {
  return arbiter_says(file, [](const YAML::Node& s) {
    return s["mode"].as<std::string>() + ": " + s["reason"].as<std::string>();
  });
}

/// Its alarms: what the launch said of the other processes.
std::vector<std::string> alarms_in(const std::string& file) {
  return arbiter_says(file, [](const YAML::Node& s) { return s["alarm"].as<std::string>(); });
}

/// The recordings of the session in `dir`, oldest first.
std::vector<std::string> recordings_in(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mcap") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Rehearsal {
  std::string dir = temp_path("_rehearsal");
  std::unique_ptr<Background> rig;
  Rehearsal() {
    std::filesystem::create_directories(dir + "/recordings");
    EXPECT_EQ(run("demo generate --count 6 --seed 1 -o " + dir + "/demos").status, 0);
    EXPECT_EQ(run("learn " + dir + "/demos/*.csv -o " + dir + "/task.yaml").status, 0);
    rig = std::make_unique<Background>(
        "launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_rig_split.yaml --arg HUBOT_DOMAIN=" +
        std::to_string(hubot::testing::isolated_domain()) + " --arg model=" + dir +
        "/task.yaml --arg record=" + dir + "/recordings/rig_{stamp}.mcap --duration 90");
  }
  /// Once every process runs and the trial is under way: kills `group` with SIGKILL.
  void kill_mid_trial(const std::string& group) {
    for (const char* p :
         {"process 'control'", "process 'slow'", "process 'robot'", "process 'main'"})
      ASSERT_TRUE(wait_for(*rig, p)) << rig->output();
    std::this_thread::sleep_for(6s);  // the surgeon is at work, the path anchored on the sites seen
    const pid_t pid = child_running(rig->pid(), group);
    ASSERT_GT(pid, 0) << group << "\n" << rig->output();
    ::kill(pid, SIGKILL);
  }
};

TEST(FaultRehearsal, TheSlowProcessKilledIsRestartedAndTeleoperationNeverStops) {
  Rehearsal r;
  r.kill_mid_trial("console/slow");
  ASSERT_TRUE(wait_for(
      *r.rig,
      "process 'console/slow' died (killed by signal 9 (Killed)); restarting it (restart 1 of 5)"))
      << r.rig->output();
  const int status = r.rig->wait();
  const std::string out = r.rig->output();
  EXPECT_EQ(status, 137) << "a death is reported in the exit status: " << out;
  // The control process went on: the surgeon completed the task, and the graph ended by it.
  EXPECT_THAT(out, HasSubstr("the simulated surgeon completed the task"));
  EXPECT_THAT(out, Not(HasSubstr("did not complete the task")));
  // Two recordings: the one killed (recoverable), and the restarted recorder's own.
  const auto files = recordings_in(r.dir + "/recordings");
  ASSERT_EQ(files.size(), 2u) << out;
  const auto recovered = run("bag recover " + files[0] + " -o " + r.dir + "/recovered.mcap");
  EXPECT_EQ(recovered.status, 0) << recovered.out;
  EXPECT_FALSE(reasons_in(r.dir + "/recovered.mcap").empty());
  EXPECT_EQ(run("bag info " + files[1]).status, 0) << "the restarted recorder closed its file";
  EXPECT_FALSE(reasons_in(files[1]).empty());
  // Shown to the surgeon: the arbiter's state said the slow process died while it was being
  // restarted (in its log: no recorder ran then), then that it runs again (for 10 s).
  EXPECT_THAT(out, HasSubstr("[warning] ALARM: console/slow died (killed by signal 9 (Killed)): "
                             "restarting it (restart 1 of 5)"));
  const auto alarms = alarms_in(files[1]);
  EXPECT_THAT(alarms, ::testing::Contains("ALARM: console/slow runs again (restart 1 of 5, after "
                                          "it died: killed by signal 9 (Killed))"))
      << ::testing::PrintToString(alarms);
}

TEST(FaultRehearsal, TheVisionProcessKilledStopsAutomationAtOnceAndIsRestarted) {
  Rehearsal r;
  r.kill_mid_trial("vision/main");
  ASSERT_TRUE(wait_for(
      *r.rig,
      "process 'vision/main' died (killed by signal 9 (Killed)); restarting it (restart 1 of 5)"))
      << r.rig->output();
  r.rig->wait();
  const std::string out = r.rig->output();
  EXPECT_THAT(out, HasSubstr("the simulated surgeon completed the task")) << out;
  const auto files = recordings_in(r.dir + "/recordings");
  ASSERT_EQ(files.size(), 1u) << out;
  bool said = false;
  for (const auto& what : reasons_in(files[0]))
    said = said || what ==
                       "MODE_FULLY_MANUAL: no landmarks for 0.5 s (vision gone?): no automated "
                       "motion without them";
  EXPECT_TRUE(said) << "the arbiter did not say vision was gone";
}

TEST(FaultRehearsal, TheControlProcessKilledStopsTheGraphAndTheRecordingIsClosed) {
  Rehearsal r;
  const auto t0 = std::chrono::steady_clock::now();
  r.kill_mid_trial("console/control");
  EXPECT_EQ(r.rig->wait(), 137);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 60s);
  const std::string out = r.rig->output();
  EXPECT_THAT(out, HasSubstr("ALARM: process 'console/control' died (killed by signal 9 (Killed)); "
                             "on_exit: stop_graph stops the graph"));
  const auto files = recordings_in(r.dir + "/recordings");
  ASSERT_EQ(files.size(), 1u) << out;
  EXPECT_EQ(run("bag info " + files[0]).status, 0) << "closed by the recorder, no recovery needed";
}

}  // namespace
