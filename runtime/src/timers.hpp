// Timers, with no DDS in them: the queue that orders them, the fixed schedule t0 + k·period
// with late ticks counted as missed rather than bunched, and the timer as a strand's source.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <queue>
#include <string>
#include <vector>

#include "hubot/core/histogram.hpp"
#include "strand.hpp"

namespace hubot {

/// Entries ordered by due time, ties by the order they were pushed (deterministic).
template <class Timer>
class TimerQueue {
 public:
  struct Entry {
    std::int64_t due;
    std::uint64_t seq;
    Timer* timer;
    std::function<void()> action;  // a one-shot action (fault injection) when timer is null
    bool operator>(const Entry& o) const { return due != o.due ? due > o.due : seq > o.seq; }
  };
  void push(std::int64_t due, Timer* t, std::function<void()> action = nullptr) {
    heap_.push(Entry{due, next_seq_++, t, std::move(action)});
  }
  bool empty() const { return heap_.empty(); }
  std::int64_t next_due() const { return heap_.top().due; }
  Entry pop() {
    Entry e = heap_.top();
    heap_.pop();
    return e;
  }

 private:
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
  std::uint64_t next_seq_ = 0;
};

/// The first tick after `due` on the schedule due + k·period that is still ahead of `now`,
/// and how many ticks of the schedule were already past (skipped, not bunched).
struct NextTick {
  std::int64_t due;
  std::uint64_t skipped;
};
NextTick next_tick(std::int64_t due, std::int64_t period, std::int64_t now);

/// A periodic callback of a component, and the bookkeeping of its ticks.
class TimerSource : public Source {
 public:
  /// `measure_lateness`: the wall clock (under the simulated clock a tick is never late).
  TimerSource(std::string name, std::int64_t period, std::function<void()> callback,
              bool measure_lateness);

  /// The thread that keeps the schedule: the tick due at `due` is served at `now`; returns
  /// when the next is due, counting the ticks already past as missed.
  std::int64_t serve(std::int64_t due, std::int64_t now);

  /// On the strand: runs the callback once for the ticks pending; ticks that came while the
  /// previous one was still pending or running are coalesced, and counted as missed.
  void process() override;

  const std::int64_t period;
  std::function<void()> callback;
  Strand* strand = nullptr;
  std::atomic<std::int64_t> scheduled{0};  // steady ns of the tick being served (wall)
  std::atomic<std::uint64_t> missed{0};    // the timer thread and the strand both count
  // Written by the strand, read by summary() while it runs.
  std::atomic<std::uint64_t> overruns{0};    // callbacks longer than the period
  std::atomic<std::int64_t> busy_max_ns{0};  // longest callback
  Histogram lateness{std::chrono::milliseconds(5)};

 private:
  bool measure_lateness_;
};

}  // namespace hubot
