// The rig on two machines, measured across the test link between two network namespaces
// (tests/netns/two_hosts.hpp): the console's part pinned to CPU 0, the vision host's to CPU 1,
// as two machines would not share a core.
//   1. The 1 kHz chain on the console (robot state -> force at the masters, the arbiter's tick
//      lateness) with no vision at all, and with vision running on the other host: ratios.
//   2. vision/landmarks across the link: latency (the vision host's write -> the console's
//      recorder), p50/p99.
//   3. The stereo endoscope's stream at 30 Hz across the link: JPEG (quality 80) against raw pairs,
//      bytes per second on the link and pairs received.
// Needs root (namespaces). Runs are interleaved, `--rounds N` of each (default 3).
#include <sched.h>

#include <cstdio>
#include <cstring>
#include <thread>

#include "../tests/cli_run.hpp"
#include "../tests/netns/two_hosts.hpp"
#include "../tests/recorded.hpp"

namespace {

using namespace std::chrono_literals;

const std::string kConfigs = HUBOT_LAUNCH_CONFIGS;
const std::string kBench = HUBOT_BENCH_DIR;

/// The number after `key` on the first line of `out` that holds `anchor` (no std::regex: it
/// recurses per character and overflows the stack on a launch's long summary).
double field(const std::string& out, const std::string& anchor, const std::string& key) {
  const auto a = out.find(anchor);
  if (a == std::string::npos) return NAN;
  const auto end = out.find('\n', a);
  const auto k = out.find(key, a);
  if (k == std::string::npos || k > end) return NAN;
  return std::strtod(out.c_str() + k + key.size(), nullptr);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

struct Chain {
  double force_p50 = NAN, force_p99 = NAN, tick_p99 = NAN, landmark_p50 = NAN, landmark_p99 = NAN;
};

/// What runs on the vision host: nothing; vision alone (what crosses is the rig's: the arbiter's
/// state and the forces for the overlay, no images to track); or the simulated endoscope and
/// vision (the robot state crosses too, for the simulator to draw the tools).
enum class VisionHost { kNone, kRigTopics, kSimulatedEndoscope };

Chain chain_run(hubot::testing::TwoHosts& hosts, const std::string& model, VisionHost what,
                int domain) {
  const bool with_vision = what != VisionHost::kNone;
  const std::string common = kConfigs +
                             "/sim_two_hosts.yaml --host-address console=" + hosts.address(0) +
                             " --host-address vision=" + hosts.address(1) +
                             " --arg HUBOT_DOMAIN=" + std::to_string(domain);
  std::unique_ptr<Background> vision;
  if (with_vision)
    vision =
        std::make_unique<Background>("launch " + common + " --host vision --duration 60" +
                                         (what == VisionHost::kRigTopics ? " --only vision" : ""),
                                     hosts.on(1) + " taskset -c 1");
  const std::string rec = temp_path(".mcap");
  // The same trial each time: the path on the demonstrated sites, which the simulated endoscope
  // shows where they were demonstrated (so that vision anchors it there too).
  const Result r =
      run("launch " + common + " --host console --arg model=" + model +
              " --arg stop_when_done=false --arg record=" + rec + " --arg camera=" +
              (what == VisionHost::kSimulatedEndoscope ? "true" : "false") + " --duration 15",
          hosts.on(0) + " taskset -c 0");
  if (vision) vision->stop();
  Chain c;
  c.force_p50 = field(r.out, "robot state to force", "p50 ");
  c.force_p99 = field(r.out, "robot state to force", "p99 ");
  c.tick_p99 = field(r.out, "timer watchdog", "p99 ");
  if (what == VisionHost::kSimulatedEndoscope) {
    std::vector<double> ms;
    for (const auto& s : recorded(rec, {"vision/landmarks"}, false)["vision/landmarks"])
      ms.push_back(static_cast<double>(s.log_time - s.publish_time) * 1e-6);
    c.landmark_p50 = percentile(ms, 0.5);
    c.landmark_p99 = percentile(ms, 0.99);
  }
  return c;
}

struct Stream {
  double link_mb_s = NAN, pairs_per_s = NAN;
};

Stream stream_run(hubot::testing::TwoHosts& hosts, int quality, int domain) {
  const std::string common = kBench +
                             "/stereo_link.yaml --host-address console=" + hosts.address(0) +
                             " --host-address vision=" + hosts.address(1) +
                             " --arg HUBOT_DOMAIN=" + std::to_string(domain) +
                             " --arg jpeg_quality=" + std::to_string(quality);
  const std::string rec = temp_path(".mcap");
  Background console("launch " + common + " --host console --arg record=" + rec + " --duration 9",
                     hosts.on(0) + " taskset -c 0");
  Background vision("launch " + common + " --host vision --duration 10",
                    hosts.on(1) + " taskset -c 1");
  std::this_thread::sleep_for(3s);  // discovery, the first frames
  const auto a = hosts.stats();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(5s);
  const auto b = hosts.stats();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  console.wait();
  vision.wait();
  Stream out;
  out.link_mb_s = static_cast<double>(b.bytes[1] - a.bytes[1]) / s / 1e6;
  const auto pairs = recorded(rec, {"camera/stereo"}, false)["camera/stereo"];
  if (pairs.size() > 1)
    out.pairs_per_s = static_cast<double>(pairs.size() - 1) /
                      (static_cast<double>(pairs.back().log_time - pairs.front().log_time) * 1e-9);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 3;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) rounds = std::atoi(argv[++i]);
  if (const std::string why = hubot::testing::TwoHosts::unavailable(); !why.empty()) {
    std::fprintf(stderr, "hubot_two_hosts_bench: %s\n", why.c_str());
    return 2;
  }
  const std::string demos = temp_path("_demos"), model = temp_path("_task.yaml");
  if (run("demo generate --count 6 --seed 1 -o " + demos).status != 0 ||
      run("learn " + demos + "/*.csv -o " + model).status != 0) {
    std::fprintf(stderr, "hubot_two_hosts_bench: cannot learn the model\n");
    return 1;
  }
  hubot::testing::TwoHosts hosts;
  // The link forwards every frame in a process of its own: on the vision host's CPU, so that it
  // takes nothing from the console's (a real link is hardware).
  if (std::system(("taskset -cp 1 " + std::to_string(hosts.link_pid()) + " >/dev/null").c_str()) !=
      0)
    std::fprintf(stderr, "hubot_two_hosts_bench: cannot pin the link to CPU 1\n");
  const int domain = 150 + getpid() % 50;
  std::vector<Chain> alone, rig_topics, with;
  std::vector<Stream> jpeg, raw;
  for (int r = 0; r < rounds; ++r) {
    alone.push_back(chain_run(hosts, model, VisionHost::kNone, domain));
    rig_topics.push_back(chain_run(hosts, model, VisionHost::kRigTopics, domain));
    with.push_back(chain_run(hosts, model, VisionHost::kSimulatedEndoscope, domain));
    jpeg.push_back(stream_run(hosts, 80, domain));
    raw.push_back(stream_run(hosts, 0, domain));
  }
  auto med = [](const auto& v,
                auto f) -> double {  // the median (of an even count: the middle two's mean)
    std::vector<double> x;
    for (const auto& e : v) x.push_back(f(e));
    std::sort(x.begin(), x.end());
    if (x.empty()) return NAN;
    const std::size_t n = x.size();
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
  };
  std::printf("1 kHz chain on the console (CPU 0), %d rounds, medians:\n", rounds);
  std::printf("  %-34s %12s %12s %16s\n", "", "force p50 us", "force p99 us", "arbiter tick p99");
  for (auto [name, v] : {std::pair{"no vision anywhere", &alone},
                         std::pair{"vision host: the rig's topics across", &rig_topics},
                         std::pair{"vision host: simulated endoscope", &with}})
    std::printf("  %-34s %12.0f %12.0f %16.0f\n", name,
                med(*v, [](const Chain& c) { return c.force_p50; }),
                med(*v, [](const Chain& c) { return c.force_p99; }),
                med(*v, [](const Chain& c) { return c.tick_p99; }));
  for (auto [name, v] :
       {std::pair{"the rig's topics across", &rig_topics}, std::pair{"simulated endoscope", &with}})
    std::printf("  ratio (%s / no vision): p50 %.2f, p99 %.2f, tick p99 %.2f\n", name,
                med(*v, [](const Chain& c) { return c.force_p50; }) /
                    med(alone, [](const Chain& c) { return c.force_p50; }),
                med(*v, [](const Chain& c) { return c.force_p99; }) /
                    med(alone, [](const Chain& c) { return c.force_p99; }),
                med(*v, [](const Chain& c) { return c.tick_p99; }) /
                    med(alone, [](const Chain& c) { return c.tick_p99; }));
  for (std::size_t i = 0; i < with.size(); ++i)
    std::printf(
        "  round %zu: p50/p99 no vision %.0f/%.0f us, the rig's topics across %.0f/%.0f us, "
        "simulated endoscope %.0f/%.0f us\n",
        i + 1, alone[i].force_p50, alone[i].force_p99, rig_topics[i].force_p50,
        rig_topics[i].force_p99, with[i].force_p50, with[i].force_p99);
  std::printf("vision/landmarks across the link: p50 %.2f ms, p99 %.2f ms (median of %d rounds)\n",
              med(with, [](const Chain& c) { return c.landmark_p50; }),
              med(with, [](const Chain& c) { return c.landmark_p99; }), rounds);
  std::printf("stereo stream at 30 Hz across the link (medians):\n");
  std::printf("  JPEG q80: %.2f MB/s on the link, %.1f pairs/s recorded\n",
              med(jpeg, [](const Stream& s) { return s.link_mb_s; }),
              med(jpeg, [](const Stream& s) { return s.pairs_per_s; }));
  std::printf("  raw bgr8: %.2f MB/s on the link, %.1f pairs/s recorded\n",
              med(raw, [](const Stream& s) { return s.link_mb_s; }),
              med(raw, [](const Stream& s) { return s.pairs_per_s; }));
  return 0;
}
