// The executor's core alone, no DDS: the strand (held until enabled, order, no lost wake-up,
// never two callbacks at once, coalescing, stop while busy, own thread) and the timers (queue
// order, the fixed schedule, missed-tick counting from both threads that count).
#include <gtest/gtest.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <latch>
#include <optional>
#include <thread>
#include <vector>

#include "../src/clock_skew.hpp"
#include "../src/strand.hpp"
#include "../src/timers.hpp"

using namespace hubot;
using namespace std::chrono_literals;

namespace {

/// A source that counts its runs and the notifications each run took.
struct CountingSource : Source {
  explicit CountingSource(std::string n = "counting") : Source(std::move(n)) {}
  void process() override {
    const std::uint32_t n = pending.exchange(0, std::memory_order_acq_rel);
    if (n == 0) return;
    if (inside.exchange(true)) overlapped = true;
    taken += n;
    ++runs;
    if (on_run) on_run();
    inside = false;
  }
  std::atomic<bool> inside{false};
  std::atomic<bool> overlapped{false};
  std::atomic<std::uint64_t> taken{0};
  std::atomic<std::uint64_t> runs{0};
  std::function<void()> on_run;
};

void run_own_thread(Strand& strand) {
  std::vector<pollfd> fds(1);
  strand.run();
  while (!strand.stopping()) {
    if (!strand.has_requests() && !strand.wait(0, fds, {})) break;
    if (strand.has_requests()) strand.run();
  }
}

}  // namespace

TEST(Strand, NothingRunsBeforeItIsEnabled) {
  Strand strand(false);
  CountingSource s;
  strand.add(&s);
  strand.notify(&s);
  strand.notify(&s);
  EXPECT_EQ(s.runs, 0u);
  strand.enable({});
  EXPECT_EQ(s.runs, 1u);
  EXPECT_EQ(s.taken, 2u);  // both notifications, in one run
}

TEST(Strand, RunsPendingSourcesInTheOrderTheyWereAdded) {
  Strand strand(false);
  std::vector<int> order;
  CountingSource a("a"), b("b"), c("c");
  a.on_run = [&] { order.push_back(0); };
  b.on_run = [&] { order.push_back(1); };
  c.on_run = [&] { order.push_back(2); };
  strand.add(&a);
  strand.add(&b);
  strand.add(&c);
  strand.notify(&c);
  strand.notify(&a);
  strand.notify(&b);
  strand.enable({});
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

TEST(Strand, DeliversAtOnceOnTheNotifyingThreadWhenIdle) {
  Strand strand(false);
  CountingSource s;
  std::thread::id ran_on;
  s.on_run = [&] { ran_on = std::this_thread::get_id(); };
  strand.add(&s);
  strand.enable({});
  strand.notify(&s);
  EXPECT_EQ(s.runs, 1u);
  EXPECT_EQ(ran_on, std::this_thread::get_id());
}

TEST(Strand, NoNotificationIsLostAndNoTwoCallbacksOverlap) {
  Strand strand(false);
  CountingSource a("a"), b("b");
  strand.add(&a);
  strand.add(&b);
  strand.enable({});
  constexpr int kThreads = 4, kEach = 20000;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i) strand.notify((t + i) % 2 ? &a : &b);
    });
  for (auto& t : threads) t.join();
  // Every notification was taken by a run, none is left pending, and no run overlapped another.
  EXPECT_EQ(a.taken + b.taken, std::uint64_t{kThreads} * kEach);
  EXPECT_EQ(a.pending, 0u);
  EXPECT_EQ(b.pending, 0u);
  EXPECT_FALSE(a.overlapped || b.overlapped);
  EXPECT_FALSE(strand.has_requests());
}

