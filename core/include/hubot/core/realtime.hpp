// The real-time sections of the code: a control loop's cycle marks itself with a
// RealtimeSection, and nothing inside one may allocate, free or lock (docs/architecture.md,
// "The real-time contract"). The mark costs a thread-local increment; what it is for is the
// tests, whose replaced operator new and pthread locks (hubot::testing::RealtimeGuard) count
// what happens inside a section whatever the thread and whatever the timing — a rare event
// (a mode change, a new path, an alarm) is caught the first time it runs, not only if a
// wall-clock window happens to see it.
#pragma once

namespace hubot {

/// Marks the running thread as inside a real-time section until it goes. Sections nest; the
/// outermost names the loop ("arbiter cycle"), for the guard's report.
class RealtimeSection {
 public:
  explicit RealtimeSection(const char* name) noexcept;
  ~RealtimeSection();
  RealtimeSection(const RealtimeSection&) = delete;
  RealtimeSection& operator=(const RealtimeSection&) = delete;
};

/// The outermost real-time section the running thread is in, or nullptr outside every one.
const char* current_realtime_section() noexcept;

}  // namespace hubot
