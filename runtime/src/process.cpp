// The executor. Each component has a strand: its callbacks never run concurrently, and
// a delivery runs at once on the delivering thread when the strand is free (no hand-off
// latency), or is left to the thread already running the strand. A component with its
// own thread has every callback run there instead. Under the simulated clock one thread
// advances time, fires timers in time order, and each sample is delivered inside the
// write that published it, so a run is a deterministic function of the graph.
#include "hubot/runtime/process.hpp"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <map>
#include <mutex>
#include <queue>
#include <set>
#include <sstream>
#include <thread>

#include <cerrno>
#include <cstring>

#include <poll.h>
#include <pthread.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <unistd.h>
#include <sched.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "hubot/histogram.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"

namespace hubot {

using Clock = std::chrono::steady_clock;
using std::chrono::nanoseconds;

namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// Names the calling thread as `top -H`, gdb and the tests see it (15 characters at most).
void name_this_thread(const std::string& name) {
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& name) {
  static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(name, sink);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  static const spdlog::level::level_enum level = [] {
    const char* env = std::getenv("HUBOT_LOG_LEVEL");
    return env ? spdlog::level::from_str(env) : spdlog::level::info;
  }();
  logger->set_level(level);
  return logger;
}

}  // namespace

class Strand;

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
  bool accepts(std::uint64_t writer) const { return writer != 0 && owner_.load(std::memory_order_acquire) == writer; }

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
      const bool alive = std::any_of(writers.begin(), writers.end(), [&](const auto& w) { return w.id == current; });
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
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (logged_.count(writer)) return;  // the refusal path of a flood: no allocation
    }
    std::string who = "an unidentified writer (not yet discovered)";
    for (const auto& w : session_.writers_of(topic_))
      if (w.id == writer) who = "'" + w.identity + "'";
    std::lock_guard<std::mutex> lock(mutex_);
    if (!logged_.insert(writer).second) return;
    log.warn("{}: refused a sample from {}: {}", topic_, who,
             state_.owner.empty() ? std::string("no writer is obeyed (") +
                                        (expected_.empty() ? "more than one writer" : "the graph's writer '" + expected_ + "' is not there alone") + ")"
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
};

/// Something that makes a component's callback run: a subscription or a timer.
struct Source {
  explicit Source(std::string n) : name(std::move(n)) {}
  virtual ~Source() = default;
  virtual void process() = 0;
  std::string name;
  std::atomic<std::uint32_t> pending{0};
  std::uint64_t callbacks = 0;
  std::uint64_t errors = 0;
};

/// Serializes the callbacks of one component. See the file comment.
class Strand {
 public:
  explicit Strand(ComponentHost& host, bool own_thread) : host_(host), own_thread_(own_thread) {
    if (own_thread_) {
      event_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
      if (event_fd_ < 0) throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
    }
  }
  ~Strand() {
    disable();
    if (event_fd_ >= 0) ::close(event_fd_);
  }

  void add(Source* s) { sources_.push_back(s); }

  void notify(Source* s) {
    s->pending.fetch_add(1, std::memory_order_acq_rel);
    if (requests_.fetch_add(1, std::memory_order_acq_rel) == 0) {
      if (own_thread_)
        wake();
      else
        run();
    }
  }

  void enable(std::function<void()> thread_body) {
    enabled_ = true;
    if (own_thread_) {
      thread_ = std::thread(std::move(thread_body));
    } else {
      run();  // releases the hold taken at construction
    }
  }

  /// After this returns no callback of this component runs again.
  void disable() {
    if (disabled_.exchange(true)) return;
    if (!enabled_) return;  // never released its initial hold: nothing can run
    if (own_thread_) {
      stop_thread();
      if (thread_.joinable()) thread_.join();
      return;
    }
    std::uint32_t expected = 0;
    while (!requests_.compare_exchange_weak(expected, 1, std::memory_order_acq_rel)) {
      expected = 0;
      std::this_thread::yield();
    }
  }

  /// The runner loop: processes pending sources until no request is left.
  void run() {
    std::uint32_t seen;
    do {
      seen = requests_.load(std::memory_order_acquire);
      // By index: a callback may add a source (a raw subscription) while this runs.
      for (std::size_t i = 0; i < sources_.size(); ++i) {
        Source* s = sources_[i];
        if (s->pending.load(std::memory_order_acquire) == 0) continue;
        if (disabled_.load(std::memory_order_acquire)) {
          s->pending.store(0);
          continue;
        }
        s->process();
      }
    } while (requests_.fetch_sub(seen, std::memory_order_acq_rel) != seen);
  }