TEST(Strand, NotificationsWhileBusyAreLeftToTheRunningThreadAndCoalesced) {
  Strand strand(false);
  std::latch entered(1), release(1);
  CountingSource blocker("blocker");
  blocker.on_run = [&] {
    entered.count_down();
    release.wait();
  };
  TimerSource timer(
      "timer tick", 1'000'000, [] {}, false);
  strand.add(&blocker);
  strand.add(&timer);
  strand.enable({});
  std::thread runner([&] { strand.notify(&blocker); });
  entered.wait();
  // The strand is busy on `runner`: these return at once and leave the work to it.
  for (int i = 0; i < 3; ++i) strand.notify(&timer);
  EXPECT_EQ(timer.callbacks, 0u);
  release.count_down();
  runner.join();
  EXPECT_EQ(timer.callbacks, 1u);  // three ticks, one callback
  EXPECT_EQ(timer.missed, 2u);     // and two counted as missed
}

TEST(Strand, DisableWaitsForTheRunningCallbackAndNothingRunsAfter) {
  Strand strand(false);
  std::latch entered(1);
  std::atomic<bool> finished{false};
  CountingSource s;
  s.on_run = [&] {
    entered.count_down();
    std::this_thread::sleep_for(50ms);
    finished = true;
  };
  strand.add(&s);
  strand.enable({});
  std::thread runner([&] { strand.notify(&s); });
  entered.wait();
  strand.disable();
  EXPECT_TRUE(finished);  // disable() returned only after the callback ended
  runner.join();
  strand.notify(&s);
  EXPECT_EQ(s.runs, 1u);
}

