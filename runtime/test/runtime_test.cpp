// The component runtime: both clocks, delivery, determinism, serialized callbacks,
// failures reported by name, the component API's checks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mutex>
#include <thread>
#include <vector>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const Catalog& catalog() {
  static const Catalog c = Catalog::load();
  return c;
}

const char* kPair = R"(
graph: pair
components:
  - name: talker
    type: test_talker
    params: {rate: 1000}
  - name: listener
    type: test_listener
)";

std::int64_t receive_time(const msg::PoseStamped& echo) {
  return std::stoll(echo.header().frame_id().substr(2));
}

// The CLI's tools find a server-discovered graph as ROS 2 tools do: ROS_DISCOVERY_SERVER.
TEST(Network, RosDiscoveryServerNamesTheServerForTools) {
  unsetenv("ROS_DISCOVERY_SERVER");
  EXPECT_FALSE(NetworkOptions::from_environment().discovery_server) << "unset: multicast";
  setenv("ROS_DISCOVERY_SERVER", "10.0.0.1:11888", 1);
  auto n = NetworkOptions::from_environment();
  ASSERT_TRUE(n.discovery_server);
  EXPECT_EQ(n.discovery_server->address, "10.0.0.1");
  EXPECT_EQ(n.discovery_server->port, 11888);
  EXPECT_EQ(n.discovery_server->id, 0);
  EXPECT_TRUE(n.observer) << "a tool hears every endpoint";
  setenv("ROS_DISCOVERY_SERVER", ";10.0.0.2", 1);  // the server of id 1, default port
  n = NetworkOptions::from_environment();
  ASSERT_TRUE(n.discovery_server);
  EXPECT_EQ(n.discovery_server->id, 1);
  EXPECT_EQ(n.discovery_server->port, 11811);
  for (const char* bad : {"console:11811", "10.0.0.1:0", "10.0.0.1:port"}) {
    setenv("ROS_DISCOVERY_SERVER", bad, 1);
    try {
      NetworkOptions::from_environment();
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(),
                  ::testing::HasSubstr(std::string("ROS_DISCOVERY_SERVER='") + bad + "'"));
    }
  }
  unsetenv("ROS_DISCOVERY_SERVER");
}

TEST(SimulatedClock, TwoComponentsExchangeEverySampleAtTheTimeItIsPublished) {
  auto h = hubot::testing::Harness::from_graph(kPair);
  auto& echo = h->probe<msg::PoseStamped>("echo");
  h->advance(100ms);
  ASSERT_EQ(echo.count(), 100u);
  for (std::size_t i = 0; i < echo.count(); ++i) {
    const auto& e = echo.samples()[i];
    EXPECT_EQ(e.header().seq(), i + 1);
    // Published at t = (i+1) ms; the listener saw it at that same t.
    EXPECT_EQ(stamp_ns(e.header()), static_cast<std::int64_t>(i + 1) * 1000000);
    EXPECT_EQ(receive_time(e), stamp_ns(e.header()));
  }
  EXPECT_EQ(h->now(), 100ms);
  EXPECT_TRUE(h->failures().empty());
}

TEST(SimulatedClock, AnotherProcessOnTheSameDomainNeitherReachesNorHearsTheGraph) {
  // Two simulated rigs launched at once on one domain (two CI tests) must not see each other:
  // a flood of the same topic from another participant changes nothing in this run. Nor does
  // anything the graph publishes leave it: a simulation on the rig's domain must never
  // command the rig.
  auto h = hubot::testing::Harness::from_graph(kPair);
  auto& echo = h->probe<msg::PoseStamped>("echo");
  DdsSession other(h->process().dds().domain(), "another-process");
  std::atomic<int> heard{0};
  std::atomic<DdsReader*> ready{nullptr};
  QosProfile deep;
  deep.depth = 10000;
  auto listener = other.create_reader("echo", "hubot::msg::PoseStamped", deep, [&] {
    msg::PoseStamped s;
    SampleInfo i;
    if (DdsReader* r = ready.load())
      while (r->take(&s, i))
        if (s.header().seq() != 999999) ++heard;  // not the other participant's own flood
  });
  ready = listener.get();
  auto writer = other.create_writer("chatter", "hubot::msg::PoseStamped", QosProfile{});
  auto echo_writer = other.create_writer("echo", "hubot::msg::PoseStamped", QosProfile{});
  std::atomic<bool> stop{false};
  std::thread flood([&] {
    msg::PoseStamped p;
    p.header().seq(999999);
    while (!stop) {
      writer->write(&p);
      echo_writer->write(&p);
      std::this_thread::sleep_for(50us);
    }
  });
  std::this_thread::sleep_for(300ms);  // discovery: the flood would be matched by now
  for (int i = 0; i < 20; ++i) {
    h->advance(50ms);
    std::this_thread::sleep_for(5ms);  // room for the other participant's samples to arrive
  }
  stop = true;
  flood.join();
  ASSERT_EQ(echo.count(), 1000u);
  for (std::size_t i = 0; i < echo.count(); ++i) {
    const auto& e = echo.samples()[i];
    ASSERT_EQ(e.header().seq(), i + 1);
    ASSERT_EQ(receive_time(e), stamp_ns(e.header())) << i;
  }
  EXPECT_EQ(writer->matched_readers(), 0)
      << "the graph's readers are not matched by another participant's writers";
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(heard.load(), 0) << "the graph's echoes reached another participant";
  ready = nullptr;
}