  // Own-thread waiting: notifications write an eventfd that the thread polls together with
  // the file descriptors its component watches.
  void wake() {
    const std::uint64_t one = 1;
    while (::write(event_fd_, &one, sizeof one) < 0 && errno == EINTR) {
    }
  }
  void stop_thread() {
    stop_thread_.store(true);
    wake();
  }
  bool stopping() const { return stop_thread_.load(); }
  /// Waits until woken, a watched descriptor is readable, stopped or `deadline` (steady ns,
  /// 0 = none); posts the sources whose descriptors are readable; false when stopping.
  bool wait(std::int64_t deadline, std::vector<pollfd>& fds, const std::vector<Source*>& fd_sources) {
    fds[0] = pollfd{event_fd_, POLLIN, 0};
    timespec ts{};
    timespec* timeout = nullptr;
    if (deadline > 0) {
      const std::int64_t left = std::max<std::int64_t>(0, deadline - steady_ns());
      ts.tv_sec = static_cast<time_t>(left / 1'000'000'000);
      ts.tv_nsec = static_cast<long>(left % 1'000'000'000);
      timeout = &ts;
    }
    const int n = ::ppoll(fds.data(), fds.size(), timeout, nullptr);
    if (n > 0) {
      if (fds[0].revents & POLLIN) {
        std::uint64_t count;
        (void)!::read(event_fd_, &count, sizeof count);
      }
      for (std::size_t i = 1; i < fds.size(); ++i)
        if (fds[i].revents & (POLLIN | POLLERR | POLLHUP)) post_local(fd_sources[i - 1]);
    }
    return !stop_thread_.load();
  }
  /// Own thread: marks `s` pending without waking (we are the thread).
  void post_local(Source* s) {
    s->pending.fetch_add(1, std::memory_order_acq_rel);
    requests_.fetch_add(1, std::memory_order_acq_rel);
  }
  bool has_requests() const { return requests_.load(std::memory_order_acquire) > 0; }
  bool own_thread() const { return own_thread_; }
  ComponentHost& host() { return host_; }

 private:
  ComponentHost& host_;
  bool own_thread_;
  std::vector<Source*> sources_;
  // Starts held (1): nothing runs before enable().
  std::atomic<std::uint32_t> requests_{1};
  std::atomic<bool> disabled_{false};
  bool enabled_ = false;
  std::thread thread_;
  int event_fd_ = -1;
  std::atomic<bool> stop_thread_{false};
};

struct TimerSource;

/// Timers ordered by due time, ties by creation order (deterministic).
class TimerQueue {
 public:
  struct Entry {
    std::int64_t due;
    std::uint64_t seq;
    TimerSource* timer;
    std::function<void()> action;  // one-shot actions (fault injection) when timer is null
    bool operator>(const Entry& o) const { return due != o.due ? due > o.due : seq > o.seq; }
  };
  void push(std::int64_t due, TimerSource* t, std::function<void()> action = nullptr) {
    heap_.push(Entry{due, next_seq_++, t, std::move(action)});
  }
  bool empty() const { return heap_.empty(); }
  std::int64_t next_due() const { return heap_.top().due; }
  Entry pop() {
    Entry e = heap_.top();
    heap_.pop();
    return e;
  }

 private:
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
  std::uint64_t next_seq_ = 0;
};

struct Process::Impl {
  ~Impl() {
    if (session) session->on_writers_changed(nullptr);
  }
  ProcessOptions options;
  std::unique_ptr<DdsSession> session;
  // Single-writer topics this process reads or writes (they outlive the hosts that watch them).
  std::mutex guard_mutex;
  std::map<std::string, std::unique_ptr<WriterGuard>> guards;
  WriterGuard& guard(const std::string& topic, ComponentHost& watcher);
  void unwatch(ComponentHost& watcher);
  void writers_changed(const std::string& topic);
  const std::string& graph_name() const { return options.graph_name.empty() ? options.name : options.graph_name; }
  std::vector<std::unique_ptr<ComponentHost>> hosts;
  bool started = false;
  bool stopped = false;
  std::atomic<std::int64_t> sim_now{0};

  // Wall clock: one timer thread for the components without a thread of their own.
  std::thread timer_thread;
  std::mutex timer_mutex;
  std::condition_variable timer_cv;
  TimerQueue wall_timers;
  bool timers_stop = false;
  bool timers_realtime_wanted = false;    // a control loop's timer is on this thread
  std::atomic<bool> timers_realtime{false};  // and it got SCHED_FIFO
  // Simulated clock: every timer and scheduled action.
  TimerQueue sim_queue;

  // Wall clock: the thread that writes what real-time publishers queued.
  detail::DeferredWake deferred_wake;
  std::mutex deferred_mutex;
  std::vector<std::shared_ptr<detail::Deferred>> deferred;
  std::thread deferred_thread;
  std::atomic<bool> deferred_stop{false};
  void deferred_loop() {
    name_this_thread("hubot publish");
    while (true) {
      deferred_wake.pending.wait(0, std::memory_order_acquire);
      // An exchange, not a store: it reads the producers' last wake, so everything they
      // queued before it is seen by the drain below.
      deferred_wake.pending.exchange(0, std::memory_order_acq_rel);
      const bool last = deferred_stop.load();
      drain_deferred();
      if (last) return;
    }
  }
  void drain_deferred() {
    std::lock_guard<std::mutex> lock(deferred_mutex);
    for (auto& q : deferred) q->drain();
  }
  void stop_deferred() {
    if (!deferred_thread.joinable()) return;
    deferred_stop.store(true);
    deferred_wake.pending.store(1, std::memory_order_release);
    deferred_wake.pending.notify_one();
    deferred_thread.join();  // its last round drained every queue
  }

  std::atomic<bool> stop_flag{false};
  mutable std::mutex failure_mutex;
  std::string stop_reason;
  std::vector<std::string> failure_list;

  std::int64_t now_ns() const {
    if (options.clock == ClockKind::kSimulated) return sim_now.load();
    return std::chrono::duration_cast<nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  void request_stop(const std::string& reason) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (stop_reason.empty()) stop_reason = reason;
    }
    stop_flag.store(true);
  }
  void fail(const std::string& what) {
    record_failure(what);
    request_stop(what);
  }
  void record_failure(const std::string& what) {
    std::lock_guard<std::mutex> lock(failure_mutex);
    failure_list.push_back(what);
  }
  void wall_timer_loop();
};

struct TimerSource : Source {
  TimerSource(std::string n, std::int64_t p, std::function<void()> cb, Process::Impl& proc)
      : Source(std::move(n)), period(p), callback(std::move(cb)), process_(proc) {}

