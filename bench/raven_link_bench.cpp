// The Raven link round trip at 1 kHz over loopback UDP: raven_bridge sends a 124-byte packet
// every millisecond to sim_raven, which answers each with its state (echoing the command's
// sequence); the bridge times send → echo. Both are the real components, each in its own
// Process (own thread, its own sockets). Side by side with the reference: a raw UDP ping-pong
// of 124-byte datagrams at 1 kHz between two threads blocking in poll(), no framework.
//
//   hubot_raven_link_bench [--duration S]   (default 60)
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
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

void realtime() {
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
        raven.send_to("127.0.0.1", master.port(), std::span(buf).first(static_cast<std::size_t>(n)));
      }
    }
  });
  const std::size_t count = static_cast<std::size_t>(seconds * 1000);
  std::vector<std::atomic<std::int64_t>> sent_at(count);
  std::vector<double> rtt;
  rtt.reserve(count);
  auto ns = [] { return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(); };
  std::thread answers([&] {  // the master's receiving side, timing each answer on arrival
    realtime();
    std::vector<std::uint8_t> buf(2048);
    pollfd pfd{master.fd(), POLLIN, 0};
    while (!stop.load()) {
      if (::poll(&pfd, 1, 10) <= 0) continue;
      const std::int64_t now = ns();
      for (long n; (n = master.receive(buf)) >= 0;) {
        std::uint32_t seq;
        std::memcpy(&seq, buf.data(), 4);
        if (seq >= 1 && seq <= count) rtt.push_back(static_cast<double>(now - sent_at[seq - 1].load()) * 1e-3);
      }
    }
  });
  realtime();
  auto next = Clock::now();
  hubot::raven::Packet p;
  for (std::uint32_t s = 1; s <= count; ++s) {
    std::this_thread::sleep_until(next += 1ms);
    p.sequence = s;
    sent_at[s - 1].store(ns());
    master.send_to("127.0.0.1", raven.port(), hubot::raven::encode(p));
  }
  std::this_thread::sleep_for(50ms);
  stop.store(true);
  echo.join();
  answers.join();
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

std::unique_ptr<hubot::Process> launch(const hubot::Catalog& catalog, const std::string& yaml, const std::string& name) {
  const auto g = hubot::check_graph_text(yaml, name + ".yaml", {}, catalog);
  if (!g.ok()) throw std::runtime_error(g.problems[0].str());
  auto p = std::make_unique<hubot::Process>(hubot::ProcessOptions{97, hubot::ClockKind::kWall, name, {}, {}, {}});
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
  auto raven = launch(catalog, "graph: raven\ncomponents:\n  - {name: raven, type: sim_raven, params: {command_port: " +
                                   std::to_string(command) + ", state_port: " + std::to_string(state) + "}}\n",
                      "raven");
  std::this_thread::sleep_for(100ms);
  auto bridge = launch(catalog, "graph: bridge\ncomponents:\n  - {name: bridge, type: raven_bridge, params: {raven_port: " +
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
      std::fprintf(stderr, "hubot_raven_link_bench: --duration must be a positive number of seconds\n");
      return 2;
    }
  }
  try {
    const Figures ref = raw_udp(seconds);
    const Figures hub = components(seconds);
    std::printf("Raven link round trip at 1 kHz over loopback UDP, %.0f s each\n", seconds);
    std::printf("%-34s %9s %9s %9s %9s %14s %12s\n", "", "p50 [us]", "p99 [us]", "max [us]", "packets", "lost commands",
                "lost states");
    for (const auto& [name, f] : {std::pair{"raw UDP ping-pong (reference)", ref}, std::pair{"raven_bridge <-> sim_raven", hub}})
      std::printf("%-34s %9.0f %9.0f %9.0f %9llu %14llu %12llu\n", name, f.p50, f.p99, f.max,
                  static_cast<unsigned long long>(f.sent), static_cast<unsigned long long>(f.lost_commands),
                  static_cast<unsigned long long>(f.lost_states));
    std::printf("ratio p50 %.2f, p99 %.2f (components / raw)\n", hub.p50 / std::max(1.0, ref.p50),
                hub.p99 / std::max(1.0, ref.p99));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hubot_raven_link_bench: %s\n", e.what());
    return 1;
  }
}
