// A control loop's log (hubot/runtime/loop_log.hpp): its lines come out whole and in order, written
// off the loop by the publishing thread under the wall clock and at once under the simulated
// one, and the loop's real-time section neither allocates nor locks to log — which the
// component's own logger would (the guard sees it). And the timers' statistics are read by
// the summary while the loop runs (ThreadSanitizer runs this program).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <string>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/graph.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/wall_clock.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

// The talker logs at info; the test entry point would set warn (before main: this wins).
const bool kInfoLevel = ::setenv("HUBOT_LOG_LEVEL", "info", 1) == 0;

const Catalog& catalog() {
  static const Catalog c = Catalog::load();
  return c;
}

/// Runs the real-time talker (its tick a real-time section) with `params` on the wall clock
/// for `d`; what its process wrote to stderr, its summary, the loop log's lines dropped.
struct TalkerRun {
  std::string log, summary;
  std::uint64_t dropped = 0;
};
TalkerRun run_rt_talker(const std::string& params, std::chrono::milliseconds d,
                        hubot::testing::RealtimeGuard* guard = nullptr) {
  const auto g = check_graph_text(
      "graph: rt\ncomponents:\n  - {name: talker, type: test_rt_talker, params: " + params + "}\n",
      "rt.yaml", {}, catalog());
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.problems[0].str());
  ::testing::internal::CaptureStderr();
  TalkerRun run;
  {
    Process p(ProcessOptions{
        hubot::testing::isolated_domain(), ClockKind::kWall, "loop-log-test", {}, {}, {}, {}});
    for (const auto& c : g.components) p.add(c);
    p.start();
    if (guard == nullptr) {
      // The summary, read again and again while the loop's timer runs and counts.
      const auto end = std::chrono::steady_clock::now() + d;
      while (std::chrono::steady_clock::now() < end) {
        run.summary = p.summary();
        std::this_thread::sleep_for(1ms);
      }
    } else {
      p.run(d);
    }
    p.stop();
    run.summary = p.summary();
    run.dropped = hubot::testing::counter_value(p, "log lines dropped");
  }
  run.log = ::testing::internal::GetCapturedStderr();
  return run;
}

std::vector<int> logged_samples(const std::string& log) {
  std::vector<int> seen;
  const std::regex line(R"(\[talker\] \[info\] sample (\d+) of 200\n)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator();
       ++it)
    seen.push_back(std::stoi((*it)[1]));
  return seen;
}

TEST(LoopLog, TheLoopLogsWithoutAllocatingOrLockingAndEveryLineComesOutInOrder) {
  ASSERT_TRUE(kInfoLevel);
  hubot::testing::RealtimeGuard guard;
  const TalkerRun r = run_rt_talker("{rate: 1000, count: 200, log_every: 1}", 500ms, &guard);
  EXPECT_EQ(guard.allocations() + guard.frees() + guard.locks(), 0) << guard.report();
  const std::vector<int> seen = logged_samples(r.log);
  ASSERT_THAT(r.summary, HasSubstr("log lines dropped"));
  ASSERT_FALSE(seen.empty()) << r.log;
  for (std::size_t i = 1; i < seen.size(); ++i) ASSERT_LT(seen[i - 1], seen[i]) << r.log;
  // A stall of the publishing thread longer than the ring (64 lines) drops, counted.
  EXPECT_EQ(seen.size() + r.dropped, 200u) << r.summary;
}

TEST(LoopLog, TheGuardSeesALoopThatLogsThroughTheComponentsLogger) {
  hubot::testing::RealtimeGuard guard;
  const TalkerRun r =
      run_rt_talker("{rate: 1000, count: 20, log_every: 1, log_directly: true}", 200ms, &guard);
  EXPECT_THAT(r.log, HasSubstr("sample 20 of 20 (directly)"));
  // A line longer than spdlog's stack buffer: it grows onto the heap (and, where the guard
  // counts locks, its sink locks).
  EXPECT_GT(guard.allocations(), 0) << guard.report();
  if (hubot::testing::RealtimeGuard::counts_locks()) {
    EXPECT_GT(guard.locks(), 0) << guard.report();
  }
  EXPECT_THAT(guard.report(), HasSubstr("in the real-time section 'talker tick'"));
}

TEST(LoopLog, UnderTheSimulatedClockALineIsWrittenAtOnce) {
  ::testing::internal::CaptureStderr();
  {
    auto h = hubot::testing::Harness::from_graph(R"(
graph: rt
components:
  - {name: talker, type: test_rt_talker, params: {rate: 1000, count: 200, log_every: 50}}
)");
    h->advance(250ms);
  }
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(logged_samples(log), (std::vector<int>{50, 100, 150, 200})) << log;
}

TEST(Timers, TheSummaryReadsALoopsTimerStatisticsWhileItRuns) {
  const TalkerRun r = run_rt_talker("{rate: 1000}", 300ms);
  EXPECT_THAT(r.summary, HasSubstr("overruns"));
  EXPECT_THAT(r.summary, HasSubstr("busy max"));
}

}  // namespace
