// raven_bridge with sim_raven as real components: over UDP on loopback under the wall clock
// (separate Processes, as on the rig), and through the in-process link under the simulated
// clock with the fake-publisher harness (deterministic, bit for bit).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <hubot/idl/msgs.hpp>
#include <thread>

#include "hubot/raven/itp.hpp"
#include "hubot/raven/sim.hpp"
#include "hubot/raven/udp.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using namespace hubot;
using namespace hubot::raven;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

std::uint16_t free_port() { return UdpSocket(0).port(); }

/// Absolute targets for both arms: the gold arm on a circle of radius 2 cm (one turn in 4 s)
/// around its home, the green arm still at home.
msg::RobotCommand circle(double t) {
  msg::RobotCommand c;
  c.kind(msg::COMMAND_ABSOLUTE);
  const SimOptions home;
  for (std::size_t a = 0; a < 2; ++a) {
    Eigen::Vector3d p = home.home[a].position;
    if (a == 0)
      p += 0.02 * Eigen::Vector3d(std::sin(2 * M_PI * t / 4), 1 - std::cos(2 * M_PI * t / 4), 0);
    auto& arm = c.arms()[a];
    arm.active(true);
    arm.target().position().x(p.x());
    arm.target().position().y(p.y());
    arm.target().position().z(p.z());
    arm.target().orientation().w(1);
    arm.grasp(home.home[a].grasp);
  }
  return c;
}

Eigen::Vector3d tip(const msg::RobotState& s, std::size_t a) {
  const auto& p = s.arms()[a].tip().position();
  return {p.x(), p.y(), p.z()};
}
Eigen::Vector3d tip(const msg::RobotCommand& c, std::size_t a) {
  const auto& p = c.arms()[a].target().position();
  return {p.x(), p.y(), p.z()};
}

// ---------------------------------------------------------------------------------------
// Simulated clock: the in-process link.

/// The simulated Raven and the bridge on the in-process link, no pedal.
std::unique_ptr<hubot::testing::Harness> raven_loop(
    const std::string& bridge_params = "use_pedal: false") {
  return hubot::testing::Harness::from_graph(
      "graph: raven_loop\ncomponents:\n  - {name: raven, type: sim_raven}\n"
      "  - {name: bridge, type: raven_bridge, params: {" +
      bridge_params + "}}\n");
}

struct SimRun {
  std::vector<double> trace;  ///< every published coordinate, in order
  double worst_error = 0;     ///< gold tip vs its target over the last 3 s [m]
  std::size_t states = 0, invalid = 0;
  std::string summary;
};

SimRun run_simulated() {
  auto h = raven_loop();
  auto commands = h->publisher<msg::RobotCommand>("robot/servo_cp");
  auto& states = h->probe<msg::RobotState>("robot/measured_cp");
  SimRun r;
  h->advance(20ms);
  for (int i = 0; i < 4000; ++i) {
    const double t = 0.001 * i;
    commands.publish(circle(t));
    h->advance(1ms);
    if (i >= 1000 && !states.empty() && states.last().valid())
      r.worst_error = std::max(r.worst_error, (tip(states.last(), 0) - tip(circle(t), 0)).norm());
  }
  for (const auto& s : states.samples()) {
    ++r.states;
    r.invalid += s.valid() ? 0 : 1;
    for (std::size_t a = 0; a < 2; ++a)
      for (int k = 0; k < 3; ++k) r.trace.push_back(tip(s, a)[k]);
  }
  h->process().stop();
  r.summary = h->process().summary();
  EXPECT_TRUE(h->failures().empty());
  return r;
}

TEST(RavenLink, OnTheSimulatedClockTheRavenFollowsAPathBitForBitTwice) {
  const SimRun a = run_simulated();
  const SimRun b = run_simulated();
  // At 31 mm/s with a 5 ms lag and one cycle each way: well within half a millimetre.
  EXPECT_LT(a.worst_error, 0.5e-3);
  EXPECT_GT(a.states, 3900u);
  EXPECT_LT(a.invalid, 25u) << "only before the first state";
  ASSERT_EQ(a.trace.size(), b.trace.size());
  EXPECT_EQ(std::memcmp(a.trace.data(), b.trace.data(), a.trace.size() * sizeof(double)), 0)
      << "two runs of the same graph differ";
  EXPECT_THAT(a.summary, HasSubstr("counters: received"));
  EXPECT_THAT(a.summary, HasSubstr("sent "));
}

