// Durations in 1 µs bins up to a range, then one overflow bin: quantiles of a whole run
// without keeping its samples. Allocation-free and lock-free after construction; any thread
// may add while another reads (relaxed counts: a quantile read during a run is approximate).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

namespace hubot {

class Histogram {
 public:
  explicit Histogram(std::chrono::microseconds range = std::chrono::milliseconds(20))
      : size_(static_cast<std::size_t>(std::max<std::int64_t>(1, range.count())) + 1),
        bins_(std::make_unique<std::atomic<std::uint32_t>[]>(size_)) {}

  void add(std::chrono::nanoseconds d) {
    const std::int64_t ns = std::max<std::int64_t>(0, d.count());
    const auto bin = std::min(static_cast<std::size_t>(ns / 1000), size_ - 1);
    bins_[bin].fetch_add(1, std::memory_order_relaxed);
    count_.fetch_add(1, std::memory_order_relaxed);
    std::int64_t seen = max_ns_.load(std::memory_order_relaxed);
    while (ns > seen && !max_ns_.compare_exchange_weak(seen, ns, std::memory_order_relaxed)) {
    }
  }
  void add_seconds(double s) {
    add(std::chrono::nanoseconds(static_cast<std::int64_t>(std::clamp(s, 0.0, 1e6) * 1e9)));
  }

  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  double max_us() const {
    return static_cast<double>(max_ns_.load(std::memory_order_relaxed)) / 1e3;
  }
  /// Upper edge of the bin holding quantile q [µs], or the maximum if that is lower: a bound,
  /// never an underestimate, and never above the maximum (durations of 0 under the simulated
  /// clock: 0, not 1). 0 without samples; the range if the quantile lies in the overflow bin.
  double quantile_us(double q) const {
    const std::uint64_t n = count();
    if (n == 0) return 0;
    const auto target =
        static_cast<std::uint64_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(n - 1)) + 1;
    std::uint64_t seen = 0;
    double edge = static_cast<double>(size_);
    for (std::size_t i = 0; i < size_; ++i) {
      seen += bins_[i].load(std::memory_order_relaxed);
      if (seen >= target) {
        edge = static_cast<double>(i + 1);
        break;
      }
    }
    return std::min(edge, max_us());
  }

 private:
  std::size_t size_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> bins_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace hubot