  void process() override;

  std::int64_t period;
  std::function<void()> callback;
  std::int64_t next_due = 0;             // clock of the queue that holds it
  std::atomic<std::int64_t> scheduled{0};  // steady ns of the tick being served (wall)
  std::uint64_t missed = 0;              // ticks skipped because the previous was late
  std::uint64_t overruns = 0;            // callbacks longer than the period
  std::int64_t busy_max_ns = 0;          // longest callback
  Histogram lateness{std::chrono::milliseconds(5)};
  Strand* strand = nullptr;
  Process::Impl& process_;
};

/// A file descriptor the own thread polls; its callback runs when it is readable.
struct FdSource : Source {
  FdSource(std::string n, int f, std::function<void()> cb) : Source(std::move(n)), fd(f), callback(std::move(cb)) {}
  void process() override;
  int fd;
  std::function<void()> callback;
  Strand* strand = nullptr;
};

namespace detail {
/// A callback that anything may set off (Trigger).
struct TriggerTarget : Source {
  TriggerTarget(std::string n, std::function<void()> cb) : Source(std::move(n)), callback(std::move(cb)) {}
  void process() override;
  std::function<void()> callback;
  Strand* strand = nullptr;
};
}  // namespace detail

/// Delivers the changes of single-writer topics (WriterGuard) to a component: logged, and
/// handed to its on_writer_alarm callback if it has one.
struct AlarmSource : Source {
  AlarmSource() : Source("writer alarm") {}
  void process() override;
  void post(const std::string& topic) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      topics.insert(topic);
    }
    strand->notify(this);
  }
  std::mutex mutex;
  std::set<std::string> topics;
  std::function<void(const WriterAlarm&)> callback;
  Process::Impl* proc = nullptr;
  Strand* strand = nullptr;
};

class ComponentHost {
 public:
  ComponentHost(Process::Impl& proc, const ResolvedComponent& rc)
      : proc_(proc),
        name_(rc.entry->full_name()),
        type_(rc.plugin->spec.type),
        ports_(rc.ports),
        priority_(rc.plugin->spec.priority),
        params_(rc.params),
        logger_(make_logger(name_)),
        strand_(*this, rc.own_thread && proc.options.clock == ClockKind::kWall),
        context_(*this) {}

  ~ComponentHost() {
    proc_.unwatch(*this);  // no more writer alarms to this host
    // Readers hold callbacks into the strand: the component and its sources go first.
    strand_.disable();
    component_.reset();
    sources.clear();
    writers.clear();
  }

  void construct(const ComponentFactory& f) { component_ = f.create(context_); }

  const ResolvedPort& port(std::string_view topic, PortDirection dir, std::string_view type) const {
    std::string declared;
    for (const auto& p : ports_) {
      if (p.spec.direction != dir) continue;
      if (p.spec.topic == topic) {
        if (p.spec.type != type)
          throw std::logic_error("component '" + name_ + "': port '" + std::string(topic) +
                                 "' is declared as " + p.spec.type + " but used as " +
                                 std::string(type));
        return p;
      }
      declared += (declared.empty() ? "" : ", ") + p.spec.topic;
    }
    throw std::logic_error("component '" + name_ + "' has no " +
                           (dir == PortDirection::kInput ? "input" : "output") + " port '" +
                           std::string(topic) + "' (declared: " +
                           (declared.empty() ? "none" : declared) + ")");
  }

  Process::Impl& proc() { return proc_; }
  const std::string& name() const { return name_; }
  const std::string& type() const { return type_; }
  ThreadPriority priority() const { return priority_; }
  spdlog::logger& logger() { return *logger_; }
  Strand& strand() { return strand_; }
  Component* component() { return component_.get(); }
  const std::map<std::string, ParamValue, std::less<>>& params() const { return params_; }

  struct CountingWriter : detail::Writer {
    explicit CountingWriter(std::shared_ptr<DdsWriter> w, std::string t)
        : writer(std::move(w)), topic(std::move(t)) {}
    bool write(const void* sample) override {
      const bool ok = writer->write(sample);
      (ok ? written : failed).fetch_add(1, std::memory_order_relaxed);
      return ok;
    }
    int matched_readers() const override { return writer->matched_readers(); }
    std::shared_ptr<DdsWriter> writer;
    std::string topic;
    std::atomic<std::uint64_t> written{0};
    std::atomic<std::uint64_t> failed{0};
  };

  std::vector<std::unique_ptr<Source>> sources;
  std::vector<std::shared_ptr<CountingWriter>> writers;
  std::vector<TimerSource*> timers;
  std::vector<FdSource*> fd_sources;  // own thread only
  AlarmSource* alarms = nullptr;       // when it reads or writes a single-writer topic
  TimerQueue own_timers;  // own thread only
  std::vector<std::pair<std::string, std::shared_ptr<std::atomic<std::uint64_t>>>> counters;
  std::vector<std::pair<std::string, std::unique_ptr<Histogram>>> histograms;
  mutable std::mutex counters_mutex;  // counters and histograms may be created while the summary is read