TEST(RavenLink, InProcessBadDatagramsAreCountedByBothSidesInTheSummary) {
  auto h = raven_loop(
      "use_pedal: false, state_source_port: -1");  // states from the Raven's own port alone
  h->advance(10ms);
  LocalSocket intruder(40000);
  const std::vector<std::uint8_t> junk(60, 0xAB);
  EXPECT_TRUE(intruder.send_to(Sender{kLoopback, kCommandPort}, junk));
  EXPECT_TRUE(intruder.send_to(Sender{kLoopback, kStatePort}, junk));
  h->advance(10ms);
  h->process().stop();
  std::uint64_t raven_wrong = 0, bridge_wrong = 0;
  for (const auto& c : h->process().counters()) {
    if (c.name != "rejected wrong size") continue;
    (c.component == "raven" ? raven_wrong : bridge_wrong) = c.value;
  }
  EXPECT_EQ(raven_wrong, 1u);
  EXPECT_EQ(bridge_wrong, 0u) << "the bridge takes state datagrams from the Raven alone";
  EXPECT_THAT(h->process().summary(), HasSubstr("rejected wrong size 1"));
  EXPECT_THAT(h->process().summary(), HasSubstr("rejected not from the Raven 1"));
}

TEST(RavenLink, OnlyOneWriterCommandsTheRobotAndEveryOtherIsRefusedAndCounted) {
  auto h = raven_loop();
  // The graph names no writer of robot/servo_cp: the one there is, is obeyed; a second is not.
  auto console = h->publisher<msg::RobotCommand>("robot/servo_cp");
  auto intruder =
      h->foreign_publisher<msg::RobotCommand>("robot/servo_cp", "hubot topic pub (pid 7)");
  auto& states = h->probe<msg::RobotState>("robot/measured_cp");
  h->advance(20ms);
  for (int i = 0; i < 1000; ++i) {
    console.publish(circle(0));   // hold at home
    intruder.publish(circle(1));  // 2.8 cm away
    h->advance(1ms);
  }
  ASSERT_FALSE(states.empty());
  EXPECT_LT((tip(states.last(), 0) - tip(circle(0), 0)).norm(), 1e-4)
      << "the robot obeyed the second writer";
  h->process().stop();
  std::uint64_t refused = 0;
  for (const auto& c : h->process().counters())
    if (c.component == "bridge" && c.name == "robot/servo_cp refused (not its writer)")
      refused = c.value;
  EXPECT_EQ(refused, 1000u) << h->process().summary();
}

// ---------------------------------------------------------------------------------------
// Wall clock: real UDP between Processes.

struct Ports {
  std::uint16_t command = free_port(), state = free_port();
};

std::unique_ptr<Process> launch(const std::string& yaml, const std::string& name) {
  static const Catalog catalog = Catalog::load();
  const auto g = check_graph_text(yaml, name + ".yaml", {}, catalog);
  if (!g.ok()) throw std::runtime_error(g.problems[0].str());
  auto p = std::make_unique<Process>(
      ProcessOptions{hubot::testing::isolated_domain(), ClockKind::kWall, name, {}, {}, {}, {}});
  for (const auto& c : g.components) p->add(c);
  p->start();
  return p;
}

std::unique_ptr<Process> launch_raven(const Ports& ports) {
  return launch(
      "graph: raven\ncomponents:\n  - {name: raven, type: sim_raven, params: {command_port: " +
          std::to_string(ports.command) + ", state_port: " + std::to_string(ports.state) + "}}\n",
      "raven");
}

std::unique_ptr<Process> launch_bridge(const Ports& ports,
                                       const std::string& extra = "use_pedal: false") {
  return launch(
      "graph: bridge\ncomponents:\n  - {name: bridge, type: raven_bridge, params: {raven_port: " +
          std::to_string(ports.command) + ", state_port: " + std::to_string(ports.state) + ", " +
          extra + "}}\n",
      "bridge");
}

/// The test's own DDS ends: commands in, states out, on the bridge's domain.
struct Console {
  explicit Console(Process& p)
      : writer(p.dds().create_writer("robot/servo_cp", "hubot::msg::RobotCommand",
                                     builtin_qos_profiles().at("command"))),
        reader(p.dds().create_reader("robot/measured_cp", "hubot::msg::RobotState",
                                     builtin_qos_profiles().at("sensor"), [] {})) {}
  /// Takes what arrived; returns the newest.
  std::optional<msg::RobotState> take(std::vector<msg::RobotState>* all = nullptr) {
    std::optional<msg::RobotState> last;
    msg::RobotState s;
    SampleInfo info;
    while (reader->take(&s, info)) {
      last = s;
      if (all) all->push_back(s);
    }
    return last;
  }
  std::shared_ptr<DdsWriter> writer;
  std::unique_ptr<DdsReader> reader;
};

