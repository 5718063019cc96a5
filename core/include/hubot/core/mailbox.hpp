// Hands the newest value from one thread to another without a lock, and without allocating or
// freeing on the taking side: slow work (a path re-anchored, a model loaded) handed to a
// control loop.
#pragma once

#include <array>
#include <atomic>
#include <memory>

namespace hubot {

/// One producer (the slow side) puts values; one consumer (the control loop) takes the newest.
/// The consumer gives back each value it has replaced with retire(), and the producer frees it
/// on its next put() (or the mailbox when it goes), so memory is never freed on the loop.
template <class T>
class Mailbox {
 public:
  Mailbox() = default;
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;
  ~Mailbox() {
    delete fresh_.load();
    for (auto& r : retired_) delete r.load();
  }

  /// Producer: offers `value`; one offered before and not yet taken is dropped (freed here).
  void put(std::unique_ptr<T> value) {
    free_retired();
    delete fresh_.exchange(value.release(), std::memory_order_acq_rel);
  }

  /// Consumer: the newest value offered since the last take, or null. Lock-free, no allocation.
  std::unique_ptr<T> take() {
    return std::unique_ptr<T>(fresh_.exchange(nullptr, std::memory_order_acq_rel));
  }

  /// Consumer: a value it no longer needs, to be freed by the producer. Lock-free. (Only with
  /// more retired values outstanding than the producer has had puts to free them is one freed
  /// here.)
  void retire(std::unique_ptr<T> old) {
    T* p = old.release();
    for (auto& slot : retired_) {
      T* expected = nullptr;
      if (slot.compare_exchange_strong(expected, p, std::memory_order_acq_rel)) return;
    }
    delete p;
  }

  /// Producer: frees what the consumer gave back.
  void free_retired() {
    for (auto& slot : retired_) delete slot.exchange(nullptr, std::memory_order_acq_rel);
  }

 private:
  std::atomic<T*> fresh_{nullptr};
  std::array<std::atomic<T*>, 4> retired_{};
};

}  // namespace hubot
