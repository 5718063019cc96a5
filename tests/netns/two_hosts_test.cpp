// The rig on two machines, as a user runs it: launch_configs/sim_two_hosts.yaml with host
// `vision` (the simulated endoscope and vision) in one network namespace and host `console` (the
// rest) in another, joined by a link of the test's own, on the wall clock. A trial end to end
// across the link; discovery through the discovery server with a host that starts late and one
// that restarts; faults on the link (delay, loss, a cut, a link that holds packets), each with
// its expected behaviour.
#include "two_hosts.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <regex>
#include <thread>

#include "../cli_run.hpp"
#include "../trial_checks.hpp"
#include "hubot/runtime/testing/harness.hpp"

using ::testing::HasSubstr;
using namespace std::chrono_literals;

namespace {

const std::string kGraph = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_two_hosts.yaml";

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// The lost count of `topic` in the recorder's table ("  topic | type | received | written |
/// lost").
long recorder_lost(const std::string& out, const std::string& topic) {
  std::smatch m;
  const std::regex row("\n  " + topic + " \\| [^|]+ \\| \\d+ \\| \\d+ \\| (\\d+)\n");
  return std::regex_search(out, m, row) ? std::stol(m[1]) : -1;
}

class TwoHostsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!TwoHosts::unavailable().empty()) return;
    model_ = new std::string(temp_path("_task.yaml"));
    const std::string demos = temp_path("_demos");
    ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + demos).status, 0);
    const Result r = run("learn " + demos + "/*.csv -o " + *model_);
    ASSERT_EQ(r.status, 0) << r.out;
  }
  void SetUp() override {
    const std::string why = TwoHosts::unavailable();
    // Root on Linux makes them (CI runs as root): a machine that cannot fails, never skips.
    if (!why.empty()) FAIL() << "two network namespaces cannot be made here: " << why;
    hosts_ = std::make_unique<TwoHosts>();
    std::printf("hosts: console %s in %s, vision %s in %s\n", hosts_->address(0).c_str(),
                hosts_->ns(0).c_str(), hosts_->address(1).c_str(), hosts_->ns(1).c_str());
  }

  using TwoHosts = hubot::testing::TwoHosts;

  /// What every launch of either part is given: the test's addresses and its own domain.
  std::string common(const std::string& extra = "") const {
    return kGraph + " --host-address console=" + hosts_->address(0) +
           " --host-address vision=" + hosts_->address(1) +
           " --arg HUBOT_DOMAIN=" + std::to_string(domain_) + extra;
  }
  std::unique_ptr<Background> vision(const std::string& extra = "") const {
    return std::make_unique<Background>("launch " + common(extra) + " --host vision --duration 100",
                                        hosts_->on(1));
  }
  std::string console_args(const std::string& extra) const {
    return "launch " + common(extra) + " --host console --arg model=" + *model_;
  }

  static std::string* model_;
  std::unique_ptr<TwoHosts> hosts_;
  int domain_ = hubot::testing::isolated_domain();
};
std::string* TwoHostsTest::model_ = nullptr;

