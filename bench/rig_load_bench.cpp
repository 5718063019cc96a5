// The recorder at rig load: this process publishes what the rig publishes — robot state, master
// state, arbiter state and haptic force at 1 kHz, stereo images (2 × 640 × 480 bgr8) at 30 Hz —
// through real DDS, while `hubot bag record -a` records them in another process. At the end:
// per topic, samples published, recorded, and lost (the recorder's own count), and the
// recording's size and bandwidth.
//
//   hubot_rig_load_bench [--duration S] [--domain D] [--dir DIR] [--images-qos sensor|default]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/qos.hpp"

using Clock = std::chrono::steady_clock;

namespace {

struct Stream {
  std::string topic, type, qos;
  double rate;
  std::vector<std::uint8_t> payload;
  std::shared_ptr<hubot::DdsWriter> writer;
  std::uint64_t sent = 0;
};

std::vector<std::uint8_t> encode(const std::string& type, const std::string& yaml) {
  return hubot::cdr::encode(hubot::type_library(), type, YAML::Load(yaml));
}

std::vector<std::uint8_t> stereo_payload() {
  YAML::Node v;
  for (const char* side : {"left", "right"}) {
    YAML::Node img;
    img["width"] = 640;
    img["height"] = 480;
    img["encoding"] = "bgr8";
    img["step"] = 640 * 3;
    v[side] = img;
  }
  // The image bytes are large: encode an empty image, then append them to the CDR by hand
  // would be fragile; the codec takes a sequence of numbers, so build it once.
  YAML::Node data;
  for (int i = 0; i < 640 * 480 * 3; ++i) data.push_back(i % 251);
  v["left"]["data"] = data;
  v["right"]["data"] = data;
  return hubot::cdr::encode(hubot::type_library(), "hubot::msg::StereoImage", v);
}

}  // namespace

int main(int argc, char** argv) {
  setvbuf(stdout, nullptr, _IOLBF, 0);
  double duration = 10;
  int domain = 57;
  std::string dir = "/var/tmp", images_qos = "sensor";
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration")
      duration = std::atof(argv[++i]);
    else if (a == "--domain")
      domain = std::atoi(argv[++i]);
    else if (a == "--dir")
      dir = argv[++i];
    else if (a == "--images-qos")
      images_qos = argv[++i];
  }
  const std::string file = dir + "/hubot_rig_load.mcap", log = dir + "/hubot_rig_load.log";
  std::vector<Stream> streams = {
      {"robot/measured_cp",
       "hubot::msg::RobotState",
       "sensor",
       1000,
       encode("hubot::msg::RobotState", "{valid: true}"),
       {},
       0},
      {"master/state",
       "hubot::msg::MasterState",
       "sensor",
       1000,
       encode("hubot::msg::MasterState", "{valid: true}"),
       {},
       0},
      {"arbiter/state",
       "hubot::msg::ArbiterState",
       "sensor",
       1000,
       encode("hubot::msg::ArbiterState", "{reason: surgeon in control}"),
       {},
       0},
      {"haptic/force",
       "hubot::msg::HapticForce",
       "sensor",
       1000,
       encode("hubot::msg::HapticForce", "{}"),
       {},
       0},
      {"camera/stereo", "hubot::msg::StereoImage", images_qos, 30, stereo_payload(), {}, 0},
  };

  // The recorder, in a process of its own, as on the rig.
  const pid_t rec = fork();
  if (rec == 0) {
    const std::string cmd = "exec " HUBOT_BIN " bag record -a -o " + file +
                            " --compression none --domain " + std::to_string(domain) + " > " + log +
                            " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));

  hubot::DdsSession dds(domain, "rig_load_publisher");
  const auto& profiles = hubot::builtin_qos_profiles();
  for (auto& s : streams) s.writer = dds.create_writer(s.topic, s.type, profiles.at(s.qos));
  // Let discovery match the recorder to every writer before the clock starts.
  const auto wait_until = Clock::now() + std::chrono::seconds(10);
  for (auto& s : streams)
    while (s.writer->matched_readers() == 0 && Clock::now() < wait_until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // One publishing thread, at each stream's rate (a tick every millisecond).
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(duration * 1e9));
  std::uint64_t tick = 0;
  for (auto next = t0; next < end; next += std::chrono::milliseconds(1), ++tick) {
    std::this_thread::sleep_until(next);
    for (auto& s : streams) {
      const auto due = static_cast<std::uint64_t>(static_cast<double>(tick) * s.rate / 1000.0);
      while (s.sent < due + 1) {
        s.writer->write_raw(s.payload);
        ++s.sent;
      }
    }
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  for (auto& s : streams) s.writer->wait_for_acknowledgments(std::chrono::seconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // what is in flight arrives
  kill(rec, SIGINT);
  int status = 0;
  waitpid(rec, &status, 0);

  std::map<std::string, std::uint64_t> recorded;
  std::map<std::uint16_t, std::string> topic_of;
  hubot::bag::ScanHandlers h;
  h.channel = [&](const hubot::bag::Channel& c) { topic_of[c.id] = c.topic; };
  h.message = [&](const hubot::bag::Message& m) { ++recorded[topic_of[m.channel_id]]; };
  const auto r = hubot::bag::scan(file, h, false);
  std::printf("rig load for %.1f s (publishing %.1f s), recorder exit status %d, file %s\n\n",
              duration, elapsed, WIFEXITED(status) ? WEXITSTATUS(status) : -1,
              r.complete ? "complete" : r.problem.c_str());
  std::printf(
      "| topic | QoS | rate [Hz] | sample [B] | published | recorded | missing "
      "|\n|---|---|---|---|---|---|---|\n");
  double bytes = 0;
  for (const auto& s : streams) {
    const std::uint64_t got = recorded[s.topic];
    bytes += static_cast<double>(got) * static_cast<double>(s.payload.size());
    std::printf("| %s | %s | %.0f | %zu | %llu | %llu | %lld |\n", s.topic.c_str(), s.qos.c_str(),
                s.rate, s.payload.size(), static_cast<unsigned long long>(s.sent),
                static_cast<unsigned long long>(got),
                static_cast<long long>(s.sent) - static_cast<long long>(got));
  }
  std::printf("\nrecorded %.1f MB of payload (%.1f MB/s), file %.1f MB\n", bytes / 1e6,
              bytes / 1e6 / elapsed, static_cast<double>(std::filesystem::file_size(file)) / 1e6);
  std::printf("recorder's table:\n");
  std::fflush(stdout);
  std::system(("grep -F '|' " + log).c_str());
  std::remove(file.c_str());
  return 0;
}