TEST(Strand, OwnThreadRunsEveryCallbackThereAndStops) {
  Strand strand(true);
  CountingSource s;
  std::atomic<std::thread::id> ran_on{};
  s.on_run = [&] { ran_on = std::this_thread::get_id(); };
  strand.add(&s);
  std::thread::id own;
  strand.enable([&] { run_own_thread(strand); });
  for (int i = 0; i < 1000; ++i) strand.notify(&s);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (s.taken < 1000 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(1ms);
  EXPECT_EQ(s.taken, 1000u);
  EXPECT_NE(ran_on.load(), std::this_thread::get_id());
  own = ran_on.load();
  strand.disable();  // joins the thread
  EXPECT_NE(own, std::thread::id{});
  strand.notify(&s);
  std::this_thread::sleep_for(10ms);
  EXPECT_EQ(s.taken, 1000u);
}

TEST(Strand, OwnThreadWaitEndsAtItsDeadline) {
  Strand strand(true);
  std::vector<pollfd> fds(1);
  const std::int64_t t0 = steady_ns();
  EXPECT_TRUE(strand.wait(t0 + 20'000'000, fds, {}));
  EXPECT_GE(steady_ns() - t0, 19'000'000);
}

TEST(TimerQueue, OrdersByDueTimeThenByPushOrder) {
  TimerQueue<int> q;
  int a = 0, b = 1, c = 2, d = 3;
  q.push(30, &a);
  q.push(10, &b);
  q.push(30, &c);
  q.push(10, &d);
  std::vector<int> order;
  while (!q.empty()) order.push_back(*q.pop().timer);
  EXPECT_EQ(order, (std::vector<int>{1, 3, 0, 2}));
}

TEST(TimerQueue, CarriesOneShotActions) {
  TimerQueue<int> q;
  int ran = 0;
  q.push(5, nullptr, [&] { ++ran; });
  auto e = q.pop();
  ASSERT_EQ(e.timer, nullptr);
  e.action();
  EXPECT_EQ(ran, 1);
}

TEST(Timer, KeepsTheFixedScheduleAndCountsLateTicksAsMissed) {
  // On time: the next tick one period on.
  EXPECT_EQ(next_tick(1000, 100, 1000).due, 1100);
  EXPECT_EQ(next_tick(1000, 100, 1099).skipped, 0u);
  // 250 late: ticks 1100 and 1200 are past; the next is 1300, still on the schedule.
  const NextTick late = next_tick(1000, 100, 1250);
  EXPECT_EQ(late.due, 1300);
  EXPECT_EQ(late.skipped, 2u);
  // Exactly on a later tick: that tick is past too.
  EXPECT_EQ(next_tick(1000, 100, 1300).due, 1400);
  EXPECT_EQ(next_tick(1000, 100, 1300).skipped, 3u);

  TimerSource t(
      "timer t", 100, [] {}, true);
  EXPECT_EQ(t.serve(1000, 1250), 1300);
  EXPECT_EQ(t.missed, 2u);
  EXPECT_EQ(t.scheduled, 1000);
}

TEST(Timer, CountsOverrunsAndTheLongestCallback) {
  Strand strand(false);
  TimerSource t(
      "timer slow", 1'000'000, [] { std::this_thread::sleep_for(3ms); }, true);
  strand.add(&t);
  strand.enable({});
  t.serve(steady_ns(), steady_ns());
  strand.notify(&t);
  EXPECT_EQ(t.callbacks, 1u);
  EXPECT_EQ(t.overruns, 1u);
  EXPECT_GE(t.busy_max_ns, 3'000'000);
  EXPECT_EQ(t.lateness.count(), 1u);
}

// The timer thread counts ticks it skips while the strand counts ticks it coalesces, at the
// same time (a data race when the count was a plain integer; ThreadSanitizer runs this).
TEST(Timer, MissedTicksAreCountedFromTheTimerThreadAndTheStrandAtOnce) {
  Strand strand(false);
  TimerSource t(
      "timer both", 10, [] {}, true);
  strand.add(&t);
  strand.enable({});
  constexpr int kRounds = 20000;
  std::uint64_t skipped_by_schedule = 0;
  std::thread timer_thread([&] {
    for (int i = 0; i < kRounds; ++i) {
      t.serve(0, 25);  // two ticks past each time
      skipped_by_schedule += 2;
      strand.notify(&t);
    }
  });
  std::thread other([&] {
    for (int i = 0; i < kRounds; ++i) strand.notify(&t);
  });
  timer_thread.join();
  other.join();
  // Every notification was either a callback or a coalesced (missed) tick.
  EXPECT_EQ(t.callbacks + (t.missed - skipped_by_schedule), std::uint64_t{2 * kRounds});
}

TEST(Source, RunsItsCallbackThroughItsRunner) {
  struct Runner : CallbackRunner {
    void run(Source& s, CallbackRef f) override {
      ++calls;
      f();
      s.callbacks.fetch_add(1);
    }
    int calls = 0;
  } runner;
  CountingSource s;
  s.runner = &runner;
  int ran = 0;
  s.run_callback([&] { ++ran; });
  EXPECT_EQ(runner.calls, 1);
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(s.callbacks, 1u);
}

// The clock check's decision (clock_skew.hpp): a writer whose samples arrive before their stamp
// is ahead; one whose every sample is late by more than the slow-start bound is behind; a
// writer whose samples are late by a fair latency with one fast one is neither; and each writer
// is decided once, after its first kSamples.
TEST(ClockSkewProbe, NamesAWriterAheadOrBehindOnceAndNotOneWithOrdinaryLatency) {
  using hubot::detail::ClockSkewProbe;
  constexpr std::int64_t ms = 1'000'000;
  ClockSkewProbe probe;
  std::optional<std::int64_t> ahead, behind, fair;
  for (int i = 0; i < ClockSkewProbe::kSamples; ++i) {
    const auto a = probe.add(1, -2000 * ms + i * ms);
    const auto b = probe.add(2, 500 * ms + i * ms);
    const auto f = probe.add(3, i == 7 ? 1 * ms : 150 * ms);
    if (i < ClockSkewProbe::kSamples - 1) {
      EXPECT_FALSE(a || b || f) << "decided after " << i + 1 << " samples";
    } else {
      ahead = a, behind = b, fair = f;
    }
  }
  ASSERT_TRUE(ahead);
  EXPECT_EQ(*ahead, -2000 * ms);
  ASSERT_TRUE(behind);
  EXPECT_EQ(*behind, 500 * ms);
  EXPECT_FALSE(fair);
  EXPECT_FALSE(probe.add(1, -5000 * ms)) << "a writer is decided once";
  ClockSkewProbe near;
  std::optional<std::int64_t> last;
  for (int i = 0; i < ClockSkewProbe::kSamples; ++i) last = near.add(9, -19 * ms);
  EXPECT_FALSE(last) << "inside 20 ms is within what synchronised clocks give";
}