  /// Runs `f` as a callback of `source`: counts, errors, failure policy.
  template <class F>
  void guarded(Source& source, F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      ++source.errors;
      logger_->error("{} threw: {}", source.name, e.what());
      proc_.fail("component '" + name_ + "' threw in " + source.name + ": " + e.what());
    } catch (...) {
      ++source.errors;
      logger_->error("{} threw an unknown exception", source.name);
      proc_.fail("component '" + name_ + "' threw in " + source.name);
    }
    ++source.callbacks;
  }

  void own_thread_loop() {
    // A control loop deserves the CPU when it is due.
    realtime = priority_ == ThreadPriority::kRealtime && become_realtime();
    prctl(PR_SET_TIMERSLACK, 1UL);
    name_this_thread(name_);
    strand_.run();  // releases the hold taken at construction
    std::vector<pollfd> fds(1 + fd_sources.size());
    for (std::size_t i = 0; i < fd_sources.size(); ++i) fds[i + 1] = pollfd{fd_sources[i]->fd, POLLIN, 0};
    std::vector<Source*> watched(fd_sources.begin(), fd_sources.end());
    while (!strand_.stopping()) {
      const std::int64_t deadline = own_timers.empty() ? 0 : own_timers.next_due();
      if (!strand_.has_requests() && (deadline == 0 || deadline > steady_ns())) {
        if (!strand_.wait(deadline, fds, watched)) break;
      }
      const std::int64_t now = steady_ns();
      while (!own_timers.empty() && own_timers.next_due() <= now) {
        auto e = own_timers.pop();
        TimerSource* t = e.timer;
        t->scheduled.store(e.due);
        std::int64_t next = e.due + t->period;
        while (next <= now) {
          next += t->period;
          ++t->missed;
        }
        own_timers.push(next, t);
        strand_.post_local(t);
      }
      if (strand_.has_requests()) strand_.run();
    }
  }

  bool realtime = false;

 private:
  Process::Impl& proc_;
  std::string name_;
  std::string type_;
  std::vector<ResolvedPort> ports_;
  ThreadPriority priority_;
  std::map<std::string, ParamValue, std::less<>> params_;
  std::shared_ptr<spdlog::logger> logger_;
  Strand strand_;
  Context context_;
  std::unique_ptr<Component> component_;
};

void TimerSource::process() {
  const std::uint32_t n = pending.exchange(0, std::memory_order_acq_rel);
  if (n == 0) return;
  if (n > 1) missed += n - 1;
  if (process_.options.clock == ClockKind::kWall) lateness.add(nanoseconds(steady_ns() - scheduled.load()));
  const std::int64_t t0 = steady_ns();
  strand->host().guarded(*this, callback);
  const std::int64_t busy = steady_ns() - t0;
  busy_max_ns = std::max(busy_max_ns, busy);
  if (busy > period) ++overruns;
}

void FdSource::process() {
  pending.store(0, std::memory_order_release);
  strand->host().guarded(*this, callback);
}

void detail::TriggerTarget::process() {
  if (pending.exchange(0, std::memory_order_acq_rel) == 0) return;
  strand->host().guarded(*this, callback);
}

void Trigger::notify() const {
  if (target_) target_->strand->notify(target_);
}

void AlarmSource::process() {
  pending.store(0, std::memory_order_release);
  std::set<std::string> changed;
  {
    std::lock_guard<std::mutex> lock(mutex);
    changed.swap(topics);
  }
  for (const auto& topic : changed) {
    WriterAlarm a;
    {
      std::lock_guard<std::mutex> lock(proc->guard_mutex);
      auto it = proc->guards.find(topic);
      if (it == proc->guards.end()) continue;
      a = it->second->state();
    }
    auto& log = strand->host().logger();
    if (a.alarm()) {
      std::string others;
      for (const auto& o : a.others) others += (others.empty() ? "'" : ", '") + o + "'";
      log.warn("{}: another writer: {}; refused{}", a.topic, others,
               a.owner.empty() ? ", and no writer is obeyed" : ", obeying '" + a.owner + "'");
    } else if (!a.owner.empty()) {
      log.info("{}: one writer, '{}'", a.topic, a.owner);
    }
    if (callback) strand->host().guarded(*this, [&] { callback(a); });
  }
}

WriterGuard& Process::Impl::guard(const std::string& topic, ComponentHost& watcher) {
  if (!watcher.alarms) {
    auto source = std::make_unique<AlarmSource>();
    source->proc = this;
    source->strand = &watcher.strand();
    watcher.strand().add(source.get());
    watcher.alarms = source.get();
    watcher.sources.push_back(std::move(source));
  }
  WriterGuard* g = nullptr;
  {
    std::lock_guard<std::mutex> lock(guard_mutex);
    auto& slot = guards[topic];
    if (!slot) {
      std::string expected;
      for (const auto& t : options.topics)
        if (t.topic == topic && !t.writer.empty()) expected = writer_identity(graph_name(), t.writer);
      slot = std::make_unique<WriterGuard>(topic, expected, *session);
    }
    g = slot.get();
    if (std::find(g->watchers.begin(), g->watchers.end(), &watcher) == g->watchers.end()) g->watchers.push_back(&watcher);
  }
  writers_changed(topic);  // the writers already there (refresh posts only when the state changes)
  return *g;
}

void Process::Impl::unwatch(ComponentHost& watcher) {
  std::lock_guard<std::mutex> lock(guard_mutex);
  for (auto& [topic, g] : guards) std::erase(g->watchers, &watcher);
}

