// The runtime's side of one process: the process's shared state (Process::Impl) and, per
// component, its host: the strand, the sources of its callbacks, its counters, its context.
// Internal to the runtime.
#pragma once

#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "hubot/core/histogram.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/loop_log.hpp"
#include "hubot/runtime/process.hpp"
#include "introspection.hpp"
#include "strand.hpp"
#include "timers.hpp"
#include "writer_guard.hpp"

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace hubot {

using std::chrono::nanoseconds;

/// Names the calling thread as `top -H`, gdb and the tests see it (15 characters at most).
void name_this_thread(const std::string& name);
/// One logger per component instance, on the process's stderr sink.
std::shared_ptr<spdlog::logger> make_logger(const std::string& name);

class ComponentHost;
struct AlarmSource;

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
  const std::string& graph_name() const {
    return options.graph_name.empty() ? options.name : options.graph_name;
  }
  std::vector<std::unique_ptr<ComponentHost>> hosts;
  // Wall clock: the dataflow threads (`thread: NAME`), by name; a component with a thread of its
  // own has one made for it.
  std::map<std::string, std::shared_ptr<ThreadLoop>> thread_loops;
  std::shared_ptr<ThreadLoop> loop_for(const ResolvedComponent& rc) {
    if (options.clock != ClockKind::kWall || !rc.own_thread) return nullptr;
    if (rc.thread.empty()) return std::make_shared<ThreadLoop>(rc.entry->full_name());
    auto& loop = thread_loops[rc.thread];
    if (!loop) loop = std::make_shared<ThreadLoop>(rc.thread);
    return loop;
  }
  bool started = false;
  bool stopped = false;
  std::atomic<std::int64_t> sim_now{0};
  // Another host's clock found to differ from this one's (clock_skew.hpp): said once.
  std::atomic<bool> clock_skew_said{false};

  // The launch's notices of the other processes (launch_notices.cpp): read from the pipe the
  // launch gave (kLaunchNoticeFd), handed to the components that hear them.
  int notice_fd = -1;
  std::thread notice_thread;
  std::atomic<bool> notice_stop{false};
  void start_notices();
  void stop_notices();

  // Wall clock: one timer thread for the components without a thread of their own.
  std::thread timer_thread;
  std::mutex timer_mutex;
  std::condition_variable timer_cv;
  TimerQueue<TimerSource> wall_timers;
  bool timers_stop = false;
  bool timers_realtime_wanted = false;       // a control loop's timer is on this thread
  std::atomic<bool> timers_realtime{false};  // and it got SCHED_FIFO
  // Simulated clock: every timer and scheduled action.
  TimerQueue<TimerSource> sim_queue;

  // Wall clock: the thread that writes what real-time publishers queued.
  detail::DeferredWake deferred_wake;
  std::mutex deferred_mutex;
  std::vector<std::shared_ptr<detail::Deferred>> deferred;
  std::thread deferred_thread;
  std::atomic<bool> deferred_stop{false};
  bool deferred_realtime_wanted = false;  // it writes a control loop's outputs
  void deferred_loop() {
    name_this_thread("hubot publish");
    // The rings of control loops drain here: their samples deserve the CPU when they come.
    if (deferred_realtime_wanted) become_realtime();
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
  // Wall clock, unsecured: what the process tells about itself (introspection.hpp). Last, so
  // that it goes first; Process::stop ends it once no strand runs.
  std::unique_ptr<Introspection> introspection;
};

/// A file descriptor the own thread polls; its callback runs when it is readable.
struct FdSource : Source {
  FdSource(std::string n, int f, std::function<void()> cb)
      : Source(std::move(n)), fd(f), callback(std::move(cb)) {}
  void process() override;
  int fd;
  std::function<void()> callback;
  Strand* strand = nullptr;
};

namespace detail {
/// A callback that anything may set off (Trigger).
struct TriggerTarget : Source {
  TriggerTarget(std::string n, std::function<void()> cb)
      : Source(std::move(n)), callback(std::move(cb)) {}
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
  ComponentHost* host = nullptr;
};

/// A source fed from other threads: what they post is queued, and taken whole on the strand.
/// For rare events (a launch notice, a parameter change), not for a loop's samples.
template <class T>
struct QueueSource : Source {
  using Source::Source;
  void post(T item) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      items.push_back(std::move(item));
    }
    strand->notify(this);
  }
  /// Everything posted since the last take (on the strand).
  std::vector<T> take() {
    pending.store(0, std::memory_order_release);
    std::vector<T> out;
    std::lock_guard<std::mutex> lock(mutex);
    out.swap(items);
    return out;
  }
  std::mutex mutex;
  std::vector<T> items;
  Strand* strand = nullptr;
};

