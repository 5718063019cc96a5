// The 1 kHz execution chain on the wall clock: the whole simulated rig (sim_raven, raven_bridge,
// learner, arbiter, haptic_renderer with sim_touch, sim_operator, and the recorder) runs in a
// `hubot launch` process with Hubot on, while this process listens on DDS to
//   robot/measured_cp  (the bridge's robot state: one DDS hop — the reference),
//   robot/servo_cp     (the arbiter's command, made from a robot state: stamped with it),
//   arbiter/state      (the same),
//   masters/servo_cf   (the renderer's force, made from an arbiter state: stamped with its robot
//   state),
// and measures each one's latency from the robot state it comes from (arrival here − stamp),
// and the loop's jitter (intervals between commands). Medians, p99, max. The rig's own
// figures come from its launch summary: the renderer's "robot state to force" histogram (the
// robot state's stamp → the force handed to the device, in the rig: the chain without the
// hop into this process) and each 1 kHz timer's missed ticks. The reference for those: a raw
// 1 kHz loop (clock_nanosleep to absolute deadlines, SCHED_FIFO unless HUBOT_REALTIME=0) run
// by this process at the same time, its ticks missed and lateness.
//
// The rig's simulated endoscope and vision are left out unless --camera (they render and track
// 30 stereo pairs a second on the same two cores: what they cost the chain is the difference).
//
//   hubot_execution_chain_bench [--duration S] [--domain D] [--camera] [--compare-security]
//   (default 60 s, domain 57) hubot_execution_chain_bench --compare-view [--clients N] [--rounds R]
//   [--decode] [--view-tool] [--duration S] hubot_execution_chain_bench --compare-scene [--rounds
//   R] [--camera] [--duration S] hubot_execution_chain_bench --compare-introspection [--rounds R]
//   [--camera] [--duration S]
//
// --compare-security: then the same rig secured (hubot security init; this process as the monitor
// identity), and the ratios secured / not secured.
// --compare-view: R rounds (default 3), each the rig without the live view and then with it in
// the graph (view=true) serving N clients (default 3: Foxglove's own client, tests/npm/watch.mjs,
// each subscribed to every topic, receiving every message, decoding it too with --decode); the
// medians of each condition's runs and their ratios. The clients run on this machine.
// --compare-scene: the same, the rig without the 3-D scene (scene=false) and with it.
// --compare-introspection: the same, the rig's processes with introspection off
// (HUBOT_INTROSPECTION=0) and on, the scene off in both.
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <hubot/idl/msgs.hpp>
#include <iterator>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/qos.hpp"
#include "hubot/security/keystore.hpp"

namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Series {
  std::string name;
  std::vector<double> us;
  std::mutex m;
  void add(double v) {
    std::lock_guard<std::mutex> lock(m);
    us.push_back(v);
  }
};