TEST(SimulatedClock, TimersFireInTimeOrder) {
  auto h = hubot::testing::Harness::from_graph(R"(
graph: two_rates
components:
  - {name: fast, type: test_talker, params: {rate: 300}}
  - {name: slow, type: test_talker, params: {rate: 70}, remap: {chatter: chatter2}}
  - {name: listener, type: test_listener}
)");
  auto& echo = h->probe<msg::PoseStamped>("echo");
  h->advance(1s);
  EXPECT_EQ(echo.count(), 300u + 70u);
  for (std::size_t i = 1; i < echo.count(); ++i)
    EXPECT_LE(stamp_ns(echo.samples()[i - 1].header()), stamp_ns(echo.samples()[i].header())) << i;
}

std::vector<std::vector<std::uint8_t>> run_demo() {
  auto h = hubot::testing::Harness::from_graph(R"(
graph: demo
components:
  - {name: robot, type: motion_generator, params: {rate: 500}}
  - {name: monitor, type: motion_monitor, params: {report_rate: 50}}
)");
  auto& state = h->probe<msg::RobotState>("robot/measured_cp");
  auto& stats = h->probe<msg::MotionStats>("monitor/motion_stats");
  h->advance(2s);
  std::vector<std::vector<std::uint8_t>> out;
  for (const auto& s : state.samples())
    out.push_back(hubot::testing::detail::serialize("hubot::msg::RobotState", &s));
  for (const auto& s : stats.samples())
    out.push_back(hubot::testing::detail::serialize("hubot::msg::MotionStats", &s));
  return out;
}

TEST(SimulatedClock, TwoRunsGiveBitIdenticalOutputs) {
  const auto a = run_demo();
  const auto b = run_demo();
  EXPECT_EQ(a.size(), 1000u + 100u);
  EXPECT_EQ(a, b);
}

struct WallRun {
  std::unique_ptr<Process> process;
  std::unique_ptr<DdsReader> reader;
  std::atomic<int> received{0};
};

std::unique_ptr<WallRun> start_wall(const std::string& yaml) {
  const auto g = check_graph_text(yaml, "wall.yaml", {}, catalog());
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.problems[0].str());
  auto run = std::make_unique<WallRun>();
  run->process = std::make_unique<Process>(ProcessOptions{
      hubot::testing::isolated_domain(), ClockKind::kWall, "wall-test", {}, {}, {}, {}});
  WallRun* r = run.get();
  QosProfile q;
  q.depth = 10000;
  run->reader = run->process->dds().create_reader("echo", "hubot::msg::PoseStamped", q, [r] {
    msg::PoseStamped s;
    SampleInfo i;
    while (r->reader && r->reader->take(&s, i)) r->received++;
  });
  for (const auto& c : g.components) run->process->add(c);
  run->process->start();
  return run;
}

TEST(WallClock, TwoComponentsExchangeSamples) {
  const auto before_start = std::chrono::steady_clock::now();
  auto run = start_wall(R"(
graph: pair
components:
  - {name: talker, type: test_talker, params: {rate: 200}}
  - {name: listener, type: test_listener}
)");
  run->process->run(500ms);
  run->process->stop();
  const double ran_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - before_start).count();
  // 200 Hz for 0.5 s: about 100; a loaded machine may lose a few ticks, never gain. The timer
  // runs from start() to stop(), which is longer than run()'s 0.5 s when start() is slow
  // (103 heard once, loaded): at most one tick per period of that time, and the first.
  EXPECT_GT(run->received.load(), 50);
  EXPECT_LE(run->received.load(), static_cast<int>(ran_s * 200) + 1) << "in " << ran_s << " s";
  const auto summary = run->process->summary();
  EXPECT_THAT(summary, HasSubstr("timer talk"));
  EXPECT_THAT(summary, HasSubstr("lateness p50"));
  EXPECT_TRUE(run->process->failures().empty());
}