/// Hands the launch's notices of the other processes (LaunchNotice) to a component, on its strand.
struct NoticeSource : QueueSource<LaunchNotice> {
  NoticeSource() : QueueSource("launch notice") {}
  void process() override;
  std::function<void(const LaunchNotice&)> callback;
};

/// Hands parameter changes (`hubot param set`) to a component's on_parameter_change, on its
/// strand; each change's outcome goes to its `done`.
struct ParameterChangeRequest {
  std::string name;
  ParamValue value;
  std::function<void(const ParameterChange&)> done;
};
struct ParamChangeSource : QueueSource<ParameterChangeRequest> {
  using Change = ParameterChangeRequest;
  ParamChangeSource() : QueueSource("parameter change") {}
  void process() override;
  std::function<std::string(const std::string&, const ParamValue&)> callback;
  ComponentHost* host = nullptr;
};

/// The inbox of a reader that its writer feeds on the dataflow thread they share (wire_dataflow):
/// the writer copies each sample into a slot and notifies the reader's strand, which runs when
/// the running callback returns, on the same thread — no lock, no allocation once the slots have
/// grown to the samples, no hand-off. The reader swaps a slot's sample out to deliver it, so
/// what its callback reads is never written meanwhile, however much arrives. Keep last `depth`,
/// as the reader's QoS asks. A sample published from another thread (a component's slow side)
/// is queued under a lock instead, and wakes the thread.
class Inbox {
 public:
  Inbox(eprosima::fastdds::dds::TopicDataType& support, const detail::MessageOps& ops,
        std::size_t depth, ThreadLoop* loop, Strand& strand, Source& source);
  ~Inbox();
  Inbox(const Inbox&) = delete;
  Inbox& operator=(const Inbox&) = delete;
  void put(const void* sample, const SampleInfo& info);
  /// The next sample (valid until the next call), or null.
  const void* next(SampleInfo& info);

 private:
  eprosima::fastdds::dds::TopicDataType& support_;
  const detail::MessageOps& ops_;
  std::size_t depth_;
  ThreadLoop* loop_;  // null: the simulated clock's one thread
  Strand& strand_;
  Source& source_;
  std::vector<void*> slots_;
  void* delivered_;  // the sample being delivered, swapped out of its slot
  std::vector<SampleInfo> infos_;
  std::size_t head_ = 0, tail_ = 0;
  // From other threads.
  std::atomic<bool> foreign_pending_{false};
  std::mutex foreign_mutex_;
  std::deque<std::pair<void*, SampleInfo>> foreign_;
  void* foreign_taken_ = nullptr;
};

/// Wires the dataflow threads at start: each writer of a component on one feeds the readers of
/// the same topic on that thread through their inboxes, and the DDS session no longer does.
/// Under the simulated clock every component is on its one thread: every typed writer feeds its
/// typed readers so.
void wire_dataflow(Process::Impl& proc);

struct SubscriptionSource;

class ComponentHost final : public CallbackRunner {
 public:
  ComponentHost(Process::Impl& proc, const ResolvedComponent& rc)
      : proc_(proc),
        name_(rc.entry->full_name()),
        type_(rc.plugin->spec.type),
        ports_(rc.ports),
        priority_(rc.plugin->spec.priority),
        params_(rc.params),
        spec_(&rc.plugin->spec),
        graph_host_(rc.entry->host),
        dataflow_thread_(proc.options.clock == ClockKind::kWall ? rc.thread : std::string()),
        current_params_(rc.params),
        logger_(make_logger(name_)),
        strand_(proc.loop_for(rc)),
        context_(*this) {}