TEST_F(TwoHostsTest, ATrialAcrossTheLinkAnchorsThePathOnTheLandmarksThatCross) {
  // Both sites 2 cm from where they were demonstrated: the simulated endoscope on the vision host
  // shows them there (and the simulated surgeon goes there); the path must follow what vision sees.
  const std::string moved = " --arg 'site2=[0.05, 0.08, -0.12]' --arg 'site3=[0.05, -0.02, -0.12]'";
  auto v = vision(moved);
  const Eigen::Vector3d site2(0.05, 0.08, -0.12), site3(0.05, -0.02, -0.12);
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  const auto before = hosts_->stats();
  const Result r =
      run(console_args(moved + " --arg record=" + rec + " --arg report=" + report), hosts_->on(0));
  const auto after = hosts_->stats();
  ASSERT_EQ(r.status, 0) << r.out << "\nvision host:\n" << v->output();
  EXPECT_EQ(v->stop(), 0) << v->output();
  const YAML::Node trial = YAML::LoadFile(report);
  EXPECT_TRUE(trial["completed"].as<bool>());
  EXPECT_TRUE(was_automated(trial)) << "Hubot guided and moved the tools";
  // The path is the model's on the sites vision saw across the link.
  const PathError e = path_error(rec, *model_, site2, site3);
  ASSERT_GT(e.points, 0u) << "a path of the model's length";
  EXPECT_LT(e.worst, 0.003) << "the path follows the sites seen on the vision host";

  // What crossed: the landmarks (their latency from the vision host's write to the console's
  // recorder), the overlay images, and the link's bytes each way.
  const auto samples = recorded(rec, {"vision/landmarks", "vision/overlay/compressed"});
  ASSERT_TRUE(samples.count("vision/landmarks"));
  const auto& lm = samples.at("vision/landmarks");
  EXPECT_GT(lm.size(), 150u) << "30 Hz for the length of a trial (fewer on a loaded machine)";
  std::vector<double> latency_ms;
  for (const auto& s : lm)
    latency_ms.push_back(static_cast<double>(s.log_time - s.publish_time) * 1e-6);
  const double seconds = static_cast<double>(lm.back().log_time - lm.front().log_time) * 1e-9;
  double overlay_bytes = 0;
  for (const auto& s : samples.at("vision/overlay/compressed"))
    overlay_bytes += s.value["data"].size();
  std::printf(
      "vision/landmarks across the link: %zu samples in %.1f s, latency p50 %.2f ms, p99 %.2f ms, "
      "max %.2f ms\n",
      lm.size(), seconds, percentile(latency_ms, 0.5), percentile(latency_ms, 0.99),
      percentile(latency_ms, 1.0));
  std::printf(
      "overlay images: %.1f kB/s of JPEG; the link: console->vision %.1f kB/s, vision->console "
      "%.1f kB/s\n",
      overlay_bytes / seconds / 1e3,
      static_cast<double>(after.bytes[0] - before.bytes[0]) / seconds / 1e3,
      static_cast<double>(after.bytes[1] - before.bytes[1]) / seconds / 1e3);
  EXPECT_GT(after.bytes[1] - before.bytes[1], 1000000u) << "the overlay images crossed";
}

TEST_F(TwoHostsTest, SecuredTheRigRunsAcrossTheLinkAndAToolOnTheLinkWithoutKeysHearsNothing) {
  // DDS Security (hubot security init): both hosts authenticate, their traffic across the link
  // is encrypted, and a participant without credentials on the vision host's side hears nothing.
  const std::string keys = temp_path("_keys");
  const Result init = run("security init " + kGraph +
                          " --arg HUBOT_DOMAIN=" + std::to_string(domain_) + " -o " + keys);
  ASSERT_EQ(init.status, 0) << init.out;
  auto v = vision(" --security " + keys);
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  Background console(
      console_args(" --security " + keys + " --arg record=" + rec + " --arg report=" + report),
      hosts_->on(0));
  std::this_thread::sleep_for(5s);
  const std::string d = " --domain " + std::to_string(domain_);
  const Result outsider =
      run("topic echo robot/measured_cp --type hubot::msg::RobotState --count 1 --timeout 4" + d,
          hosts_->on(1));
  EXPECT_THAT(outsider.out, HasSubstr("received 0 of 1 samples")) << outsider.out;
  const Result monitor = run(
      "topic echo robot/measured_cp --count 1 --timeout 5 --security " + keys + d, hosts_->on(1));
  EXPECT_EQ(monitor.status, 0) << monitor.out;
  EXPECT_THAT(monitor.out, HasSubstr("frame_id: task"))
      << "the monitor identity hears the console across the link";
  ASSERT_EQ(console.wait(), 0) << console.output() << "\nvision host:\n" << v->output();
  EXPECT_EQ(v->stop(), 0) << v->output();
  const YAML::Node trial = YAML::LoadFile(report);
  EXPECT_TRUE(trial["completed"].as<bool>());
  EXPECT_TRUE(was_automated(trial)) << "the path came from the landmarks that crossed";
  const auto lm = recorded(rec, {"vision/landmarks"})["vision/landmarks"];
  EXPECT_GT(lm.size(), 150u) << "landmarks crossed the link, encrypted";
}