void expect_no_overlap(bool own_thread) {
  auto run = start_wall(std::string(R"(
graph: overlap
components:
  - {name: a, type: test_talker, params: {rate: 2000}}
  - {name: b, type: test_talker, params: {rate: 1500}, remap: {chatter: chatter2}}
  - {name: listener, type: test_listener, params: {work: 0.2}, own_thread: )") +
                        (own_thread ? "true" : "false") + "}\n");
  run->process->run(700ms);
  run->process->stop();
  // The listener throws if two of its callbacks ever run at once.
  EXPECT_TRUE(run->process->failures().empty())
      << (run->process->failures().empty() ? "" : run->process->failures()[0]);
  EXPECT_GT(run->received.load(), 100);
}

TEST(WallClock, CallbacksOfOneComponentNeverOverlap) { expect_no_overlap(false); }
TEST(WallClock, CallbacksOnAnOwnThreadNeverOverlap) { expect_no_overlap(true); }

TEST(WallClock, OwnThreadComponentReportsIt) {
  auto run = start_wall(R"(
graph: own
components:
  - {name: talker, type: test_talker, params: {rate: 1000}, own_thread: true}
  - {name: listener, type: test_listener}
)");
  run->process->run(200ms);
  run->process->stop();
  // The talker does not declare itself a control loop: its own thread stays at normal priority.
  EXPECT_THAT(run->process->summary(), HasSubstr("[own thread]"));
  EXPECT_THAT(run->process->summary(), Not(HasSubstr("SCHED_FIFO")));
}

// Real-time publishers: queued on the loop's thread, written in order by the runtime's
// publishing thread; a full ring drops and counts.
struct Heard {
  std::mutex mutex;
  std::vector<std::uint32_t> seqs;
  std::atomic<DdsReader*> ready{nullptr};
};

/// Runs a talker with `params` on its own thread for `d`, stopped, its samples heard.
/// The reader goes before the process whose participant made it.
std::unique_ptr<Process> run_talker(const std::string& params, std::chrono::milliseconds d,
                                    Heard& heard, const std::string& type = "test_talker") {
  const auto g = check_graph_text("graph: rt\ncomponents:\n  - {name: talker, type: " + type +
                                      ", own_thread: true, params: " + params + "}\n",
                                  "rt.yaml", {}, catalog());
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.problems[0].str());
  auto p = std::make_unique<Process>(ProcessOptions{
      hubot::testing::isolated_domain(), ClockKind::kWall, "rt-test", {}, {}, {}, {}});
  QosProfile q;
  q.depth = 100000;
  std::unique_ptr<DdsReader> reader =
      p->dds().create_reader("chatter", "hubot::msg::PoseStamped", q, [&heard] {
        msg::PoseStamped s;
        SampleInfo i;
        if (DdsReader* r = heard.ready.load())
          while (r->take(&s, i)) {
            std::lock_guard<std::mutex> lock(heard.mutex);
            heard.seqs.push_back(s.header().seq());
          }
      });
  heard.ready.store(reader.get());
  for (const auto& c : g.components) p->add(c);
  p->start();
  p->run(d);
  p->stop();
  std::this_thread::sleep_for(100ms);  // the reader's own delivery
  heard.ready.store(nullptr);
  reader.reset();
  return p;
}

TEST(WallClock, ARealtimePublisherWritesEverySampleInOrder) {
  Heard heard;
  // The ring holds the whole run, so no stall of the publishing thread can fill it, and 1 s
  // leaves the timer room for missed ticks: whatever is missing or out of order here, the
  // ring-to-DDS path lost or reordered it. (With the talker's 16, a stall of 16 ms on a loaded
  // machine dropped one, counted, as it should.)
  auto p = run_talker("{rate: 1000, count: 300, queue: 300, realtime: true}", 1000ms, heard);
  std::lock_guard<std::mutex> lock(heard.mutex);
  ASSERT_EQ(heard.seqs.size(), 300u) << p->summary();
  for (std::size_t i = 0; i < heard.seqs.size(); ++i) ASSERT_EQ(heard.seqs[i], i + 1);
  EXPECT_THAT(p->summary(), HasSubstr("published 300 "));
}