double q(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

std::string trimmed(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

/// A raw 1 kHz loop on this machine while the rig runs: ticks, missed ticks, lateness [us].
struct RawLoop {
  std::atomic<bool> stop{false}, measuring{false};
  std::vector<double> lateness;
  std::uint64_t ticks = 0, missed = 0;
  bool fifo = false;
  void run() {
    const char* env = std::getenv("HUBOT_REALTIME");
    sched_param sp{};
    sp.sched_priority = 10;
    if (!(env && std::string(env) == "0"))
      fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    prctl(PR_SET_TIMERSLACK, 1UL);
    lateness.reserve(200000);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    auto ns = [](const timespec& t) {
      return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
    };
    std::int64_t due = ns(next);
    while (!stop) {
      due += 1000000;
      next.tv_sec = static_cast<time_t>(due / 1000000000);
      next.tv_nsec = static_cast<long>(due % 1000000000);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      const std::int64_t late = ns(now) - due;
      if (!measuring) continue;
      ++ticks;
      lateness.push_back(static_cast<double>(late) * 1e-3);
      while (due + 1000000 <= ns(now)) {  // the same rule as the runtime's timers
        due += 1000000;
        ++missed;
      }
    }
  }
};

/// --decode: the viewers of --compare-view decode every message here (by default they only
/// receive and count: a viewer's decoding runs on its own machine, not the rig's).
bool g_viewers_decode = false;
/// --view-tool: the view of --compare-view as `hubot view`, a process of its own on the domain
/// (as docs/live.md advises on the rig), rather than a component in the rig's process.
bool g_view_tool = false;
/// Environment of the rig's launch (--compare-introspection: HUBOT_INTROSPECTION=0 for the runs
/// without).
std::string g_launch_env;

/// What one run of the chain gives, for the comparison of --compare-security.
struct ChainFigures {
  double p50[4] = {}, p99[4] = {};
  double rig_p50 = 0, rig_p99 = 0;  ///< the renderer's "robot state to force"
  int code = -1;
};

/// Runs the rig for `seconds` on `domain` (secured with the keys in `keys` if not empty) and
/// prints its figures.
ChainFigures run_chain(const std::string& d, double seconds, int domain, bool camera,
                       const std::string& keys, int view_clients = -1,
                       const std::string& extra_args = "") {
  const std::string hubot = HUBOT_BIN;
  hubot::SecurityOptions security;
  if (!keys.empty()) {
    const auto f = hubot::security::identity_files(keys, "monitor");
    security = {
        "monitor", f.ca_certificate, f.certificate, f.private_key, f.governance, f.permissions, ""};
  }
  Series state{"robot state (1 DDS hop, reference)", {}, {}},
      command{"robot state -> command", {}, {}}, arbiter{"robot state -> arbiter state", {}, {}},
      force{"robot state -> haptic force", {}, {}};
  std::vector<double> intervals;
  std::int64_t last_command = 0;
  std::mutex interval_mutex;
  hubot::DdsSession session(domain, "chain-bench", false, {}, security);
  const auto& profiles = hubot::builtin_qos_profiles();
  auto listen = [&]<class T>(const char* topic, const char* type, const char* qos, Series& s,
                             bool is_command) {
    auto reader = std::make_shared<std::unique_ptr<hubot::DdsReader>>();
    *reader = session.create_reader(
        topic, type, profiles.at(qos),
        [reader, &s, is_command, &intervals, &last_command, &interval_mutex] {
          T sample;
          hubot::SampleInfo info;
          while (*reader && (*reader)->take(&sample, info)) {
            const std::int64_t now = wall_ns();
            s.add(static_cast<double>(now - hubot::stamp_ns(sample.header())) * 1e-3);
            if (is_command) {
              std::lock_guard<std::mutex> lock(interval_mutex);
              if (last_command) intervals.push_back(static_cast<double>(now - last_command) * 1e-3);
              last_command = now;
            }
          }
        });
    return reader;
  };
  auto r1 = listen.operator()<hubot::msg::RobotState>("robot/measured_cp", "hubot::msg::RobotState",
                                                      "sensor", state, false);
  auto r2 = listen.operator()<hubot::msg::RobotCommand>(
      "robot/servo_cp", "hubot::msg::RobotCommand", "command", command, true);
  auto r3 = listen.operator()<hubot::msg::ArbiterState>("arbiter/state", "hubot::msg::ArbiterState",
                                                        "sensor", arbiter, false);
  auto r4 = listen.operator()<hubot::msg::HapticForce>(
      "masters/servo_cf", "hubot::msg::HapticForce", "command", force, false);

  const bool view = view_clients >= 0;
  const double warmup = view ? 4.0 : 2.0;  // with the view: its clients connect and subscribe first
  const int view_port = 20000 + domain;
  static int run_number = 0;
  const std::string tag = std::to_string(++run_number);
  const std::string log = d + (keys.empty() ? "/launch" : "/launch_secured") + tag + ".log";
  const std::string launch =
      g_launch_env + "HUBOT_DOMAIN=" + std::to_string(domain) + " CLOCK=wall exec " + hubot +
      " launch " HUBOT_LAUNCH_CONFIGS "/sim_peg_transfer.yaml --arg model=" + d +
      "/task.yaml --arg record=" + d + "/chain" + (keys.empty() ? "" : "_secured") +
      ".mcap --arg overwrite=true --arg stop_when_done=false --arg camera=" +
      (camera ? "true" : "false") +
      (view && !g_view_tool ? " --arg view=true --arg view_port=" + std::to_string(view_port)
                            : std::string()) +
      extra_args + " --duration " + std::to_string(seconds + warmup) +
      (keys.empty() ? std::string() : " --security " + keys) + " > " + log + " 2>&1";
  RawLoop raw;
  std::thread raw_thread([&raw] { raw.run(); });
  pid_t view_pid = -1;
  if (view && g_view_tool) {
    const std::string cmd = "HUBOT_DOMAIN=" + std::to_string(domain) + " exec " + hubot +
                            " view --port " + std::to_string(view_port) + " --duration " +
                            std::to_string(seconds + warmup) + " > " + d + "/view" + tag +
                            ".log 2>&1";
    view_pid = fork();
    if (view_pid == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
      _exit(127);
    }
  }
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", launch.c_str(), nullptr);
    _exit(127);
  }
  // Measure the steady part: skip the first seconds (start-up, discovery, the viewers connecting).
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::vector<pid_t> clients;
  for (int i = 0; i < view_clients; ++i) {
    const std::string cmd =
        "exec node " HUBOT_NPM_DIR "/watch.mjs ws://127.0.0.1:" + std::to_string(view_port) +
        " '*' 0 --for " + std::to_string(seconds + warmup - 3) +
        (g_viewers_decode ? "" : " --no-decode") + " > " + d + "/client" + tag + "_" +
        std::to_string(i) + ".json 2>&1";
    const pid_t c = fork();
    if (c == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
      _exit(127);
    }
    clients.push_back(c);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(warmup - 2));
  for (Series* s : {&state, &command, &arbiter, &force}) {
    std::lock_guard<std::mutex> lock(s->m);
    s->us.clear();
  }
  {
    std::lock_guard<std::mutex> lock(interval_mutex);
    intervals.clear();
  }
  raw.measuring = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds - 2));
  raw.measuring = false;
  for (const pid_t c : clients) waitpid(c, nullptr, 0);
  if (view_pid > 0) waitpid(view_pid, nullptr, 0);
  raw.stop = true;
  raw_thread.join();
  int status = 0;
  waitpid(pid, &status, 0);
  r1->reset();
  r2->reset();
  r3->reset();
  r4->reset();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::printf(
      "1 kHz execution chain on the wall clock, %.0f s (the simulated rig with the recorder%s%s; "
      "launch exit %d)\n",
      seconds, keys.empty() ? "" : ", secured: DDS Security",
      view ? (", the live view serving " + std::to_string(view_clients) + " clients").c_str() : "",
      code);
  for (int i = 0; i < view_clients; ++i) {
    // Each client's own count of what it decoded (watch.mjs prints one JSON line).
    std::ifstream in(d + "/client" + tag + "_" + std::to_string(i) + ".json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("\"decoded\":");
    std::printf("viewer %d %s: %s\n", i + 1, g_viewers_decode ? "decoded" : "received",
                at == std::string::npos
                    ? ("(nothing: " + text.substr(0, 200) + ")").c_str()
                    : text.substr(at + 10, text.find('}', at) - at - 9).c_str());
  }
  ChainFigures figures;
  figures.code = code;
  {
    int k = 0;
    for (Series* s : {&state, &command, &arbiter, &force}) {
      figures.p50[k] = q(s->us, 0.5);
      figures.p99[k++] = q(s->us, 0.99);
    }
  }
  std::printf("%-38s %9s %9s %9s %9s %9s\n", "latency from the robot state [us]", "samples", "p50",
              "p99", "max", "vs hop p99");
  const double hop99 = q(state.us, 0.99);
  for (Series* s : {&state, &command, &arbiter, &force})
    std::printf("%-38s %9zu %9.0f %9.0f %9.0f %9.2f\n", s->name.c_str(), s->us.size(),
                q(s->us, 0.5), q(s->us, 0.99),
                s->us.empty() ? 0.0 : *std::max_element(s->us.begin(), s->us.end()),
                hop99 > 0 ? q(s->us, 0.99) / hop99 : 0.0);
  std::vector<double> jitter;
  std::size_t late = 0;
  for (double v : intervals) {
    jitter.push_back(std::abs(v - 1000.0));
    late += v > 2000.0 ? 1 : 0;
  }
  std::printf(
      "command intervals: %zu, |interval - 1 ms| p50 %.0f us, p99 %.0f us, max %.0f us; gaps over "
      "2 ms: %zu\n",
      intervals.size(), q(jitter, 0.5), q(jitter, 0.99),
      jitter.empty() ? 0.0 : *std::max_element(jitter.begin(), jitter.end()), late);
  // The rig's own figures, from its launch summary.
  std::ifstream summary(log);
  std::string line, timer_owner;
  while (std::getline(summary, line)) {
    if (line.find("robot state to force") != std::string::npos) {
      std::printf("in the rig (renderer): %s\n", line.c_str() + line.find_first_not_of(' '));
      std::sscanf(line.c_str() + line.find("p50"), "p50 %lf us  p99 %lf", &figures.rig_p50,
                  &figures.rig_p99);
    }
    if (line.find("[own thread") != std::string::npos ||
        line.find("callbacks ") != std::string::npos)
      timer_owner = line.substr(0, line.find(' '));
    if (line.find("period 1.000 ms") != std::string::npos) {
      const auto at = line.find("missed ");
      const auto lateness = line.find("lateness"), busy = line.find("  busy");
      std::printf(
          "1 kHz timer %s %s: missed %s of %s ticks; %s\n", timer_owner.c_str(),
          trimmed(line.substr(line.find_first_not_of(' '),
                              line.find(" period") - line.find_first_not_of(' ')))
              .c_str(),
          line.substr(at + 7, line.find(' ', at + 7) - at - 7).c_str(),
          line.substr(line.find("ticks ") + 6,
                      line.find(' ', line.find("ticks ") + 6) - line.find("ticks ") - 6)
              .c_str(),
          lateness == std::string::npos ? "" : line.substr(lateness, busy - lateness).c_str());
    }
  }
  std::printf(
      "reference: a raw 1 kHz loop in this process (%s) over %.0f s: missed %llu of %llu ticks; "
      "lateness p50 %.0f us, p99 %.0f us, max %.0f us\n",
      raw.fifo ? "SCHED_FIFO" : "normal scheduling", seconds - 2,
      static_cast<unsigned long long>(raw.missed), static_cast<unsigned long long>(raw.ticks),
      q(raw.lateness, 0.5), q(raw.lateness, 0.99),
      raw.lateness.empty() ? 0.0 : *std::max_element(raw.lateness.begin(), raw.lateness.end()));
  std::printf("launch output: %s\n", log.c_str());
  return figures;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty()
             ? 0.0
             : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

