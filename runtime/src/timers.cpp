#include "timers.hpp"

#include <algorithm>

namespace hubot {

NextTick next_tick(std::int64_t due, std::int64_t period, std::int64_t now) {
  if (now < due + period) return {due + period, 0};
  const auto skipped = static_cast<std::uint64_t>((now - due) / period);
  return {due + static_cast<std::int64_t>(skipped + 1) * period, skipped};
}

TimerSource::TimerSource(std::string n, std::int64_t p, std::function<void()> cb,
                         bool measure_lateness)
    : Source(std::move(n)),
      period(p),
      callback(std::move(cb)),
      measure_lateness_(measure_lateness) {}

std::int64_t TimerSource::serve(std::int64_t due, std::int64_t now) {
  scheduled.store(due, std::memory_order_release);
  const NextTick next = next_tick(due, period, now);
  if (next.skipped) missed.fetch_add(next.skipped, std::memory_order_relaxed);
  return next.due;
}

void TimerSource::process() {
  const std::uint32_t n = pending.exchange(0, std::memory_order_acq_rel);
  if (n == 0) return;
  if (n > 1) missed.fetch_add(n - 1, std::memory_order_relaxed);
  if (measure_lateness_)
    lateness.add(std::chrono::nanoseconds(steady_ns() - scheduled.load(std::memory_order_acquire)));
  const std::int64_t t0 = steady_ns();
  run_callback(callback);
  const std::int64_t busy = steady_ns() - t0;
  if (busy > busy_max_ns.load(std::memory_order_relaxed))
    busy_max_ns.store(busy, std::memory_order_relaxed);
  if (busy > period) overruns.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace hubot
