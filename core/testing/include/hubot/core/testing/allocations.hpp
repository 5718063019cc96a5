// Counting allocations for the real-time contract's tests: link hubot::testing_allocations,
// which replaces the test program's operator new and delete (and, outside ThreadSanitizer, the
// pthread locks), and count either on a thread by name (AllocationCounter) or inside the code's
// real-time sections, whatever the thread (RealtimeGuard).
#pragma once

#include <string>

namespace hubot::testing {

/// Counts `operator new` (every form) on the threads named `thread` (15 characters at most,
/// as Linux keeps them) between start() and stop(). One counter at a time in a program.
class AllocationCounter {
 public:
  explicit AllocationCounter(std::string thread);
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  void start();
  /// The allocations counted since start().
  long stop();
  /// Allocations counted on any thread while counting (so a test can tell that counting works).
  long anywhere() const;
};

/// Drake's LimitMalloc for the real-time sections (hubot/core/realtime.hpp): while a guard lives,
/// every operator new, every delete of memory and every pthread lock taken inside a
/// RealtimeSection, on any thread, is counted, and the first one is described (the section,
/// the thread, what it was, and where: a backtrace). Deterministic: an event that allocates
/// is caught the first time it runs. One guard at a time in a program.
class RealtimeGuard {
 public:
  RealtimeGuard();
  ~RealtimeGuard();
  RealtimeGuard(const RealtimeGuard&) = delete;
  RealtimeGuard& operator=(const RealtimeGuard&) = delete;
  long allocations() const;
  long frees() const;
  /// Locks taken; always 0 under ThreadSanitizer, which owns the pthread locks itself.
  long locks() const;
  /// Whether this build counts locks (not under ThreadSanitizer).
  static bool counts_locks();
  /// The first thing counted, with its backtrace; empty if nothing was.
  std::string report() const;
};

}  // namespace hubot::testing
