// Counting allocations on a component's thread, for the real-time contract's tests: link
// hubot::testing_allocations, which replaces the test program's operator new, and count while
// the component does its 1 kHz work. Own threads carry their component's name.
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

}  // namespace hubot::testing