void Process::Impl::writers_changed(const std::string& topic) {
  std::vector<ComponentHost*> watchers;
  {
    std::lock_guard<std::mutex> lock(guard_mutex);
    auto it = guards.find(topic);
    if (it == guards.end() || !it->second->refresh()) return;
    watchers = it->second->watchers;
  }
  // Outside the lock: a post may run the component's strand on this thread at once.
  for (ComponentHost* h : watchers) h->alarms->post(topic);
}

std::string writer_identity(const std::string& graph, const std::string& component) { return graph + "/" + component; }

namespace {

struct SubscriptionSource : Source {
  SubscriptionSource(std::string n, detail::Delivery d, const TypeInfo* t, Process::Impl& proc)
      : Source(std::move(n)),
        delivery(std::move(d)),
        support(t->create_support()),
        sample(support->createData()),
        process_(proc) {}
  ~SubscriptionSource() override {
    reader.reset();  // no more listener calls
    support->deleteData(sample);
  }

  void process() override {
    pending.store(0, std::memory_order_release);
    SampleInfo info;
    while (reader->take(sample, info)) {
      if (guard && !guard->accepts(info.writer_id)) {
        refused.add();
        guard->refused(info.writer_id, strand->host().logger());
        continue;
      }
      info.receive_time = nanoseconds(process_.now_ns());
      strand->host().guarded(*this, [&] { delivery(sample, info); });
    }
  }

  detail::Delivery delivery;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support;
  void* sample;
  WriterGuard* guard = nullptr;  // a single-writer topic: samples of other writers are refused
  Counter refused;
  std::unique_ptr<DdsReader> reader;
  Strand* strand = nullptr;
  Process::Impl& process_;
};

struct RawSubscriptionSource : Source, RawSubscription {
  RawSubscriptionSource(TopicInfo t, RawDelivery d, Process::Impl& proc)
      : Source("subscription " + t.topic), info_(std::move(t)), delivery(std::move(d)), process_(proc) {}
  ~RawSubscriptionSource() override { reader.reset(); }

  void process() override {
    pending.store(0, std::memory_order_release);
    SampleInfo info;
    while (reader->take_raw(payload, info)) {
      info.receive_time = nanoseconds(process_.now_ns());
      strand->host().guarded(*this, [&] { delivery(payload, info); });
    }
  }
  const TopicInfo& topic() const override { return info_; }
  std::uint64_t lost_samples() const override { return reader->lost_samples(); }
  int matched_writers() const override { return reader->matched_writers(); }

  TopicInfo info_;
  RawDelivery delivery;
  std::vector<std::uint8_t> payload;
  std::unique_ptr<DdsReader> reader;
  Strand* strand = nullptr;
  Process::Impl& process_;
};

struct RawWriter : RawPublisher {
  explicit RawWriter(std::shared_ptr<DdsWriter> w) : writer(std::move(w)) {}
  bool publish(std::span<const std::uint8_t> p) override { return writer->write_raw(p); }
  int subscribers() const override { return writer->matched_readers(); }
  std::shared_ptr<DdsWriter> writer;
};

}  // namespace

std::vector<TopicInfo> graph_topics(const CheckedGraph& g) {
  std::map<std::string, TopicInfo> out;
  for (const bool outputs : {true, false})
    for (const auto& rc : g.components)
      for (const auto& p : rc.ports) {
        if ((p.spec.direction == PortDirection::kOutput) != outputs || out.count(p.topic)) continue;
        out[p.topic] = TopicInfo{p.topic, p.spec.type, p.qos, outputs ? rc.entry->full_name() : std::string()};
      }
  std::vector<TopicInfo> v;
  for (auto& [k, t] : out) v.push_back(std::move(t));
  return v;
}

void Process::Impl::wall_timer_loop() {
  prctl(PR_SET_TIMERSLACK, 1UL);  // wake on time, not up to 50 us late
  name_this_thread("hubot timers");
  // It runs the ticks of control loops without a thread of their own (a graph's
  // own_thread: false): then it asks for the real-time class they would have had.
  timers_realtime = timers_realtime_wanted && become_realtime();
  std::unique_lock<std::mutex> lock(timer_mutex);
  while (!timers_stop) {
    if (wall_timers.empty()) {
      timer_cv.wait(lock);
      continue;
    }
    const std::int64_t due = wall_timers.next_due();
    if (steady_ns() < due) {
      timer_cv.wait_until(lock, Clock::time_point(nanoseconds(due)));
      continue;
    }
    auto e = wall_timers.pop();
    TimerSource* t = e.timer;
    const std::int64_t now = steady_ns();
    std::int64_t next = e.due + t->period;
    while (next <= now) {
      next += t->period;
      ++t->missed;
    }
    wall_timers.push(next, t);
    t->scheduled.store(e.due);
    lock.unlock();
    t->strand->notify(t);
    lock.lock();
  }
}

// ---------------------------------------------------------------------------------------
// Context

const std::string& Context::name() const { return host_.name(); }
spdlog::logger& Context::log() const { return host_.logger(); }
nanoseconds Context::now() const { return nanoseconds(host_.proc().now_ns()); }
bool Context::simulated_clock() const {
  return host_.proc().options.clock == ClockKind::kSimulated;
}