TEST(WallClock, ARealtimeComponentsOutputsAreRingBackedByDefault) {
  Heard heard;
  // Declared real-time, no ring asked for: its publisher has the default ring all the same.
  auto p = run_talker("{rate: 1000, count: 200}", 1000ms, heard, "test_rt_talker");
  ASSERT_THAT(p->summary(), HasSubstr("chatter dropped")) << "the ring's drop counter exists";
  const std::uint64_t dropped = hubot::testing::counter_value(*p, "chatter dropped");
  // A stall of the publishing thread longer than the default ring (64 ms) may drop, counted;
  // what is written is written in order.
  std::lock_guard<std::mutex> lock(heard.mutex);
  EXPECT_EQ(heard.seqs.size() + dropped, 200u) << p->summary();
  ASSERT_FALSE(heard.seqs.empty()) << p->summary();
  for (std::size_t i = 1; i < heard.seqs.size(); ++i)
    ASSERT_LT(heard.seqs[i - 1], heard.seqs[i]) << p->summary();
}

TEST(WallClock, AComponentNotDeclaredRealtimeWritesAtOnce) {
  Heard heard;
  auto p = run_talker("{rate: 1000, count: 50}", 200ms, heard);
  EXPECT_THAT(p->summary(), Not(HasSubstr("dropped"))) << "no ring";
  std::lock_guard<std::mutex> lock(heard.mutex);
  EXPECT_EQ(heard.seqs.size(), 50u) << p->summary();
}

TEST(WallClock, AFullRealtimeRingDropsTheSampleAndCountsIt) {
  Heard heard;
  // 400 samples at once into a ring of 4: most cannot wait.
  auto p = run_talker("{rate: 10, count: 400, burst: 400, queue: 4, realtime: true}", 300ms, heard);
  const std::uint64_t dropped = hubot::testing::counter_value(*p, "chatter dropped");
  EXPECT_GT(dropped, 0u) << p->summary();
  EXPECT_THAT(p->summary(), HasSubstr("chatter dropped"));
  std::lock_guard<std::mutex> lock(heard.mutex);
  EXPECT_EQ(heard.seqs.size() + dropped, 400u)
      << "every sample is either written or counted as dropped";
}

TEST(SimulatedClock, ARealtimePublisherWritesAtOnce) {
  auto h = hubot::testing::Harness::from_graph(R"(
graph: rt
components:
  - {name: talker, type: test_talker, params: {rate: 1000, realtime: true}}
  - {name: listener, type: test_listener}
)");
  auto& echoes = h->probe<msg::PoseStamped>("echo");
  h->advance(10ms);
  ASSERT_EQ(echoes.count(), 10u);
  for (std::size_t i = 0; i < 10; ++i)
    EXPECT_EQ(receive_time(echoes.samples()[i]), static_cast<std::int64_t>(i + 1) * 1000000)
        << "heard at the tick";
}

TEST(Histogram, NoQuantileIsAboveTheMaximum) {
  // Under the simulated clock every duration is 0: the summary printed "p50 1 us ... max 0 us".
  Histogram zero;
  for (int i = 0; i < 10; ++i) zero.add(0ns);
  EXPECT_EQ(zero.quantile_us(0.5), 0);
  EXPECT_EQ(zero.quantile_us(0.99), 0);
  EXPECT_EQ(zero.max_us(), 0);
  Histogram small;
  small.add(300ns);
  small.add(200ns);
  EXPECT_NEAR(small.quantile_us(0.5), 0.3, 1e-12);  // bin [0, 1) holds both: bounded by the maximum
  EXPECT_LE(small.quantile_us(0.99), small.max_us());
}

TEST(Histogram, QuantilesAreUpperBinEdgesAndTheOverflowBinHoldsTheRest) {
  Histogram h(std::chrono::microseconds(100));
  EXPECT_EQ(h.quantile_us(0.5), 0);
  for (int us = 0; us < 100; ++us) h.add(std::chrono::microseconds(us) + 500ns);
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.quantile_us(0.5), 50);  // the 50th value (49.5 us) lies in bin [49, 50)
  EXPECT_EQ(h.quantile_us(0.99), 99);
  EXPECT_NEAR(h.max_us(), 99.5, 1e-9);
  h.add(std::chrono::milliseconds(5));
  h.add(-1ms);  // negative durations count as zero
  EXPECT_EQ(h.quantile_us(1.0), 101) << "beyond the range: the overflow bin";
  EXPECT_NEAR(h.max_us(), 5000, 1e-9);
  EXPECT_EQ(h.count(), 102u);
}

