// The one-writer rule of a single-writer topic (commands to the robot) in one process.
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "hubot/runtime/dds.hpp"

namespace hubot {

class ComponentHost;

/// A single-writer topic's rule in this process (commands to the robot): its readers obey one
/// writer, the one whose identity the graph names (or, when the graph names none, the one
/// writer there is), and refuse every other. Two writers with the graph's identity are a
/// contest: both refused. Every change of the topic's writers goes to the components that
/// asked (Context::on_writer_alarm).
class WriterGuard {
 public:
  WriterGuard(std::string topic, std::string expected, DdsSession& session)
      : topic_(std::move(topic)), expected_(std::move(expected)), session_(session) {}

  /// Reader's fast path: one relaxed load, no lock.
  bool accepts(std::uint64_t writer) const {
    return writer != 0 && owner_.load(std::memory_order_acquire) == writer;
  }

  /// Recomputes the owner from the writers alive now; true if the alarm state changed.
  bool refresh() {
    const auto writers = session_.writers_of(topic_);
    std::uint64_t owner = 0;
    if (!expected_.empty()) {
      int candidates = 0;
      for (const auto& w : writers)
        if (w.identity == expected_) {
          ++candidates;
          owner = w.id;
        }
      if (candidates != 1) owner = 0;  // none yet, or a contest
    } else {
      const std::uint64_t current = owner_.load();
      const bool alive = std::any_of(writers.begin(), writers.end(),
                                     [&](const auto& w) { return w.id == current; });
      owner = alive ? current : (writers.size() == 1 ? writers.front().id : 0);
    }
    WriterAlarm a;
    a.topic = topic_;
    for (const auto& w : writers) {
      if (w.id == owner)
        a.owner = w.identity;
      else
        a.others.push_back(w.identity);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    owner_.store(owner, std::memory_order_release);
    const bool changed = a.others != state_.others || a.owner != state_.owner;
    state_ = std::move(a);
    return changed;
  }

  WriterAlarm state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }

  /// A sample refused: the first from each writer is logged.
  void refused(std::uint64_t writer, spdlog::logger& log) {
    // The refusal path of a flood: the writers already logged are found without a lock.
    for (const auto& w : recent_)
      if (w.load(std::memory_order_relaxed) == writer + 1) return;  // +1: 0 is an empty slot
    std::string who = "an unidentified writer (not yet discovered)";
    for (const auto& w : session_.writers_of(topic_))
      if (w.id == writer) who = "'" + w.identity + "'";
    std::lock_guard<std::mutex> lock(mutex_);
    recent_[next_recent_++ % recent_.size()].store(writer + 1, std::memory_order_relaxed);
    if (!logged_.insert(writer).second) return;
    log.warn("{}: refused a sample from {}: {}", topic_, who,
             state_.owner.empty() ? std::string("no writer is obeyed (") +
                                        (expected_.empty() ? "more than one writer"
                                                           : "the graph's writer '" + expected_ +
                                                                 "' is not there alone") +
                                        ")"
                                  : "only '" + state_.owner + "' is obeyed");
  }

  std::vector<ComponentHost*> watchers;  // under the process's guard mutex

 private:
  std::string topic_;
  std::string expected_;
  DdsSession& session_;
  std::atomic<std::uint64_t> owner_{0};
  mutable std::mutex mutex_;
  WriterAlarm state_;
  std::set<std::uint64_t> logged_;
  std::array<std::atomic<std::uint64_t>, 8>
      recent_{};  // the last writers logged, read without the lock
  std::size_t next_recent_ = 0;
};

}  // namespace hubot
