// A DDS reader's samples handed to a tool's main thread: the reader's callback notifies, the
// main thread waits, then takes.
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace hubot::cli {

struct Inbox {
  using Clock = std::chrono::steady_clock;
  std::mutex mutex;
  std::condition_variable cv;
  bool ready = false;
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ready = true;
    }
    cv.notify_all();
  }
  /// Waits until data may be there or `until` (100 ms at most, to look at signals); false on
  /// timeout.
  bool wait(Clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex);
    const bool ok =
        cv.wait_until(lock, std::min(until, Clock::now() + std::chrono::milliseconds(100)),
                      [&] { return ready; });
    ready = false;
    return ok;
  }
};

}  // namespace hubot::cli