TEST_F(TwoHostsTest, ThroughTheDiscoveryServerALateHostAndARestartedOneJoinTheRunningGraph) {
  // The console starts alone (and runs the discovery server); vision joins 4 s later.
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  // It runs 60 s whatever the trial does (the demonstrator's trial with Hubot takes about 30 s,
  // 40 s and more on a loaded machine), so that the restarted host has time to show it is back.
  Background console(
      console_args(" --arg discovery_server=console --arg stop_when_done=false --arg record=" +
                   rec + " --arg report=" + report) +
          " --duration 60",
      hosts_->on(0));
  std::this_thread::sleep_for(4s);
  auto v = vision(" --arg discovery_server=console");
  std::this_thread::sleep_for(8s);
  // The vision machine restarts.
  EXPECT_EQ(v->stop(), 0) << v->output();
  const std::uint64_t restarted = wall_ns();
  v = vision(" --arg discovery_server=console");
  ASSERT_EQ(console.wait(), 0) << console.output() << "\nvision host:\n" << v->output();
  EXPECT_EQ(v->stop(), 0) << v->output();
  EXPECT_THAT(console.output(),
              HasSubstr("discovery server 0 listening on " + hosts_->address(0) + ":11811"));
  EXPECT_TRUE(YAML::LoadFile(report)["completed"].as<bool>());
  // Landmarks from the first vision process, and from the second after its restart.
  const auto lm = recorded(rec, {"vision/landmarks"})["vision/landmarks"];
  ASSERT_FALSE(lm.empty()) << "the late host joined";
  const auto first_after = std::find_if(
      lm.begin(), lm.end(), [&](const RecordedSample& s) { return s.log_time > restarted; });
  ASSERT_NE(first_after, lm.end()) << "the restarted host joined again";
  std::printf(
      "landmarks again %.2f s after the vision host was restarted (its start-up included)\n",
      static_cast<double>(first_after->log_time - restarted) * 1e-9);
  EXPECT_GT(lm.end() - first_after, 60)
      << "and kept flowing (30 Hz for the 46 s left; fewer on a loaded machine)";
}

TEST_F(TwoHostsTest, DelayLossAndACutLinkAreSurvivedAndTheLandmarksFlowAgain) {
  auto v = vision();
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  // A site not seen for 1.5 s makes the arbiter fully manual: shorter than the cut.
  Background console(
      console_args(" --arg site_timeout=1.5 --arg record=" + rec + " --arg report=" + report),
      hosts_->on(0));
  std::this_thread::sleep_for(2s);
  hosts_->link("delay 50");
  std::this_thread::sleep_for(3s);
  hosts_->link("delay 0");
  hosts_->link("loss 5");
  std::this_thread::sleep_for(3s);
  hosts_->link("loss 0");
  std::this_thread::sleep_for(1s);
  const std::uint64_t cut = wall_ns();
  hosts_->link("cut");
  std::this_thread::sleep_for(3s);
  hosts_->link("restore");
  const std::uint64_t restored = wall_ns();
  const int status = console.wait();
  const std::string out = console.output();
  EXPECT_EQ(v->stop(), 0) << "the vision host survived the link: " << v->output();
  // No crash. The only failure allowed is the recorder's own: it counts what the link lost.
  ASSERT_TRUE(status == 0 || status == 1) << out;
  const std::regex failed("FAILED: ([^\n]*)");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), failed); it != std::sregex_iterator();
       ++it)
    EXPECT_THAT((*it)[1].str(), HasSubstr("samples were sent but not recorded")) << out;
  EXPECT_GT(recorder_lost(out, "vision/landmarks"), 0)
      << "the recorder counts the landmarks the link lost:\n"
      << out;
  EXPECT_TRUE(YAML::LoadFile(report)["completed"].as<bool>())
      << "the trial went on once the link was back";

  const auto samples = recorded(rec, {"vision/landmarks", "arbiter/state"});
  const auto& lm = samples.at("vision/landmarks");
  // Nothing crossed while the link was cut; afterwards the landmarks flowed again.
  for (const auto& s : lm)
    EXPECT_FALSE(s.log_time > cut + 100'000'000 && s.log_time < restored)
        << "a landmark crossed a cut link";
  const auto again = std::find_if(lm.begin(), lm.end(),
                                  [&](const RecordedSample& s) { return s.log_time > restored; });
  ASSERT_NE(again, lm.end());
  const double back_s = static_cast<double>(again->log_time - restored) * 1e-9;
  std::printf("landmarks flowed again %.3f s after the link was restored\n", back_s);
  EXPECT_LT(back_s, 2.0) << "the hosts were still matched: no rediscovery needed for a 3 s cut";
  // During the cut, the arbiter fell back to fully manual, and said why.
  bool fell_back = false;
  for (const auto& s : samples.at("arbiter/state"))
    if (s.log_time > cut && s.log_time < restored + 500'000'000 &&
        s.value["mode"].as<std::string>() == "MODE_FULLY_MANUAL" &&
        s.value["reason"].as<std::string>().find("no landmarks for 0.5 s (vision gone?)") !=
            std::string::npos) {
      fell_back = true;
      std::printf("fully manual %.2f s into the cut: %s\n",
                  static_cast<double>(s.log_time - cut) * 1e-9,
                  s.value["reason"].as<std::string>().c_str());
      break;
    }
  EXPECT_TRUE(fell_back)
      << "no landmarks during the cut: fully manual with the reason, within 0.5 s";
}

