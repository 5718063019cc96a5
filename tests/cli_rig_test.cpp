// The simulated rig through the hubot command line: the Raven bridge and simulated Raven over
// UDP, manual versus Hubot trials, a takeover and a step back mid-trial, trial progress.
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

/// A simulated peg transfer on DIR/task.yaml with `args`, its report DIR/NAME.yaml and its
/// recording DIR/NAME.mcap.
auto sim_trial(const std::string& dir, const std::string& name, const std::string& args) {
  return run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" +
             dir + "/task.yaml " + args + " --arg report=" + dir + "/" + name +
             ".yaml --arg record=" + dir + "/" + name + ".mcap");
}

TEST(CliRaven, TheShippedBridgeAndSimulatedRavenGraphsTalkOverUdp) {
  // The two graphs as a user launches them, in two processes, on free ports; the launch
  // summaries show the link's counters.
  const std::string ports = "--arg command_port=36110 --arg state_port=36111";
  Background raven("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_raven.yaml " + ports +
                   " --duration 3");
  const auto bridge =
      run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
          "/raven_bridge.yaml --arg raven_port=36110 --arg state_port=36111 --duration 2");
  EXPECT_EQ(raven.wait(), 0) << raven.output();
  EXPECT_EQ(bridge.status, 0) << bridge.out;
  EXPECT_THAT(
      bridge.out,
      MatchesRegex("(.|\n)*counters: log lines dropped 0, robot/measured_cp dropped 0, sent "
                   "[0-9]{4}, states [0-9]{3,4}, link losses 0, states missed 0,(.|\n)*"))
      << bridge.out;
  EXPECT_THAT(
      raven.output(),
      MatchesRegex(
          "(.|\n)*counters: received [0-9]{4}, applied [0-9]{4}, states sent [0-9]{4}(.|\n)*"))
      << raven.output();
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
  for (const auto& s : YAML::LoadFile(dir + "/task.yaml")["surgemes"])
    automated_surgemes += s["label"].as<std::string>() == "AUTOMATED";
  ASSERT_EQ(automated_surgemes, 4);
  YAML::Node trial[2];
  for (const std::string seed : {"101", "100"}) {
    SCOPED_TRACE("seed " + seed);
    for (int on = 0; on < 2; ++on) {
      const std::string name = dir + (on ? "/hubot" : "/manual");
      const auto r = sim_trial(dir, on ? "hubot" : "manual",
                               std::string("--arg hubot=") + (on ? "true" : "false") +
                                   " --arg seed=" + seed + " --arg overwrite=true");
      ASSERT_EQ(r.status, 0) << r.out;
      EXPECT_THAT(
          r.out,
          HasSubstr("stopped by component 'surgeon': the simulated surgeon completed the task"));
      // The default estimator of task progress: the forward algorithm over the CHMM states, on
      // every path taken (the camera's sites re-anchor it).
      std::smatch paths;
      ASSERT_TRUE(std::regex_search(
          r.out, paths,
          std::regex(
              "guiding paths taken ([0-9]+), of them followed by the forward algorithm ([0-9]+)")));
      EXPECT_GE(std::stoi(paths[1]), 1);
      EXPECT_EQ(paths[1], paths[2]);
      trial[on] = YAML::LoadFile(name + ".yaml");
      EXPECT_TRUE(trial[on]["completed"].as<bool>());
    }
    EXPECT_LT(trial[1]["time_s"].as<double>(), trial[0]["time_s"].as<double>())
        << "Hubot is faster";
    for (int arm = 0; arm < 2; ++arm)
      EXPECT_LE(trial[1]["master_distance_m"][arm].as<double>(),
                0.6 * trial[0]["master_distance_m"][arm].as<double>())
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
                      const YAML::Node f =
                          hubot::cdr::decode(hubot::type_library(), "hubot::msg::HapticForce",
                                             m.data.data(), m.data.size());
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
  const auto windowed =
      sim_trial(dir, "windowed",
                "--arg hubot=true --arg progress=windowed --arg seed=100 --arg overwrite=true");
  ASSERT_EQ(windowed.status, 0) << windowed.out;
  EXPECT_THAT(windowed.out, HasSubstr("of them followed by the forward algorithm 0"));
  const YAML::Node w = YAML::LoadFile(dir + "/windowed.yaml");
  EXPECT_TRUE(w["completed"].as<bool>());
  EXPECT_LT(w["time_s"].as<double>(), trial[0]["time_s"].as<double>())
      << "Hubot with the windowed search is faster too";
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
  const auto r = sim_trial(dir, "trial", "--arg takeover_at=6");
  ASSERT_EQ(r.status, 0) << r.out;
  const YAML::Node trial = YAML::LoadFile(dir + "/trial.yaml");
  EXPECT_TRUE(trial["completed"].as<bool>());
  double manual_from = -1, manual_to = -1;
  for (const auto& m : trial["modes"]) {
    const double t = m["t"].as<double>();
    if (manual_from < 0 && t > 1 && m["mode"].as<std::string>() == "FULLY_MANUAL")
      manual_from = t;
    else if (manual_from > 0 && manual_to < 0)
      manual_to = t;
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
  hubot::bag::scan(
      dir + "/trial.mcap",
      {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
       [&](const hubot::bag::Message& m) {
         const std::string& topic = topics[m.channel_id];
         if (topic == "arbiter/state") {
           const YAML::Node s = hubot::cdr::decode(
               hubot::type_library(), "hubot::msg::ArbiterState", m.data.data(), m.data.size());
           const bool now_manual = s["mode"].as<std::string>() == "MODE_FULLY_MANUAL";
           if (now_manual && !manual) manual_periods.push_back({m.log_time, UINT64_MAX});
           if (!now_manual && manual && !manual_periods.empty())
             manual_periods.back().second = m.log_time;
           manual = now_manual;
         } else if (topic == "masters/servo_cf") {
           const YAML::Node f = hubot::cdr::decode(hubot::type_library(), "hubot::msg::HapticForce",
                                                   m.data.data(), m.data.size());
           std::array<double, 6> v{};
           for (int a = 0; a < 2; ++a)
             for (int c = 0; c < 3; ++c)
               v[static_cast<std::size_t>(3 * a + c)] =
                   f["force"][a][std::string(1, "xyz"[c])].as<double>();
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
          seen << "\n  " << (t - begin) / 1000 << " us into fully manual: component " << k << " = "
               << v[k] << " N";
    }
  EXPECT_GT(checked, 2000) << "about 3 s of fully manual work at 1 kHz";
  EXPECT_EQ(nonzero, 0) << seen.str();

  // Beyond the paper: stepping back. Pressed 3.5 s in (haptic guidance in the second surgeme, the
  // left tool at the object), the path index goes back to the start of the first surgeme at
  // once. That phase is automated, but a tool is within the safety distance of site 2: the
  // arbiter stays in guidance (automation only while nothing interacts), the tracker finds the
  // tools again where they are, and the task is still completed, every automated surgeme after.
  const auto b = sim_trial(dir, "back", "--arg step_back_at=3.5");
  ASSERT_EQ(b.status, 0) << b.out;
  const YAML::Node back = YAML::LoadFile(dir + "/back.yaml");
  EXPECT_TRUE(back["completed"].as<bool>());
  int automated_after = 0;
  for (const auto& m : back["modes"])
    automated_after += m["t"].as<double>() > 3.5 && m["mode"].as<std::string>() == "AUTOMATED";
  EXPECT_EQ(automated_after, 3) << "the hand-over's, the placing's and the way home";
  std::uint32_t highest = 0, lowest_after = 0;
  bool went_back = false;
  double stepped_s = -1, automated_s = -1, first_s = -1;
  std::map<std::uint16_t, std::string> channels;
  hubot::bag::scan(
      dir + "/back.mcap",
      {nullptr, [&](const hubot::bag::Channel& c) { channels[c.id] = c.topic; },
       [&](const hubot::bag::Message& m) {
         if (channels[m.channel_id] != "arbiter/state") return;
         const YAML::Node st = hubot::cdr::decode(hubot::type_library(), "hubot::msg::ArbiterState",
                                                  m.data.data(), m.data.size());
         const double t = static_cast<double>(m.log_time) * 1e-9;
         if (first_s < 0) first_s = t;
         if (stepped_s < 0 &&
             st["reason"].as<std::string>() == "stepped back to the previous phase")
           stepped_s = t;
         if (stepped_s > 0 && automated_s < 0 && st["mode"].as<std::string>() == "MODE_AUTOMATED")
           automated_s = t;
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
