// The Raven link round trip at 1 kHz over loopback UDP: raven_bridge sends a 124-byte packet
// every millisecond to sim_raven, which answers each with its state (echoing the command's
// sequence); the bridge times send → echo. Both are the real components, each in its own
// Process (own thread, its own sockets). Side by side with the reference: a raw UDP ping-pong
// of 124-byte datagrams at 1 kHz with the same shape and no framework — a master thread that
// sends every millisecond and waits in ppoll() for the answers, an echo thread that answers
// each datagram at once.
//
// Each pair runs twice: with normal scheduling and with SCHED_FIFO (HUBOT_REALTIME=1, the
// runtime's default for own threads), because on some machines the real-time class is slower.
//
//   hubot_raven_link_bench [--duration S]   (default 60, per row)
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hubot/raven/itp.hpp"
#include "hubot/raven/udp.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using hubot::raven::UdpSocket;

namespace {

bool g_fifo = true;  // this run's scheduling, for the reference's threads and (HUBOT_REALTIME) the
                     // components'

void realtime() {
  if (!g_fifo) return;
  sched_param sp{};
  sp.sched_priority = 10;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  prctl(PR_SET_TIMERSLACK, 1UL);
}

struct Figures {
  double p50 = 0, p99 = 0, max = 0;
  std::uint64_t sent = 0, answered = 0, lost_commands = 0, lost_states = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// The reference: one thread answers each datagram at once; the other sends at 1 kHz and
/// times the answers.
Figures raw_udp(double seconds) {
  UdpSocket raven(0), master(0);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> received{0};
  std::thread echo([&] {
    realtime();
    std::vector<std::uint8_t> buf(2048);
    pollfd pfd{raven.fd(), POLLIN, 0};
    while (!stop.load()) {
      if (::poll(&pfd, 1, 10) <= 0) continue;
      for (long n; (n = raven.receive(buf)) >= 0;) {
        received.fetch_add(1);
        raven.send_to(hubot::raven::Sender{hubot::raven::kLoopback, master.port()},
                      std::span(buf).first(static_cast<std::size_t>(n)));
      }
    }
  });
  // The master: one thread, like the bridge, sending every millisecond and waiting in ppoll()
  // for answers until the next send is due.
  realtime();
  const std::size_t count = static_cast<std::size_t>(seconds * 1000);
  std::vector<std::int64_t> sent_at(count);
  std::vector<double> rtt;
  rtt.reserve(count);
  auto ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
        .count();
  };
  std::vector<std::uint8_t> buf(2048);
  pollfd pfd{master.fd(), POLLIN, 0};
  hubot::raven::Packet p;
  std::int64_t next = ns();
  const std::int64_t end = next + static_cast<std::int64_t>(count + 50) * 1'000'000;
  std::uint32_t s = 0;
  while (true) {
    const std::int64_t now = ns();
    if (s < count && now >= next) {
      p.sequence = ++s;
      sent_at[s - 1] = ns();
      master.send_to(hubot::raven::Sender{hubot::raven::kLoopback, raven.port()},
                     hubot::raven::encode(p));
      next += 1'000'000;
      continue;
    }
    if (now >= end) break;
    const std::int64_t wait = (s < count ? next : end) - now;
    const timespec ts{static_cast<time_t>(wait / 1'000'000'000),
                      static_cast<long>(wait % 1'000'000'000)};
    if (::ppoll(&pfd, 1, &ts, nullptr) <= 0) continue;
    const std::int64_t arrived = ns();
    for (long n; (n = master.receive(buf)) >= 0;) {
      std::uint32_t seq;
      std::memcpy(&seq, buf.data(), 4);
      if (seq >= 1 && seq <= s)
        rtt.push_back(static_cast<double>(arrived - sent_at[seq - 1]) * 1e-3);
    }
  }
  stop.store(true);
  echo.join();
  Figures f;
  f.sent = count;
  f.answered = rtt.size();
  f.lost_commands = count - received.load();
  f.lost_states = received.load() - rtt.size();
  f.p50 = quantile(rtt, 0.5);
  f.p99 = quantile(rtt, 0.99);
  f.max = rtt.empty() ? 0 : *std::max_element(rtt.begin(), rtt.end());
  return f;
}

std::unique_ptr<hubot::Process> launch(const hubot::Catalog& catalog, const std::string& yaml,
                                       const std::string& name) {
  const auto g = hubot::check_graph_text(yaml, name + ".yaml", {}, catalog);
  if (!g.ok()) throw std::runtime_error(g.problems[0].str());
  auto p = std::make_unique<hubot::Process>(
      hubot::ProcessOptions{97, hubot::ClockKind::kWall, name, {}, {}, {}, {}});
  for (const auto& c : g.components) p->add(c);
  p->start();
  return p;
}

std::uint64_t counter(const hubot::Process& p, const std::string& name) {
  for (const auto& c : p.counters())
    if (c.name == name) return c.value;
  return 0;
}

/// The components: the bridge's own round-trip statistics and both sides' counts.
Figures components(double seconds) {
  const hubot::Catalog catalog = hubot::Catalog::load();
  const std::uint16_t command = UdpSocket(0).port(), state = UdpSocket(0).port();
  auto raven = launch(
      catalog,
      "graph: raven\ncomponents:\n  - {name: raven, type: sim_raven, params: {command_port: " +
          std::to_string(command) + ", state_port: " + std::to_string(state) + "}}\n",
      "raven");
  std::this_thread::sleep_for(100ms);
  auto bridge = launch(
      catalog,
      "graph: bridge\ncomponents:\n  - {name: bridge, type: raven_bridge, params: {raven_port: " +
          std::to_string(command) + ", state_port: " + std::to_string(state) + "}}\n",
      "bridge");
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  bridge->stop();
  std::this_thread::sleep_for(50ms);
  raven->stop();
  Figures f;
  f.sent = counter(*bridge, "sent");
  f.answered = counter(*bridge, "states");
  f.lost_commands = f.sent - counter(*raven, "received");
  f.lost_states = counter(*bridge, "states missed");
  f.p50 = static_cast<double>(counter(*bridge, "round trip p50 us"));
  f.p99 = static_cast<double>(counter(*bridge, "round trip p99 us"));
  f.max = static_cast<double>(counter(*bridge, "round trip max us"));
  std::fprintf(stderr, "%s%s", bridge->summary().c_str(), raven->summary().c_str());
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: hubot_raven_link_bench [--duration S]\n");
      return 2;
    }
    if (!(seconds > 0)) {
      std::fprintf(stderr,
                   "hubot_raven_link_bench: --duration must be a positive number of seconds\n");
      return 2;
    }
  }
  try {
    struct Row {
      std::string name;
      Figures f;
    };
    std::vector<Row> rows;
    for (const bool fifo : {false, true}) {
      g_fifo = fifo;
      ::setenv("HUBOT_REALTIME", fifo ? "1" : "0", 1);
      const std::string sched = fifo ? ", SCHED_FIFO" : ", normal";
      rows.push_back({"raw UDP ping-pong" + sched, raw_udp(seconds)});
      rows.push_back({"raven_bridge <-> sim_raven" + sched, components(seconds)});
    }
    std::printf("Raven link round trip at 1 kHz over loopback UDP, %.0f s each\n", seconds);
    std::printf("%-38s %9s %9s %9s %9s %14s %12s\n", "", "p50 [us]", "p99 [us]", "max [us]",
                "packets", "lost commands", "lost states");
    for (const auto& r : rows)
      std::printf("%-38s %9.0f %9.0f %9.0f %9llu %14llu %12llu\n", r.name.c_str(), r.f.p50, r.f.p99,
                  r.f.max, static_cast<unsigned long long>(r.f.sent),
                  static_cast<unsigned long long>(r.f.lost_commands),
                  static_cast<unsigned long long>(r.f.lost_states));
    for (std::size_t i = 0; i + 1 < rows.size(); i += 2)
      std::printf("ratio components / raw%s: p50 %.2f, p99 %.2f\n",
                  i == 0 ? " (normal)" : " (SCHED_FIFO)",
                  rows[i + 1].f.p50 / std::max(1.0, rows[i].f.p50),
                  rows[i + 1].f.p99 / std::max(1.0, rows[i].f.p99));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hubot_raven_link_bench: %s\n", e.what());
    return 1;
  }
}
