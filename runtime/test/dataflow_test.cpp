// Dataflow threads (docs/architecture.md, "Dataflow threads"): components given one `thread:`
// run on it, each called as its input arrives from another on the same thread, each sample
// once, no lock and no allocation inside the writer's real-time section; everything else that
// reads the topic still gets it. And the inbox alone: keep last, the slot being delivered never
// written, a sample from another thread queued and waking the loop.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sched.h>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <filesystem>
#include <fstream>
#include <latch>
#include <map>
#include <regex>
#include <set>

#include "../src/host.hpp"
#include "hubot/core/testing/allocations.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/graph.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

const Catalog& catalog() {
  static const Catalog c = Catalog::load();
  return c;
}

/// What a run of a real-time talker and a listener gave: each echo's thread and the thread of
/// the sample it echoes, and the talker's samples heard by a reader beside them.
struct PairRun {
  std::vector<std::pair<long, long>> echoes;  // listener's thread, talker's thread
  std::set<std::uint32_t> echoed;             // the sequence numbers echoed
  int echo_count = 0;
  int chatter_heard = 0;
  std::string summary;
};

long number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  return at == std::string::npos ? -1 : std::stol(text.substr(at + key.size()));
}

/// The talker (test_rt_talker: its outputs ring-backed, its tick a real-time section) publishes
/// 200 samples at 1 kHz; the listener echoes each. `placement` follows each one's entry.
/// The scheduling policy of this process's thread called `name`, or -1 if there is none.
int policy_of_thread(const std::string& name) {
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string n;
    std::getline(comm, n);
    if (n == name) return sched_getscheduler(std::stoi(task.path().filename().string()));
  }
  return -1;
}

PairRun run_pair(const std::string& placement, const std::function<void()>& during = {}) {
  const std::string yaml =
      "graph: chain\ncomponents:\n"
      "  - {name: talker, type: test_rt_talker, params: {rate: 1000, count: 200, queue: 300, "
      "tag_thread: true}" +
      placement + "}\n  - {name: listener, type: test_listener" + placement + "}\n";
  const auto g = check_graph_text(yaml, "chain.yaml", {}, catalog());
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.problems[0].str());
  PairRun run;
  std::mutex mutex;
  {
    Process p(ProcessOptions{
        hubot::testing::isolated_domain(), ClockKind::kWall, "dataflow-test", {}, {}, {}, {}});
    QosProfile deep;
    deep.depth = 10000;
    std::atomic<DdsReader*> echo_reader{nullptr}, chatter_reader{nullptr};
    auto echo = p.dds().create_reader("echo", "hubot::msg::PoseStamped", deep, [&] {
      msg::PoseStamped s;
      SampleInfo i;
      if (DdsReader* r = echo_reader.load())
        while (r->take(&s, i)) {
          std::lock_guard<std::mutex> lock(mutex);
          const std::string& f = s.header().frame_id();
          run.echoes.emplace_back(number_after(f, " tid="), number_after(f, "from=tid="));
          run.echoed.insert(s.header().seq());
          ++run.echo_count;
        }
    });
    auto chatter = p.dds().create_reader("chatter", "hubot::msg::PoseStamped", deep, [&] {
      msg::PoseStamped s;
      SampleInfo i;
      if (DdsReader* r = chatter_reader.load())
        while (r->take(&s, i)) {
          std::lock_guard<std::mutex> lock(mutex);
          ++run.chatter_heard;
        }
    });
    echo_reader.store(echo.get());
    chatter_reader.store(chatter.get());
    for (const auto& c : g.components) p.add(c);
    p.start();
    if (during) during();
    // Until every echo and every sample is in (a sanitizer build is many times slower), and a
    // little longer: a sample delivered twice would be here by then.
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    auto all_in = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return run.echo_count >= 200 && run.chatter_heard >= 200;
    };
    while (!all_in() && std::chrono::steady_clock::now() < deadline) p.run(10ms);
    p.run(100ms);
    p.stop();
    EXPECT_TRUE(p.failures().empty()) << (p.failures().empty() ? "" : p.failures()[0]);
    run.summary = p.summary();
    std::this_thread::sleep_for(50ms);
    echo_reader.store(nullptr);
    chatter_reader.store(nullptr);
  }
  return run;
}

TEST(Dataflow, ComponentsOfOneThreadAreCalledOnItAsTheirInputArrivesEachSampleOnce) {
  const PairRun run = run_pair(", thread: chain");
  ASSERT_FALSE(run.echoes.empty()) << run.summary;
  for (const auto& [listener, talker] : run.echoes) {
    ASSERT_GT(talker, 0);
    ASSERT_EQ(listener, talker) << "the listener ran on the talker's thread";
  }
  EXPECT_EQ(run.echo_count, 200) << "each sample once: not again through the bus\n" << run.summary;
  EXPECT_EQ(run.echoed.size(), 200u);
  EXPECT_EQ(run.chatter_heard, 200) << "a reader off the thread still hears every sample";
  EXPECT_THAT(run.summary, HasSubstr("[thread chain"));
}

TEST(Dataflow, WithoutASharedThreadTheListenerRunsOnAnother) {
  const PairRun run = run_pair(", own_thread: true");
  ASSERT_FALSE(run.echoes.empty()) << run.summary;
  for (const auto& [listener, talker] : run.echoes) ASSERT_NE(listener, talker);
  EXPECT_EQ(run.echo_count, 200);
  EXPECT_THAT(run.summary, HasSubstr("[own thread"));
}

TEST(Dataflow, TheWritersSectionNeitherAllocatesNorLocksToFeedTheThread) {
  hubot::testing::RealtimeGuard guard;
  const PairRun run = run_pair(", thread: chain");
  EXPECT_EQ(run.echo_count, 200);
  EXPECT_EQ(guard.allocations(), 0) << guard.report();
  EXPECT_EQ(guard.frees(), 0) << guard.report();
  EXPECT_EQ(guard.locks(), 0) << guard.report();
}