  ~ComponentHost() override {
    proc_.unwatch(*this);  // no more writer alarms to this host
    // Readers hold callbacks into the strand: the component and its sources go first.
    strand_.disable();
    if (slow_strand_) slow_strand_->disable();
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
                           std::string(topic) +
                           "' (declared: " + (declared.empty() ? "none" : declared) + ")");
  }

  Process::Impl& proc() { return proc_; }
  const std::string& name() const { return name_; }
  const std::string& type() const { return type_; }
  ThreadPriority priority() const { return priority_; }
  spdlog::logger& logger() { return *logger_; }
  Strand& strand() { return strand_; }
  /// The strand of the component's slow side (Context::subscribe_slow), made on first use:
  /// under the wall clock a thread of its own at normal priority.
  Strand& slow_strand();
  Strand* slow_strand_if_any() { return slow_strand_.get(); }
  /// The slow side's thread: deliveries until stopped.
  void slow_thread_loop();
  Component* component() { return component_.get(); }
  const std::map<std::string, ParamValue, std::less<>>& params() const { return params_; }
  const ComponentSpec& spec() const { return *spec_; }
  const std::vector<ResolvedPort>& ports() const { return ports_; }
  /// The graph's host it is placed on.
  const std::string& graph_host() const { return graph_host_; }
  /// The dataflow thread it shares (`thread: NAME`); empty if none.
  const std::string& dataflow_thread() const { return dataflow_thread_; }
  /// Topics beyond its ports that it reads or writes serialized (the recorder, the player, the
  /// live view), as it subscribes or publishes them; under counters_mutex.
  std::vector<std::pair<TopicInfo, bool /*output*/>> raw_ports;
  /// The parameters now in force: those launched with, and the changes the component took.
  ParamMap current_params() const {
    std::lock_guard<std::mutex> lock(params_mutex_);
    return current_params_;
  }
  void took_param(const std::string& name, const ParamValue& v) {
    std::lock_guard<std::mutex> lock(params_mutex_);
    current_params_[name] = v;
  }
  ParamChangeSource* param_changes = nullptr;  // when the component takes parameter changes
  NoticeSource* notices = nullptr;             // when the component hears the launch's notices

  struct CountingWriter : detail::Writer {
    CountingWriter(std::shared_ptr<DdsWriter> w, const ResolvedPort& p)
        : writer(std::move(w)), topic(p.topic), type(p.spec.type), qos(p.qos) {}
    bool write(const void* sample) override {
      const bool ok = writer->write(sample);
      (ok ? written : failed).fetch_add(1, std::memory_order_relaxed);
      return ok;
    }
    int matched_readers() const override { return writer->matched_readers(); }
    void feed_dataflow(const void* sample) override {
      if (dataflow.empty()) return;
      SampleInfo info;
      info.writer_id = dataflow_id;
      info.sequence = ++dataflow_sequence;
      info.source_time = nanoseconds(proc->now_ns());
      for (Inbox* inbox : dataflow) inbox->put(sample, info);
    }
    std::shared_ptr<DdsWriter> writer;
    std::string topic, type;
    QosProfile qos;
    std::atomic<std::uint64_t> written{0};
    std::atomic<std::uint64_t> failed{0};
    std::vector<Inbox*> dataflow;         // readers on its dataflow thread (wire_dataflow)
    std::uint64_t dataflow_id = 0;        // its writer's id, for their SampleInfo
    const Process::Impl* proc = nullptr;  // the clock of their source_time
    std::atomic<std::uint64_t> dataflow_sequence{0};
  };

  std::vector<std::unique_ptr<Source>> sources;
  std::vector<SubscriptionSource*> subscriptions;  // typed ones on its strand
  std::vector<std::shared_ptr<CountingWriter>> writers;
  std::vector<TimerSource*> timers;
  std::vector<FdSource*> fd_sources;   // own thread only
  AlarmSource* alarms = nullptr;       // when it reads or writes a single-writer topic
  TimerQueue<TimerSource> own_timers;  // own thread only
  std::vector<std::pair<std::string, std::shared_ptr<std::atomic<std::uint64_t>>>> counters;
  std::vector<std::pair<std::string, std::unique_ptr<Histogram>>> histograms;
  std::shared_ptr<LoopLog>
      loop_log;  // made by Context::loop_log(), drained with the deferred writes
  mutable std::mutex counters_mutex;  // sources, writers, counters and histograms may be created
                                      // while they are read

  /// Runs a callback of one of this component's sources: counts, errors, failure policy.
  void run(Source& source, CallbackRef callback) override;

  /// The loop of a thread of the runtime's that runs `members` (a component's own thread, or a
  /// dataflow thread they share): their timers, watched descriptors and deliveries, each
  /// member's callbacks as their inputs arrive, until stopped.
  static void thread_loop(const std::vector<ComponentHost*>& members);

  /// Takes a new source of callbacks: runs on this component's strand, under its policy.
  template <class S>
  S* adopt(std::unique_ptr<S> source) {
    return adopt(std::move(source), strand_);
  }
  template <class S>
  S* adopt(std::unique_ptr<S> source, Strand& strand) {
    S* s = source.get();
    s->runner = this;
    if constexpr (requires { s->host; }) s->host = this;
    if constexpr (requires { s->strand; }) s->strand = &strand;
    strand.add(s);
    std::lock_guard<std::mutex> lock(
        counters_mutex);  // a recorder subscribes while the process tells its counts
    sources.push_back(std::move(source));
    return s;
  }

  bool realtime = false;

 private:
  Process::Impl& proc_;
  std::string name_;
  std::string type_;
  std::vector<ResolvedPort> ports_;
  ThreadPriority priority_;
  std::map<std::string, ParamValue, std::less<>> params_;
  const ComponentSpec* spec_;
  std::string graph_host_;
  std::string dataflow_thread_;
  mutable std::mutex params_mutex_;
  ParamMap current_params_;
  std::shared_ptr<spdlog::logger> logger_;
  Strand strand_;
  std::unique_ptr<Strand> slow_strand_;
  Context context_;
  std::unique_ptr<Component> component_;
};

}  // namespace hubot
