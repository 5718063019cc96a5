// The executor's core, with no DDS in it: a source of callbacks and the strand that runs the
// callbacks of one component, never two at once. A delivery runs at once on the delivering
// thread when the strand is free (no hand-off latency), or is left to the thread already
// running the strand. A component with a thread (its own, or a dataflow thread it shares with
// others: ThreadLoop) has every callback run there instead.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

struct pollfd;

namespace hubot {

/// The monotonic clock in nanoseconds.
inline std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// A call of a callable that does not own it and never allocates.
class CallbackRef {
 public:
  template <class F>
  CallbackRef(F& f) noexcept
      : object_(&f), call_([](void* o) { (*static_cast<F*>(o))(); }) {}  // NOLINT
  void operator()() const { call_(object_); }

 private:
  void* object_;
  void (*call_)(void*);
};

class Source;

/// Runs a source's callback under the host's failure policy (counts, logs, stops the launch).
class CallbackRunner {
 public:
  virtual ~CallbackRunner() = default;
  virtual void run(Source& source, CallbackRef callback) = 0;
};

/// Something that makes a component's callback run: a subscription, a timer, a trigger.
class Source {
 public:
  explicit Source(std::string n) : name(std::move(n)) {}
  virtual ~Source() = default;
  /// On the strand: takes what is pending and runs the callback(s).
  virtual void process() = 0;

  /// Runs `f` as this source's callback through its runner (directly when it has none).
  template <class F>
  void run_callback(F&& f) {
    if (runner) {
      runner->run(*this, CallbackRef(f));
    } else {
      f();
      callbacks.fetch_add(1, std::memory_order_relaxed);
    }
  }

  std::string name;
  std::atomic<std::uint32_t> pending{0};
  std::atomic<std::uint64_t> callbacks{0};
  std::atomic<std::uint64_t> errors{0};
  CallbackRunner* runner = nullptr;
};

/// The thread that runs the callbacks of one or more strands: a component's own thread, or a
/// dataflow thread several components share (a graph's `thread: NAME`). It sleeps in ppoll on
/// an eventfd and the descriptors its components watch; a notification from another thread
/// writes the eventfd, one from the thread itself only marks the work, which the thread does
/// when the running callback returns.
class ThreadLoop {
 public:
  explicit ThreadLoop(std::string name);
  ~ThreadLoop();
  ThreadLoop(const ThreadLoop&) = delete;
  ThreadLoop& operator=(const ThreadLoop&) = delete;
  const std::string& name() const { return name_; }

  /// Starts the thread with `body` (the first call only).
  void start(std::function<void()> body);
  /// Stops the thread and joins it (from another thread; again: nothing).
  void stop();
  bool started() const { return thread_.joinable(); }
  bool stopping() const { return stop_.load(); }
  /// Wakes the thread from wait().
  void wake();
  /// The calling thread is this loop's.
  bool on_this_thread() const { return current() == this; }

  /// On the thread: waits until woken, a descriptor in fds[1..] is readable, stopped or
  /// `deadline` (steady ns, 0 = none); fds[0] is the loop's own; false when stopping.
  bool wait(std::int64_t deadline, std::vector<pollfd>& fds);

 private:
  static const ThreadLoop*& current();
  std::string name_;
  int event_fd_ = -1;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

/// Serializes the callbacks of one component. See the file comment.
class Strand {
 public:
  /// `own_thread`: the strand has a thread of its own (a ThreadLoop made for it).
  explicit Strand(bool own_thread);
  /// A strand run by `loop` (null: by whoever notifies it).
  explicit Strand(std::shared_ptr<ThreadLoop> loop);
  ~Strand();
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  /// Before enable(): a source whose callbacks this strand runs, in the order added.
  void add(Source* s) { sources_.push_back(s); }

  /// Any thread: `s` has work. Runs the strand here when it is free, else leaves it to the
  /// thread running it (own thread: wakes that thread).
  void notify(Source* s);

  /// Releases the hold the strand starts with: nothing runs before. A strand with a thread
  /// starts it with `thread_body` unless it runs already (the thread's body releases the hold
  /// with run()).
  void enable(std::function<void()> thread_body);

  /// After this returns no callback of this strand runs again (a running one is finished). A
  /// strand with a thread stops that thread, and so every strand it runs.
  void disable();

  /// The runner loop: processes pending sources until no request is left.
  void run();

  // Own thread only.
  /// Waits until woken, a watched descriptor is readable, stopped or `deadline` (steady ns,
  /// 0 = none); posts the sources whose descriptors are readable; false when stopping.
  bool wait(std::int64_t deadline, std::vector<pollfd>& fds,
            const std::vector<Source*>& fd_sources);
  /// Marks `s` pending without waking (the caller is the strand's thread).
  void post_local(Source* s);
  bool stopping() const { return loop_ && loop_->stopping(); }
  bool has_requests() const { return requests_.load(std::memory_order_acquire) > 0; }
  /// Its callbacks run on a thread of the runtime's (its own or a shared one).
  bool own_thread() const { return loop_ != nullptr; }
  ThreadLoop* loop() const { return loop_.get(); }

 private:
  std::shared_ptr<ThreadLoop> loop_;
  std::vector<Source*> sources_;
  // Starts held (1): nothing runs before enable().
  std::atomic<std::uint32_t> requests_{1};
  std::atomic<bool> disabled_{false};
  bool enabled_ = false;
};

}  // namespace hubot