std::shared_ptr<detail::Writer> Context::make_writer(std::string_view port_topic,
                                                     std::string_view type) {
  const ResolvedPort& p = host_.port(port_topic, PortDirection::kOutput, type);
  auto& proc = host_.proc();
  if (p.qos.single_writer) proc.guard(p.topic, host_);  // then the writer's creation updates it
  auto w = proc.session->create_writer(p.topic, p.spec.type, p.qos, writer_identity(proc.graph_name(), host_.name()));
  auto counting = std::make_shared<ComponentHost::CountingWriter>(std::move(w), p.topic);
  host_.writers.push_back(counting);
  return counting;
}

void Context::make_reader(std::string_view port_topic, std::string_view type,
                          detail::Delivery delivery) {
  const ResolvedPort& p = host_.port(port_topic, PortDirection::kInput, type);
  const TypeInfo* info = find_type(p.spec.type);
  if (!info) throw std::logic_error("type " + p.spec.type + " is not registered");
  auto source = std::make_unique<SubscriptionSource>("subscription " + p.topic,
                                                     std::move(delivery), info, host_.proc());
  SubscriptionSource* s = source.get();
  s->strand = &host_.strand();
  host_.strand().add(s);
  host_.sources.push_back(std::move(source));
  if (p.qos.single_writer) {
    s->guard = &host_.proc().guard(p.topic, host_);
    s->refused = counter(p.topic + " refused (not its writer)");
  }
  Strand* strand = &host_.strand();
  s->reader = host_.proc().session->create_reader(p.topic, p.spec.type, p.qos,
                                                  [strand, s] { strand->notify(s); });
}

void Context::on_writer_alarm(std::function<void(const WriterAlarm&)> callback) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() + "': on_writer_alarm is set in the constructor or on_start");
  if (!host_.alarms)
    throw std::logic_error("component '" + host_.name() + "' asks for writer alarms but reads or writes no single-writer topic (create its port first)");
  host_.alarms->callback = std::move(callback);
}

void Context::timer(nanoseconds period, std::function<void()> callback, std::string name) {
  if (period.count() <= 0)
    throw std::invalid_argument("component '" + host_.name() + "': timer '" + name +
                                "' needs a positive period");
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': timers are created in the constructor or on_start");
  auto source = std::make_unique<TimerSource>("timer " + name, period.count(), std::move(callback),
                                              host_.proc());
  source->strand = &host_.strand();
  host_.strand().add(source.get());
  host_.timers.push_back(source.get());
  host_.sources.push_back(std::move(source));
}

Trigger Context::trigger(std::function<void()> callback, std::string name) {
  auto source = std::make_unique<detail::TriggerTarget>("trigger " + name, std::move(callback));
  source->strand = &host_.strand();
  host_.strand().add(source.get());
  Trigger t(source.get());
  host_.sources.push_back(std::move(source));
  return t;
}

void Context::on_readable(int fd, std::function<void()> callback, std::string name) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() + "': descriptors are watched from the constructor or on_start");
  if (fd < 0) throw std::invalid_argument("component '" + host_.name() + "': '" + name + "' watches no descriptor");
  if (!host_.strand().own_thread())
    throw std::logic_error("component '" + host_.name() + "' watches a file descriptor ('" + name + "'), which needs " +
                           (simulated_clock() ? "the wall clock (under the simulated clock use an in-process link)"
                                              : "its own thread (own_thread: true)"));
  auto source = std::make_unique<FdSource>("readable " + name, fd, std::move(callback));
  source->strand = &host_.strand();
  host_.strand().add(source.get());
  host_.fd_sources.push_back(source.get());
  host_.sources.push_back(std::move(source));
}

Counter Context::counter(const std::string& name) {
  std::lock_guard<std::mutex> lock(host_.counters_mutex);
  for (const auto& [n, v] : host_.counters)
    if (n == name) return Counter(v);
  host_.counters.emplace_back(name, std::make_shared<std::atomic<std::uint64_t>>(0));
  return Counter(host_.counters.back().second);
}

Histogram& Context::histogram(const std::string& name, std::chrono::microseconds range) {
  std::lock_guard<std::mutex> lock(host_.counters_mutex);
  for (const auto& [n, h] : host_.histograms)
    if (n == name) return *h;
  host_.histograms.emplace_back(name, std::make_unique<Histogram>(range));
  return *host_.histograms.back().second;
}

detail::DeferredWake& Context::deferred_wake() { return host_.proc().deferred_wake; }

void Context::add_deferred(std::shared_ptr<detail::Deferred> queue) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() + "': real-time publishers are created in the constructor or on_start");
  std::lock_guard<std::mutex> lock(host_.proc().deferred_mutex);
  host_.proc().deferred.push_back(std::move(queue));
}

const ParamValue& Context::param_value(std::string_view name) const {
  auto it = host_.params().find(name);
  if (it == host_.params().end())
    throw std::logic_error("component '" + host_.name() + "' reads undeclared parameter '" +
                           std::string(name) + "'");
  return it->second;
}

void Context::request_shutdown(const std::string& reason) {
  host_.proc().request_stop("component '" + host_.name() + "': " + reason);
}

void Context::report_failure(const std::string& what) {
  host_.logger().error("{}", what);
  host_.proc().record_failure("component '" + host_.name() + "': " + what);
}