/// Rounds of (without, with), alternating; the medians of each condition's runs and their ratios.
int compare_runs(const char* title, int rounds, const std::function<ChainFigures()>& run_without,
                 const std::function<ChainFigures()>& run_with) {
  std::vector<ChainFigures> without, with;
  for (int r = 0; r < rounds; ++r) {
    std::printf("\nround %d/%d, without %s\n", r + 1, rounds, title);
    without.push_back(run_without());
    std::printf("\nround %d/%d, with %s\n", r + 1, rounds, title);
    with.push_back(run_with());
  }
  auto med = [](const std::vector<ChainFigures>& runs, auto field) {
    std::vector<double> v;
    for (const auto& f : runs) v.push_back(field(f));
    return median(v);
  };
  std::printf("\n%s, medians of %d runs each [us]:\n", title, rounds);
  std::printf("%-42s %10s %10s %10s %10s %8s %8s\n", "", "without p50", "p99", "with p50", "p99",
              "p50", "p99");
  const char* names[] = {"robot state (1 DDS hop, another process)", "robot state -> command",
                         "robot state -> arbiter state", "robot state -> force, another process"};
  for (int k = 0; k < 4; ++k) {
    const double a50 = med(without, [k](const ChainFigures& f) { return f.p50[k]; });
    const double a99 = med(without, [k](const ChainFigures& f) { return f.p99[k]; });
    const double b50 = med(with, [k](const ChainFigures& f) { return f.p50[k]; });
    const double b99 = med(with, [k](const ChainFigures& f) { return f.p99[k]; });
    std::printf("%-42s %10.0f %10.0f %10.0f %10.0f %8.2f %8.2f\n", names[k], a50, a99, b50, b99,
                b50 / a50, b99 / a99);
  }
  const double a50 = med(without, [](const ChainFigures& f) { return f.rig_p50; });
  const double a99 = med(without, [](const ChainFigures& f) { return f.rig_p99; });
  const double b50 = med(with, [](const ChainFigures& f) { return f.rig_p50; });
  const double b99 = med(with, [](const ChainFigures& f) { return f.rig_p99; });
  std::printf("%-42s %10.0f %10.0f %10.0f %10.0f %8.2f %8.2f\n", "in the rig: robot state -> force",
              a50, a99, b50, b99, b50 / a50, b99 / a99);
  std::printf("each run's in-the-rig p99 [us], without: ");
  for (const auto& f : without) std::printf("%.0f ", f.rig_p99);
  std::printf("; with: ");
  for (const auto& f : with) std::printf("%.0f ", f.rig_p99);
  std::printf("\n");
  bool ok = true;
  for (const auto* runs : {&without, &with})
    for (const auto& f : *runs) ok = ok && f.code == 0;
  return ok ? 0 : 1;
}