TEST(RavenLink, ABridgeAloneSendsKeepAlivesAtOneKilohertzAndHoldsStill) {
  UdpSocket raven(0);  // stands where the Raven's command port would be
  const std::uint16_t state = free_port();
  auto bridge = launch(
      "graph: bridge\ncomponents:\n  - {name: bridge, type: raven_bridge, params: {raven_port: " +
          std::to_string(raven.port()) + ", state_port: " + std::to_string(state) + "}}\n",
      "bridge");
  Console console(*bridge);
  std::vector<std::uint8_t> buf(2048);
  std::vector<Packet> got;
  const auto until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() <
         until) {  // read as they come: a socket buffer holds ~200
    for (long n; (n = raven.receive(buf)) >= 0;) {
      ASSERT_EQ(n, 124);
      got.push_back(*decode(std::span(buf).first(124)).packet);
    }
    std::this_thread::sleep_for(2ms);
  }
  std::vector<msg::RobotState> states;
  console.take(&states);
  bridge->stop();
  ASSERT_GT(got.size(), 200u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, i + 1);
    EXPECT_EQ(got[i].surgeon_mode, 0);
    EXPECT_EQ(got[i].checksum, checksum(got[i]));
    EXPECT_EQ(got[i].delx[0] | got[i].dely[0] | got[i].delz[0] | got[i].delx[1] | got[i].dely[1] |
                  got[i].delz[1],
              0);
    EXPECT_EQ(got[i].qw[0], 1.0);
  }
  ASSERT_FALSE(states.empty()) << "no robot state published";
  for (const auto& s : states) EXPECT_FALSE(s.valid());
}

TEST(RavenLink, OverUdpTheRavenFollowsAPath) {
  const Ports ports;
  auto raven = launch_raven(ports);
  auto bridge = launch_bridge(ports);
  Console console(*bridge);
  // Two measures, so that the machine's stalls (a sanitizer build, a loaded core) do not
  // count as the link's fault: off the path is the arm's place against the circle itself,
  // whenever it got there; behind is its lag against the target of this instant, at the median.
  const Eigen::Vector3d centre = SimOptions{}.home[0].position + Eigen::Vector3d(0, 0.02, 0);
  double off_path = 0, last_angle = 0;
  std::vector<double> behind;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 3000; ++i) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto c = circle(t);
    console.writer->write(&c);
    std::this_thread::sleep_for(1ms);
    if (auto s = console.take(); s && s->valid() && t > 1.0) {
      const Eigen::Vector3d d = tip(*s, 0) - centre;
      off_path = std::max(off_path, std::hypot(std::hypot(d.x(), d.y()) - 0.02, d.z()));
      behind.push_back((tip(*s, 0) - tip(circle(t), 0)).norm());
      last_angle = std::atan2(d.x(), -d.y());  // 0 at home, as the circle's phase
    }
  }
  const double ran =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bridge->stop();
  raven->stop();
  ASSERT_GT(behind.size(), 1000u);
  std::nth_element(behind.begin(), behind.begin() + behind.size() / 2, behind.end());
  EXPECT_LT(off_path, 1e-3) << "the arm left the circle";
  EXPECT_LT(behind[behind.size() / 2], 1e-3) << "the arm lags the commands at the median";
  // And it went round with them: its last place is where the circle was at the end.
  const double phase = std::remainder(2 * M_PI * ran / 4, 2 * M_PI);
  EXPECT_LT(std::abs(std::remainder(last_angle - phase, 2 * M_PI)), 0.3)
      << "at " << last_angle << " rad, not " << phase;
}