std::vector<TopicInfo> Context::topics() const {
  auto& proc = host_.proc();
  std::vector<TopicInfo> out = proc.options.topics;
  if (proc.options.clock == ClockKind::kWall) {
    for (const auto& e : proc.session->discovered()) {
      if (!e.writer) continue;
      const bool known = std::any_of(out.begin(), out.end(), [&](const TopicInfo& t) { return t.topic == e.topic; });
      if (!known) out.push_back({e.topic, e.type, e.qos, {}});
    }
  }
  return out;
}

const std::string& Context::graph_file() const { return host_.proc().options.graph_file; }
const std::string& Context::graph_text() const { return host_.proc().options.graph_text; }

std::shared_ptr<const RawSubscription> Context::subscribe_raw(const TopicInfo& topic, RawDelivery callback) {
  auto source = std::make_unique<RawSubscriptionSource>(topic, std::move(callback), host_.proc());
  RawSubscriptionSource* s = source.get();
  s->strand = &host_.strand();
  host_.strand().add(s);
  host_.sources.push_back(std::move(source));
  Strand* strand = &host_.strand();
  s->reader = host_.proc().session->create_reader(topic.topic, topic.type, topic.qos,
                                                  [strand, s] { strand->notify(s); });
  // The source lives as long as the host; the handle does not own it.
  return std::shared_ptr<const RawSubscription>(std::shared_ptr<void>(), s);
}

std::shared_ptr<RawPublisher> Context::publisher_raw(const TopicInfo& topic) {
  auto& proc = host_.proc();
  return std::make_shared<RawWriter>(
      proc.session->create_writer(topic.topic, topic.type, topic.qos, writer_identity(proc.graph_name(), host_.name())));
}

// ---------------------------------------------------------------------------------------
// Process

Process::Process(const ProcessOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->session = std::make_unique<DdsSession>(options.domain, options.name,
                                                options.clock == ClockKind::kSimulated);
  Impl* impl = impl_.get();
  impl_->session->on_writers_changed([impl](const std::string& topic) { impl->writers_changed(topic); });
}

Process::~Process() { stop(); }

void Process::add(const ResolvedComponent& rc) {
  if (impl_->started) throw std::logic_error("components are added before start()");
  auto host = std::make_unique<ComponentHost>(*impl_, rc);
  try {
    host->construct(*rc.plugin->factory);
  } catch (const std::exception& e) {
    throw StartError(rc.entry->full_name(), e.what());
  } catch (...) {
    throw StartError(rc.entry->full_name(), "unknown exception");
  }
  impl_->hosts.push_back(std::move(host));
}

void Process::start() {
  if (impl_->started) return;
  for (auto& h : impl_->hosts) {
    try {
      h->component()->on_start();
    } catch (const std::exception& e) {
      throw StartError(h->name(), e.what());
    }
  }
  impl_->started = true;
  const bool sim = impl_->options.clock == ClockKind::kSimulated;
  const std::int64_t t0 = sim ? impl_->sim_now.load() : steady_ns();
  for (auto& h : impl_->hosts) {
    for (TimerSource* t : h->timers) {
      t->next_due = t0 + t->period;
      if (sim)
        impl_->sim_queue.push(t->next_due, t);
      else if (h->strand().own_thread())
        h->own_timers.push(t->next_due, t);
      else {
        impl_->wall_timers.push(t->next_due, t);
        impl_->timers_realtime_wanted = impl_->timers_realtime_wanted || h->priority() == ThreadPriority::kRealtime;
      }
    }
  }
  if (!sim) impl_->timer_thread = std::thread([this] { impl_->wall_timer_loop(); });
  if (!impl_->deferred.empty()) impl_->deferred_thread = std::thread([this] { impl_->deferred_loop(); });
  for (auto& h : impl_->hosts) {
    ComponentHost* hp = h.get();
    h->strand().enable([hp] { hp->own_thread_loop(); });
  }
}

void Process::advance(nanoseconds dt) {
  if (impl_->options.clock != ClockKind::kSimulated)
    throw std::logic_error("advance() needs the simulated clock");
  if (!impl_->started) start();
  const std::int64_t target = impl_->sim_now.load() + dt.count();
  auto& q = impl_->sim_queue;
  while (!q.empty() && q.next_due() <= target && !impl_->stop_flag.load()) {
    auto e = q.pop();
    impl_->sim_now.store(e.due);
    if (e.timer) {
      q.push(e.due + e.timer->period, e.timer);
      e.timer->strand->notify(e.timer);
    } else if (e.action) {
      e.action();
    }
  }
  if (!impl_->stop_flag.load()) impl_->sim_now.store(target);
}

void Process::at(nanoseconds t, std::function<void()> action) {
  if (impl_->options.clock != ClockKind::kSimulated)
    throw std::logic_error("at() needs the simulated clock");
  impl_->sim_queue.push(std::max(t.count(), impl_->sim_now.load()), nullptr, std::move(action));
}

