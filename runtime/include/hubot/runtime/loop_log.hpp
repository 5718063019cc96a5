// Logging from a control loop: a line is formatted into a slot of a preallocated lock-free ring
// (fmt::format_to_n: no allocation, no lock) and written to the component's logger by the
// runtime's publishing thread, stamped with the time it was logged. The loop's cycle, a
// real-time section, may then say what it did (a mode change, a refused request) without
// breaking the contract. Under the simulated clock the line is written at once, in order.
// Included by the components that log from their loop; the others use Context::log().
#pragma once

#include <fmt/format.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string_view>

#include "hubot/runtime/component.hpp"

namespace hubot {

class LoopLog final : public detail::Deferred {
 public:
  enum class Level : std::uint8_t { kInfo, kWarn, kError };
  /// A longer line is cut there (and says so).
  static constexpr std::size_t kLineBytes = 240;
  /// Lines the ring holds between two rounds of the publishing thread; more are dropped and
  /// counted ("log lines dropped").
  static constexpr std::size_t kLines = 64;

  /// Made by Context::loop_log().
  LoopLog(spdlog::logger& logger, Counter dropped, detail::DeferredWake* wake);

  template <class... A>
  void info(fmt::format_string<A...> format, A&&... args) noexcept {
    put(Level::kInfo, format, std::forward<A>(args)...);
  }
  template <class... A>
  void warn(fmt::format_string<A...> format, A&&... args) noexcept {
    put(Level::kWarn, format, std::forward<A>(args)...);
  }
  template <class... A>
  void error(fmt::format_string<A...> format, A&&... args) noexcept {
    put(Level::kError, format, std::forward<A>(args)...);
  }

  /// The publishing thread (or, with no wake, the caller): writes the lines, oldest first.
  void drain() override;

 private:
  struct Line {
    Level level = Level::kInfo;
    bool cut = false;
    std::uint16_t size = 0;
    std::chrono::system_clock::time_point time;
    std::array<char, kLineBytes> text{};
  };

  template <class... A>
  void put(Level level, fmt::format_string<A...> format, A&&... args) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t - head_.load(std::memory_order_acquire) == kLines) {
      dropped_.add();
      return;
    }
    Line& line = (*lines_)[t % kLines];
    line.level = level;
    line.time = std::chrono::system_clock::now();
    try {
      const auto r =
          fmt::format_to_n(line.text.data(), line.text.size(), format, std::forward<A>(args)...);
      line.size = static_cast<std::uint16_t>(std::min<std::size_t>(r.size, kLineBytes));
      line.cut = r.size > kLineBytes;
    } catch (...) {  // a format error: says so rather than nothing
      constexpr std::string_view bad = "(a log line that could not be formatted)";
      std::copy(bad.begin(), bad.end(), line.text.begin());
      line.size = static_cast<std::uint16_t>(bad.size());
      line.cut = false;
    }
    tail_.store(t + 1, std::memory_order_release);
    if (wake_ != nullptr)
      wake_->wake();
    else
      drain();
  }

  spdlog::logger& logger_;
  Counter dropped_;
  detail::DeferredWake* wake_;  // null: written at once (simulated clock)
  std::unique_ptr<std::array<Line, kLines>> lines_;
  std::atomic<std::size_t> head_{0}, tail_{0};
};

}  // namespace hubot