/// --compare-view: the rig without the view, and with it serving `clients` viewers (the scene on in
/// both).
int compare_with_view(const std::string& d, double seconds, int domain, bool camera, int clients,
                      int rounds) {
  if (sh("sh " HUBOT_NPM_INSTALL " " HUBOT_NPM_DIR " > /dev/null") != 0) {
    std::fprintf(stderr,
                 "hubot_execution_chain_bench: installing the Foxglove client from npm failed\n");
    return 1;
  }
  const std::string title =
      "the live view serving " + std::to_string(clients) + " clients (everything subscribed)";
  return compare_runs(
      title.c_str(), rounds, [&] { return run_chain(d, seconds, domain, camera, ""); },
      [&] { return run_chain(d, seconds, domain, camera, "", clients); });
}

/// --compare-scene: the rig without the 3-D scene, and with it (no view in either).
int compare_with_scene(const std::string& d, double seconds, int domain, bool camera, int rounds) {
  return compare_runs(
      "the 3-D scene", rounds,
      [&] { return run_chain(d, seconds, domain, camera, "", -1, " --arg scene=false"); },
      [&] { return run_chain(d, seconds, domain, camera, "", -1, " --arg scene=true"); });
}

/// --compare-introspection: the rig with its processes telling nothing (HUBOT_INTROSPECTION=0),
/// and telling what they run as always (docs/introspection.md; no view, no scene in either).
int compare_with_introspection(const std::string& d, double seconds, int domain, bool camera,
                               int rounds) {
  return compare_runs(
      "introspection", rounds,
      [&] {
        g_launch_env = "HUBOT_INTROSPECTION=0 ";
        const ChainFigures f = run_chain(d, seconds, domain, camera, "", -1, " --arg scene=false");
        g_launch_env.clear();
        return f;
      },
      [&] { return run_chain(d, seconds, domain, camera, "", -1, " --arg scene=false"); });
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60;
  bool camera = false, compare_security = false, compare_view = false, compare_scene = false,
       compare_introspection = false;
  int domain = 57, view_clients = 3, rounds = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (a == "--domain" && i + 1 < argc)
      domain = std::atoi(argv[++i]);
    else if (a == "--camera")
      camera = true;
    else if (a == "--compare-security")
      compare_security = true;
    else if (a == "--compare-view")
      compare_view = true;
    else if (a == "--compare-scene")
      compare_scene = true;
    else if (a == "--compare-introspection")
      compare_introspection = true;
    else if (a == "--decode")
      g_viewers_decode = true;
    else if (a == "--view-tool")
      g_view_tool = true;
    else if (a == "--clients" && i + 1 < argc)
      view_clients = std::atoi(argv[++i]);
    else if (a == "--rounds" && i + 1 < argc)
      rounds = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: hubot_execution_chain_bench [--duration S] [--domain D] [--camera] "
                   "[--compare-security]\n"
                   "       hubot_execution_chain_bench --compare-view [--clients N] [--rounds R] "
                   "[--decode] [--view-tool] [--duration S]\n"
                   "       hubot_execution_chain_bench --compare-scene [--rounds R] [--camera] "
                   "[--duration S]\n"
                   "       hubot_execution_chain_bench --compare-introspection [--rounds R] "
                   "[--camera] [--duration S]\n");
      return 2;
    }
  }
  if (!(seconds > 2) || domain < 0 || domain > 232 || view_clients < 0 || view_clients > 32 ||
      rounds < 1) {
    std::fprintf(stderr,
                 "hubot_execution_chain_bench: --duration must be over 2 s, --domain in 0..232, "
                 "--clients in 0..32 and "
                 "--rounds at least 1\n");
    return 2;
  }
  const std::string hubot = HUBOT_BIN;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hubot_chain_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string d = dir.string();
  if (sh(hubot + " demo generate --count 6 --seed 1 -o " + d + "/demos > /dev/null") != 0 ||
      sh(hubot + " learn " + d + "/demos/*.csv -o " + d + "/task.yaml > /dev/null 2>&1") != 0) {
    std::fprintf(stderr, "hubot_execution_chain_bench: learning the task model failed\n");
    return 1;
  }
  if (compare_view) return compare_with_view(d, seconds, domain, camera, view_clients, rounds);
  if (compare_scene) return compare_with_scene(d, seconds, domain, camera, rounds);
  if (compare_introspection) return compare_with_introspection(d, seconds, domain, camera, rounds);
  const ChainFigures plain = run_chain(d, seconds, domain, camera, "");
  if (!compare_security) return plain.code == 0 ? 0 : 1;
  // The same rig secured (hubot security init: its processes and this one authenticated, every
  // topic encrypted), right after, on the next domain.
  const std::string keys = d + "/keys";
  if (sh(hubot +
         " security init " HUBOT_LAUNCH_CONFIGS
         "/sim_peg_transfer.yaml --arg CLOCK=wall --arg HUBOT_DOMAIN=" +
         std::to_string(domain + 1) + " --arg camera=" + (camera ? "true" : "false") + " -o " +
         keys + " > /dev/null") != 0) {
    std::fprintf(stderr, "hubot_execution_chain_bench: hubot security init failed\n");
    return 1;
  }
  std::printf("\n");
  const ChainFigures secured = run_chain(d, seconds, domain + 1, camera, keys);
  std::printf("\nsecured / not secured, latency from the robot state:\n");
  const char* names[] = {"robot state (1 DDS hop)", "robot state -> command",
                         "robot state -> arbiter state", "robot state -> haptic force"};
  std::printf("%-38s %21s %21s %9s %9s\n", "", "not secured p50/p99", "secured p50/p99", "p50",
              "p99");
  for (int k = 0; k < 4; ++k)
    std::printf("%-38s %10.0f %10.0f %10.0f %10.0f %9.2f %9.2f\n", names[k], plain.p50[k],
                plain.p99[k], secured.p50[k], secured.p99[k], secured.p50[k] / plain.p50[k],
                secured.p99[k] / plain.p99[k]);
  std::printf("%-38s %10.0f %10.0f %10.0f %10.0f %9.2f %9.2f\n", "in the rig: robot state -> force",
              plain.rig_p50, plain.rig_p99, secured.rig_p50, secured.rig_p99,
              secured.rig_p50 / plain.rig_p50, secured.rig_p99 / plain.rig_p99);
  return plain.code == 0 && secured.code == 0 ? 0 : 1;
}