TEST(WallClock, TheTimerThreadIsRealTimeOnlyWhenItServesAControlLoop) {
  // A control loop placed on the process timer thread (own_thread: false) keeps its
  // real-time ticks; a graph of ordinary components leaves the thread at normal priority.
  auto loop = start_wall(R"(
graph: loop
external: [arbiter/state, robot/measured_cp]
components:
  - {name: talker, type: test_talker, params: {rate: 100}}
  - {name: masters, type: haptic_renderer, own_thread: false}
)");
  loop->process->run(100ms);
  loop->process->stop();
  auto plain = start_wall(R"(
graph: plain
components:
  - {name: talker, type: test_talker, params: {rate: 100}}
  - {name: listener, type: test_listener}
)");
  plain->process->run(100ms);
  plain->process->stop();
  EXPECT_THAT(plain->process->summary(), Not(HasSubstr("SCHED_FIFO")));
  if (hubot::testing::realtime_scheduling_allowed()) {
    const std::string s = loop->process->summary();
    const auto at = s.find("masters ");
    ASSERT_NE(at, std::string::npos) << s;
    EXPECT_THAT(s.substr(at, s.find('\n', at) - at),
                HasSubstr("[timers on the process timer thread, SCHED_FIFO]"))
        << s;
  }
}

std::string start_error(const std::string& fail_in) {
  try {
    hubot::testing::Harness h("test_faulty", "{fail_in: " + fail_in + "}", "faulty");
    h.advance(1ms);
  } catch (const StartError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Failures, ConstructorAndStartFailuresNameTheComponent) {
  EXPECT_EQ(start_error("constructor"),
            "component 'faulty' failed to start: the constructor was told to fail");
  EXPECT_EQ(start_error("start"), "component 'faulty' failed to start: on_start was told to fail");
  EXPECT_EQ(start_error("undeclared_port"),
            "component 'faulty' failed to start: component 'faulty' has no output port 'nowhere' "
            "(declared: none)");
}

TEST(Failures, AThrowingCallbackIsReportedByNameAndStopsTheRun) {
  hubot::testing::Harness h("test_faulty", "{fail_in: timer}", "faulty");
  h.advance(100ms);
  ASSERT_EQ(h.failures().size(), 1u);
  EXPECT_EQ(h.failures()[0], "component 'faulty' threw in timer tick: the timer was told to fail");
  EXPECT_TRUE(h.process().stop_requested());
  EXPECT_EQ(h.now(), 5ms);  // time stopped at the failure
  EXPECT_THAT(h.process().summary(), HasSubstr("errors 1"));

  hubot::testing::Harness s("test_faulty", "{fail_in: callback}", "faulty");
  auto in = s.publisher<msg::PoseStamped>("chatter");
  s.advance(1ms);
  in.publish(msg::PoseStamped());
  ASSERT_EQ(s.failures().size(), 1u);
  EXPECT_EQ(s.failures()[0],
            "component 'faulty' threw in subscription chatter: the callback was told to fail");
}

TEST(Failures, BadParametersAreRejectedBeforeAnythingRuns) {
  try {
    hubot::testing::Harness h("test_talker", "{rate: -5}");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("parameter 'rate' of component 'under_test' (test_talker) is "
                                    "-5, outside the allowed range [0.1, 100000] Hz"));
  }
}

TEST(Startup, NothingIsDeliveredBeforeStart) {
  hubot::testing::Harness h("test_listener");
  auto in = h.publisher<msg::PoseStamped>("chatter");
  auto& echo = h.probe<msg::PoseStamped>("echo");
  in.publish(msg::PoseStamped());
  EXPECT_EQ(echo.count(), 0u);  // held until the components have all started
  h.advance(0ms);
  EXPECT_EQ(echo.count(), 1u);
}

}  // namespace

// A launch's notice line: its kind, its process and its text; anything else is none.
TEST(LaunchNotice, ALineSaysItsKindItsProcessAndItsText) {
  const auto died = hubot::parse_launch_notice(
      "died console/slow console/slow died (exit 3): restarting it (restart 1 of 5)");
  ASSERT_TRUE(died);
  EXPECT_EQ(died->kind, hubot::LaunchNotice::Kind::kDied);
  EXPECT_EQ(died->process, "console/slow");
  EXPECT_EQ(died->text, "console/slow died (exit 3): restarting it (restart 1 of 5)");
  EXPECT_EQ(hubot::parse_launch_notice("back vision/main x")->kind,
            hubot::LaunchNotice::Kind::kBack);
  EXPECT_EQ(hubot::parse_launch_notice("down console/slow y")->kind,
            hubot::LaunchNotice::Kind::kDown);
  EXPECT_FALSE(hubot::parse_launch_notice("gone console/slow z"));
  EXPECT_FALSE(hubot::parse_launch_notice("died console/slow"));
  EXPECT_FALSE(hubot::parse_launch_notice(""));
}
