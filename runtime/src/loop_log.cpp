#include "hubot/runtime/loop_log.hpp"

#include <spdlog/spdlog.h>

#include "host.hpp"

namespace hubot {

LoopLog::LoopLog(spdlog::logger& logger, Counter dropped, detail::DeferredWake* wake)
    : logger_(logger),
      dropped_(std::move(dropped)),
      wake_(wake),
      lines_(std::make_unique<std::array<Line, kLines>>()) {}

void LoopLog::drain() {
  std::size_t h = head_.load(std::memory_order_relaxed);
  const std::size_t t = tail_.load(std::memory_order_acquire);
  for (; h != t; ++h) {
    const Line& line = (*lines_)[h % kLines];
    const auto level = line.level == Level::kError  ? spdlog::level::err
                       : line.level == Level::kWarn ? spdlog::level::warn
                                                    : spdlog::level::info;
    std::array<char, kLineBytes + 16> text;
    std::copy_n(line.text.begin(), line.size, text.begin());
    std::size_t n = line.size;
    if (line.cut) {
      constexpr std::string_view cut = " [cut]";
      n += cut.copy(text.data() + n, cut.size());
    }
    logger_.log(line.time, spdlog::source_loc{}, level, spdlog::string_view_t(text.data(), n));
    head_.store(h + 1, std::memory_order_release);
  }
}

LoopLog& Context::loop_log() {
  auto& host = host_;
  if (!host.loop_log) {
    const bool deferred = !simulated_clock();
    host.loop_log = std::make_shared<LoopLog>(log(), counter("log lines dropped"),
                                              deferred ? &deferred_wake() : nullptr);
    if (deferred) add_deferred(host.loop_log);
  }
  return *host.loop_log;
}

}  // namespace hubot
