// Helpers for component tests on the wall clock (Harness::on_wall_clock): a reader in another
// participant, as another process of the rig would read a component's outputs; a loop that
// feeds inputs once a millisecond; a component's counter by name.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "hubot/idl/types.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot::testing {

/// Reads `topic` in a participant of its own on `domain`, counting the samples and keeping the
/// last (read it after the writer has stopped).
template <class T>
class RemoteReader {
 public:
  RemoteReader(int domain, Topic<T> topic, const QosProfile& qos)
      : session_(domain, "remote reader") {
    reader_ =
        session_.create_reader(std::string(topic.name), std::string(type_name_of<T>), qos, [this] {
          if (DdsReader* r = ready_.load())
            while (r->take(&sample_, info_)) count_.fetch_add(1);
        });
    ready_ = reader_.get();
  }
  ~RemoteReader() {
    ready_ = nullptr;
    reader_.reset();
  }
  RemoteReader(const RemoteReader&) = delete;
  RemoteReader& operator=(const RemoteReader&) = delete;
  int count() const { return count_.load(); }
  const T& last() const { return sample_; }

 private:
  DdsSession session_;
  std::atomic<DdsReader*> ready_{nullptr};
  std::unique_ptr<DdsReader> reader_;
  T sample_;
  SampleInfo info_;
  std::atomic<int> count_{0};
};

/// Calls `tick` once a millisecond (on a fixed schedule) for `duration`.
inline void every_millisecond(std::chrono::milliseconds duration,
                              const std::function<void()>& tick) {
  const auto end = std::chrono::steady_clock::now() + duration;
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    tick();
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
}

/// The value of the counter `name` of any component of `process` (0 if there is none).
inline std::uint64_t counter_value(const Process& process, const std::string& name) {
  for (const auto& c : process.counters())
    if (c.name == name) return c.value;
  return 0;
}

}  // namespace hubot::testing