void Process::run(std::optional<nanoseconds> duration) {
  if (!impl_->started) start();
  if (impl_->options.clock == ClockKind::kSimulated) {
    const std::int64_t end = duration ? impl_->sim_now.load() + duration->count()
                                      : std::numeric_limits<std::int64_t>::max();
    while (!stop_requested() && impl_->sim_now.load() < end) {
      const std::int64_t step = std::min<std::int64_t>(end - impl_->sim_now.load(), 100'000'000);
      advance(nanoseconds(step));
      if (stop_signal().load()) request_stop("signal");
    }
    return;
  }
  const auto end = duration ? Clock::now() + *duration : Clock::time_point::max();
  while (!stop_requested() && Clock::now() < end) {
    if (stop_signal().load()) {
      request_stop("signal");
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void Process::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  {
    std::lock_guard<std::mutex> lock(impl_->timer_mutex);
    impl_->timers_stop = true;
  }
  impl_->timer_cv.notify_all();
  if (impl_->timer_thread.joinable()) impl_->timer_thread.join();
  for (auto& h : impl_->hosts) h->strand().disable();
  for (auto& h : impl_->hosts) {
    if (!impl_->started) break;
    try {
      h->component()->on_stop();
    } catch (const std::exception& e) {
      impl_->fail("component '" + h->name() + "' threw in on_stop: " + e.what());
    }
  }
  impl_->stop_deferred();
}

nanoseconds Process::now() const { return nanoseconds(impl_->now_ns()); }
bool Process::simulated() const { return impl_->options.clock == ClockKind::kSimulated; }
DdsSession& Process::dds() { return *impl_->session; }
bool Process::stop_requested() const { return impl_->stop_flag.load(); }
void Process::request_stop(const std::string& reason) { impl_->request_stop(reason); }
std::string Process::stop_reason() const {
  std::lock_guard<std::mutex> lock(impl_->failure_mutex);
  return impl_->stop_reason;
}
bool Process::failed() const {
  std::lock_guard<std::mutex> lock(impl_->failure_mutex);
  return !impl_->failure_list.empty();
}
std::vector<std::string> Process::failures() const {
  std::lock_guard<std::mutex> lock(impl_->failure_mutex);
  return impl_->failure_list;
}

std::string Process::summary() const {
  std::ostringstream out;
  char line[512];
  for (const auto& h : impl_->hosts) {
    std::uint64_t callbacks = 0, errors = 0, written = 0, failed = 0;
    for (const auto& s : h->sources) {
      callbacks += s->callbacks;
      errors += s->errors;
    }
    for (const auto& w : h->writers) {
      written += w->written;
      failed += w->failed;
    }
    std::snprintf(line, sizeof line,
                  "%-24s %-18s callbacks %-9" PRIu64 " errors %-4" PRIu64 " published %-9" PRIu64
                  " publish failures %" PRIu64 "%s\n",
                  h->name().c_str(), h->type().c_str(), callbacks, errors, written, failed,
                  h->strand().own_thread()
                      ? (h->realtime ? "  [own thread, SCHED_FIFO]" : "  [own thread]")
                      : (!h->timers.empty() && impl_->timers_realtime ? "  [timers on the process timer thread, SCHED_FIFO]" : ""));
    out << line;
    for (const TimerSource* t : h->timers) {
      if (impl_->options.clock == ClockKind::kWall) {
        std::snprintf(line, sizeof line,
                      "    %-20s period %.3f ms  ticks %" PRIu64 "  missed %" PRIu64
                      "  overruns %" PRIu64 "  lateness p50 %.0f us  p99 %.0f us  max %.0f us  "
                      "busy max %.0f us\n",
                      t->name.c_str(), static_cast<double>(t->period) / 1e6, t->callbacks,
                      t->missed, t->overruns, t->lateness.quantile_us(0.5),
                      t->lateness.quantile_us(0.99), t->lateness.max_us(),
                      static_cast<double>(t->busy_max_ns) / 1e3);
      } else {
        std::snprintf(line, sizeof line,
                      "    %-20s period %.3f ms  ticks %" PRIu64 "  busy max %.0f us\n",
                      t->name.c_str(), static_cast<double>(t->period) / 1e6, t->callbacks,
                      static_cast<double>(t->busy_max_ns) / 1e3);
      }
      out << line;
    }
    std::lock_guard<std::mutex> lock(h->counters_mutex);
    for (const auto& [n, hist] : h->histograms) {
      std::snprintf(line, sizeof line, "    %-20s n %" PRIu64 "  p50 %.0f us  p99 %.0f us  max %.0f us\n",
                    n.c_str(), hist->count(), hist->quantile_us(0.5), hist->quantile_us(0.99), hist->max_us());
      out << line;
    }
    if (!h->counters.empty()) {
      std::string counts = "    counters:";
      for (const auto& [n, v] : h->counters) counts += " " + n + " " + std::to_string(v->load()) + ",";
      counts.back() = '\n';
      out << counts;
    }
  }
  return out.str();
}

std::vector<ComponentCount> Process::counters() const {
  std::vector<ComponentCount> out;
  for (const auto& h : impl_->hosts) {
    std::lock_guard<std::mutex> lock(h->counters_mutex);
    for (const auto& [n, v] : h->counters) out.push_back({h->name(), n, v->load()});
  }
  return out;
}

std::vector<ComponentHistogram> Process::histograms() const {
  std::vector<ComponentHistogram> out;
  for (const auto& h : impl_->hosts) {
    std::lock_guard<std::mutex> lock(h->counters_mutex);
    for (const auto& [n, hist] : h->histograms)
      out.push_back({h->name(), n, hist->count(), hist->quantile_us(0.5), hist->quantile_us(0.99), hist->max_us()});
  }
  return out;
}

bool become_realtime() {
  const char* env = std::getenv("HUBOT_REALTIME");
  if (env && std::string_view(env) == "0") return false;
  sched_param sp{};
  sp.sched_priority = 10;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

std::atomic<bool>& stop_signal() {
  static std::atomic<bool> flag{false};
  return flag;
}

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { stop_signal().store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace hubot
