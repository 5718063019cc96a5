// Hands the newest value of a small, trivially copyable type from one thread to another,
// wait-free on both sides, without allocating: a device's servo thread and a control loop.
// The writer fills its own slot and swaps it with the middle one; the reader swaps the middle
// one with its own when it is newer. No slot is ever read and written at once.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace hubot {

template <class T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "a TripleBuffer holds plain values");

 public:
  explicit TripleBuffer(const T& initial = T{}) { slots_.fill(initial); }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer: offers `value`; the reader's next read() returns it (or a newer one).
  void write(const T& value) noexcept {
    slots_[back_] = value;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndex;
  }

  /// Reader: the newest value written, or the last one read if none is newer. `fresh` (if
  /// given) says whether it is newer than the last read.
  const T& read(bool* fresh = nullptr) noexcept {
    const bool newer = (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
    if (newer) {
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = old & kIndex;
    }
    if (fresh) *fresh = newer;
    return slots_[front_];
  }

 private:
  static constexpr std::uint8_t kFresh = 4, kIndex = 3;
  std::array<T, 3> slots_;
  std::uint8_t back_ = 0;                // the writer's
  std::atomic<std::uint8_t> middle_{1};  // index, and kFresh when the writer left a new value
  std::uint8_t front_ = 2;               // the reader's
};

}  // namespace hubot