TEST(RavenLink, LinkLossTurnsTheStateInvalidWithinTheTimeoutAndARestartResumesCleanly) {
  const Ports ports;
  auto raven = launch_raven(ports);
  auto bridge = launch_bridge(ports);
  Console console(*bridge);
  auto drive = [&](double seconds, std::vector<msg::RobotState>* all) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      const auto c = circle(0.5);  // a fixed target 1.4 cm from home
      console.writer->write(&c);
      std::this_thread::sleep_for(1ms);
      console.take(all);
    }
  };
  std::vector<msg::RobotState> before;
  drive(0.5, &before);
  ASSERT_FALSE(before.empty());
  ASSERT_TRUE(before.back().valid());
  EXPECT_LT((tip(before.back(), 0) - tip(circle(0.5), 0)).norm(), 1e-5);

  raven->stop();
  raven.reset();
  const auto stopped = std::chrono::steady_clock::now();
  std::optional<double> invalid_after;
  while (!invalid_after && std::chrono::steady_clock::now() - stopped < 2s) {
    if (auto s = console.take(); s && !s->valid())
      invalid_after =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped).count();
    std::this_thread::sleep_for(200us);
  }
  ASSERT_TRUE(invalid_after) << "the state never turned invalid";
  // 50 ms timeout; a loaded machine may add a few ms of scheduling.
  EXPECT_LT(*invalid_after, 0.08);

  // A restarted Raven (at its home again, counting from 1): the bridge takes it up and moves
  // the arm from where it is, every step capped.
  raven = launch_raven(ports);
  std::vector<msg::RobotState> after;
  drive(1.0, &after);
  bridge->stop();
  std::vector<Eigen::Vector3d> tips;
  for (const auto& s : after)
    if (s.valid()) tips.push_back(tip(s, 0));
  ASSERT_GT(tips.size(), 100u);
  EXPECT_LT((tips.front() - SimOptions().home[0].position).norm(), 1e-5)
      << "it did not start from the restarted arm";
  for (std::size_t i = 1; i < tips.size(); ++i)
    EXPECT_LE((tips[i] - tips[i - 1]).norm(), 3e-3 + 1e-6);
  EXPECT_LT((tips.back() - tip(circle(0.5), 0)).norm(), 1e-5);
  bool counted = false;
  for (const auto& c : bridge->counters())
    if (c.name == "link losses") counted = c.value == 1;
  EXPECT_TRUE(counted) << bridge->summary();
}

TEST(RavenLink, ByDefaultAStateSenderBesideTheRavenOnAnotherPortIsTaken) {
  // The Raven's control software holds its command port; a state sender beside it on the Raven
  // computer sends from a port of its own. Once, the default took states from the command port
  // alone, and such a link never came up.
  const Ports ports;
  auto bridge = launch_bridge(ports);
  UdpSocket sender(0);  // any port of the Raven's address (here the loopback)
  SimulatedRaven raven;
  for (int i = 0; i < 300; ++i) {
    sender.send_to(Sender{kLoopback, ports.state}, encode(raven.state_packet()));
    std::this_thread::sleep_for(1ms);
  }
  bridge->stop();
  std::uint64_t states = 0, strangers = 0;
  for (const auto& c : bridge->counters()) {
    if (c.name == "states") states = c.value;
    if (c.name == "rejected not from the Raven") strangers = c.value;
  }
  EXPECT_GT(states, 250u) << bridge->summary();
  EXPECT_EQ(strangers, 0u) << bridge->summary();
}

TEST(RavenLink, MalformedDatagramsAreCountedByBothSides) {
  const Ports ports;
  auto raven = launch_raven(ports);
  auto bridge = launch_bridge(
      ports, "use_pedal: false, state_source_port: -1");  // the Raven's own port alone
  UdpSocket intruder(0);
  std::vector<std::uint8_t> junk(124, 0xFF);  // right size, the doubles NaN
  const std::vector<std::uint8_t> small(7, 1);
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 3; ++i) {
    intruder.send_to(Sender{kLoopback, ports.command}, junk);
    intruder.send_to(Sender{kLoopback, ports.state}, junk);
    intruder.send_to(Sender{kLoopback, ports.command}, small);
    intruder.send_to(Sender{kLoopback, ports.state}, small);
  }
  // A well-formed state packet from another port: refused all the same.
  Packet spoof = SimulatedRaven().state_packet();
  spoof.sequence = 4000000000u;
  spoof.checksum = checksum(spoof);
  intruder.send_to(Sender{kLoopback, ports.state}, encode(spoof));
  std::this_thread::sleep_for(100ms);
  bridge->stop();
  raven->stop();
  auto count = [](const Process& p, const std::string& name) {
    for (const auto& c : p.counters())
      if (c.name == name) return c.value;
    return std::uint64_t{0};
  };
  EXPECT_EQ(count(*raven, "rejected wrong size"), 3u) << raven->summary();
  EXPECT_EQ(count(*raven, "rejected non-finite quaternion"), 3u) << raven->summary();
  // The bridge takes state datagrams from the Raven's address and port alone: the intruder's
  // are refused before they are read, however well formed.
  EXPECT_EQ(count(*bridge, "rejected not from the Raven"), 7u) << bridge->summary();
  EXPECT_EQ(count(*bridge, "rejected wrong size"), 0u) << bridge->summary();
  EXPECT_GT(count(*bridge, "states"), 50u);
}

}  // namespace