TEST(Dataflow, ThePublishingThreadLeavesTheCoresToALoopOnADataflowThread) {
  // A real-time talker on its own thread: its outputs reach the listener through the publishing
  // thread, which has the loop's priority.
  int own_loop = -1, own_publish = -1, chain_loop = -1, chain_publish = -1;
  run_pair(", own_thread: true", [&] {
    std::this_thread::sleep_for(100ms);
    own_loop = policy_of_thread("talker");
    own_publish = policy_of_thread("hubot publish");
  });
  EXPECT_NE(own_loop, -1);
  EXPECT_EQ(own_publish, own_loop) << "SCHED_FIFO is " << SCHED_FIFO;
  // On a dataflow thread the loop feeds the listener itself: what the publishing thread writes
  // is for the others, at normal priority.
  run_pair(", thread: chain", [&] {
    std::this_thread::sleep_for(100ms);
    chain_loop = policy_of_thread("chain");
    chain_publish = policy_of_thread("hubot publish");
  });
  EXPECT_EQ(chain_loop, own_loop);
  EXPECT_EQ(chain_publish, SCHED_OTHER);
}

TEST(Dataflow, AThreadNamedBesideOwnThreadFalseIsAGraphError) {
  const auto g = check_graph_text(
      "graph: g\ncomponents:\n"
      "  - {name: talker, type: test_talker, thread: chain, own_thread: false}\n",
      "g.yaml", {}, catalog());
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.problems[0].str(), HasSubstr("g.yaml:3:"));
  EXPECT_THAT(g.problems[0].str(), HasSubstr("'thread: chain' and 'own_thread: false'"));
  const auto bad = check_graph_text(
      "graph: g\ncomponents:\n  - {name: talker, type: test_talker, thread: 'a b'}\n", "g.yaml", {},
      catalog());
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.problems[0].str(), HasSubstr("thread 'a b'"));
}

// ---------------------------------------------------------------------------- the inbox alone

struct Probe : Source {
  Probe() : Source("probe") {}
  void process() override { pending.store(0); }
};

struct InboxOnALoop : ::testing::Test {
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support{
      find_type("hubot::msg::PoseStamped")->create_support()};
  std::shared_ptr<ThreadLoop> loop = std::make_shared<ThreadLoop>("inbox test");
  Strand strand{loop};
  Probe probe;
  static msg::PoseStamped pose(double x) {
    msg::PoseStamped p;
    p.value().position().x(x);
    return p;
  }
  /// Runs `body` on the loop's thread and waits for it.
  void on_the_loop(const std::function<void()>& body) {
    std::latch done(1);
    loop->start([&] {
      body();
      done.count_down();
    });
    done.wait();
  }
};

TEST_F(InboxOnALoop, KeepsTheLastDepthSamplesAndNeverWritesTheOneBeingDelivered) {
  strand.add(&probe);
  Inbox inbox(*support, detail::message_ops<msg::PoseStamped>, 2, loop.get(), strand, probe);
  on_the_loop([&] {
    for (int i = 1; i <= 3; ++i) {
      const auto p = pose(i);
      SampleInfo info;
      info.sequence = static_cast<std::uint64_t>(i);
      inbox.put(&p, info);
    }
    SampleInfo info;
    const auto* first = static_cast<const msg::PoseStamped*>(inbox.next(info));
    ASSERT_NE(first, nullptr);
    EXPECT_EQ(first->value().position().x(), 2.0) << "keep last 2: the first is gone";
    EXPECT_EQ(info.sequence, 2u);
    // While `first` is being delivered, many more arrive (its callback publishes, say): it
    // still reads 2.
    for (int i = 4; i <= 20; ++i) {
      const auto p = pose(i);
      inbox.put(&p, info);
    }
    EXPECT_EQ(first->value().position().x(), 2.0);
    const auto* next = static_cast<const msg::PoseStamped*>(inbox.next(info));
    ASSERT_NE(next, nullptr);
    EXPECT_EQ(next->value().position().x(), 19.0);
    next = static_cast<const msg::PoseStamped*>(inbox.next(info));
    ASSERT_NE(next, nullptr);
    EXPECT_EQ(next->value().position().x(), 20.0);
    EXPECT_EQ(inbox.next(info), nullptr);
  });
}

TEST_F(InboxOnALoop, ASampleFromAnotherThreadIsQueuedAndWakesTheLoop) {
  strand.add(&probe);
  Inbox inbox(*support, detail::message_ops<msg::PoseStamped>, 4, loop.get(), strand, probe);
  strand.enable({});
  std::atomic<bool> woken{false};
  std::latch started(1), done(1);
  loop->start([&] {
    strand.run();  // releases the strand's hold, as a loop's thread does
    started.count_down();
    std::vector<pollfd> fds(1);
    woken = loop->wait(steady_ns() + 5'000'000'000, fds) && (fds[0].revents & POLLIN);
    done.count_down();
  });
  started.wait();
  const auto t0 = steady_ns();
  const auto p = pose(7);
  inbox.put(&p, SampleInfo{});  // this thread is not the loop's
  done.wait();
  EXPECT_TRUE(woken.load());
  EXPECT_LT(steady_ns() - t0, 2'000'000'000) << "woken, not left to its 5 s timeout";
  loop->stop();
  SampleInfo info;
  const auto* got = static_cast<const msg::PoseStamped*>(inbox.next(info));
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->value().position().x(), 7.0);
  EXPECT_EQ(inbox.next(info), nullptr);
}

}  // namespace