TEST_F(TwoHostsTest, ALinkThatHoldsPacketsDeliversStaleLandmarksThatAreNeverUsedAsFresh) {
  auto v = vision();
  const std::string rec = temp_path(".mcap"), report = temp_path("_report.yaml");
  Background console(
      console_args(" --arg site_timeout=1.5 --arg record=" + rec + " --arg report=" + report),
      hosts_->on(0));
  std::this_thread::sleep_for(4s);
  const std::uint64_t held = wall_ns();
  hosts_->link("delay 1000");  // every packet a second late: the landmarks still arrive
  std::this_thread::sleep_for(4s);
  hosts_->link("delay 0");
  const std::uint64_t released = wall_ns();
  const int status = console.wait();
  const std::string out = console.output();
  EXPECT_EQ(v->stop(), 0) << v->output();
  ASSERT_EQ(status, 0) << out;
  EXPECT_THAT(out, ::testing::ContainsRegex("landmarks refused \\(stale: arrived late\\) [1-9]"));
  const auto samples = recorded(rec, {"vision/landmarks", "arbiter/state"});
  int late = 0;
  for (const auto& s : samples.at("vision/landmarks"))
    if (s.log_time > held && s.log_time < released && s.log_time - s.publish_time > 900'000'000)
      ++late;
  EXPECT_GT(late, 30) << "stale landmarks did arrive";
  bool fell_back = false;
  for (const auto& s : samples.at("arbiter/state"))
    fell_back = fell_back || (s.log_time > held && s.log_time < released + 500'000'000 &&
                              s.value["reason"].as<std::string>().find(
                                  "no landmarks for 0.5 s (vision gone?)") != std::string::npos);
  EXPECT_TRUE(fell_back) << "landmarks a second old are not sites seen: fully manual";
  EXPECT_TRUE(YAML::LoadFile(report)["completed"].as<bool>());
}

TEST_F(TwoHostsTest, ACycloneDdsSubscriberOnTheFarHostReceivesTheLandmarksAndTheRobotState) {
  auto v = vision();
  Background console(
      console_args(" --arg stop_when_done=false --arg record=" + temp_path(".mcap")) +
          " --duration 14",
      hosts_->on(0));
  std::this_thread::sleep_for(4s);
  // On the vision host: the landmarks from beside it, the robot state from across the link.
  FILE* p =
      popen((hosts_->on(1) + " " HUBOT_CYCLONE_LISTENER " " + std::to_string(domain_) + " 6 2>&1")
                .c_str(),
            "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ASSERT_EQ(pclose(p), 0) << out;
  console.wait();
  v->stop();
  std::printf("%s", out.c_str());
  unsigned long robot = 0, landmarks = 0;
  int valid = 0;
  char robot_frame[64] = "", vision_frame[64] = "";
  unsigned items = 0;
  ASSERT_EQ(std::sscanf(out.c_str(), "robot/measured_cp %lu valid %d frame %63s", &robot, &valid,
                        robot_frame),
            3)
      << out;
  ASSERT_EQ(
      std::sscanf(out.c_str() + out.find("vision/landmarks"),
                  "vision/landmarks %lu frame %63s items %u", &landmarks, vision_frame, &items),
      3)
      << out;
  EXPECT_GT(robot, 1000u) << "1 kHz for 6 s, decoded by Cyclone DDS's own types";
  EXPECT_EQ(valid, 1);
  EXPECT_STREQ(robot_frame, "task");
  EXPECT_GT(landmarks, 30u)
      << "30 Hz for 6 s (fewer when the machine is loaded: the simulator renders each pair)";
  EXPECT_STREQ(vision_frame, "task");
  EXPECT_EQ(items, 4u) << "the four markers";
}

}  // namespace
