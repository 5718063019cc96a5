// The component API: what a Hubot component declares (ports, parameters) and the one
// context through which it reaches the world (publishers, subscriptions, timers,
// parameters, logger, clock). Components never see DDS.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "hubot/core/histogram.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/qos.hpp"

namespace spdlog {
class logger;
}

namespace hubot {

// ---------------------------------------------------------------------------------------
// Declarations: listed by `hubot component describe` without running the component.

enum class PortDirection { kInput, kOutput };

enum class ParamType { kBool, kInt, kDouble, kString, kDoubleList, kStringList };
std::string_view param_type_name(ParamType t);

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                                std::vector<std::string>>;
/// A component's parameters by name, as the graph resolved them.
using ParamMap = std::map<std::string, ParamValue, std::less<>>;

/// How much an output port sends, for the bandwidth of the topics that cross between hosts
/// (`hubot graph check`): samples per second, or one per sample of an input, and bytes per sample.
struct PortRate {
  double hz = 0;          ///< samples per second (0 with `per_input`, or unknown)
  std::string per_input;  ///< or: one sample per sample of this input port (its default topic)
  double bytes = 0;       ///< typical serialized size of a sample; 0: the type's fixed part
};
/// A port's rate from its component's parameters (they arrive checked).
using PortRateFn = std::function<PortRate(const ParamMap&)>;

struct PortSpec {
  std::string topic;  ///< default topic name; graph files remap it
  std::string type;   ///< DDS type name, "hubot::msg::RobotState"
  PortDirection direction = PortDirection::kInput;
  std::string qos;        ///< QoS profile name ("sensor", "command", "latched", ...)
  bool optional = false;  ///< an input that may have no publisher in the graph
  std::string description;
  PortRateFn rate;  ///< outputs: declared with ComponentSpec::rate; empty: not declared
  /// Outputs: this component is the topic's one writer (ComponentSpec::sole_writer). Every
  /// reader of the topic in the graph then refuses another writer's samples, and a second
  /// writer is an alarm.
  bool sole_writer = false;
};

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  ParamValue default_value;
  std::string unit;           ///< "Hz", "m", "N", "mm" ...; empty if none
  std::optional<double> min;  ///< inclusive bounds for numbers (each element of lists)
  std::optional<double> max;
  std::vector<std::string> choices;  ///< allowed values of a string; empty = any
  std::string description;
  std::size_t size = 0;  ///< elements a list must have (a point, a rotation); 0 = any
  /// Set once for the whole graph, under this graph-level section (ComponentSpec::graph_section,
  /// `rig`), never by a component entry; empty: the component entry's own parameter.
  std::string section;
  /// `hubot param set` may change it while the graph runs (ComponentSpec::changeable); the
  /// component takes the new value in Context::on_parameter_change.
  bool changeable = false;
  /// A string naming a driver of this kind, `libhubot_<kind>_<value>.so`
  /// (hubot/runtime/catalog.hpp), whose own parameters the list parameter `<name>_params` sets
  /// ("key=value"); empty: none.
  std::string driver_kind;
};

/// The graph-level key naming the rig file (each arm's frame, the envelope): `rig: FILE`.
inline constexpr const char* kRigSection = "rig";

/// Inclusive range of a numeric parameter.
struct Range {
  std::optional<double> min;
  std::optional<double> max;
};

/// How an own thread is scheduled: control loops ask for real-time scheduling; slow work
/// (disk, learning) stays at normal priority so that it never starves them.
enum class ThreadPriority { kNormal, kRealtime };

/// What a component type is: built by its static `spec()`.
struct ComponentSpec {
  std::string type;
  std::string description;
  std::vector<PortSpec> ports;
  std::vector<ParamSpec> params;
  /// Runs all its callbacks on a thread of its own (control loops, slow I/O), so that
  /// neither slows the other components. Under the simulated clock everything runs on one thread.
  bool own_thread = false;
  /// Its own thread asks for SCHED_FIFO (control loops), unless HUBOT_REALTIME=0.
  ThreadPriority priority = ThreadPriority::kNormal;
  /// A component that reads graph topics its parameters choose, beyond its ports (the
  /// recorder): which ones, for the bandwidth across hosts. Empty: its ports only.
  std::function<bool(const ParamMap&, const std::string& topic)> reads_topics;
  /// A component that writes topics its parameters choose, beyond its ports (the player):
  /// which ones, for the permissions of a secured graph; nullopt when only the run knows
  /// (every topic of a recording).
  std::function<std::optional<std::vector<std::string>>(const ParamMap&)> writes_topics;

  ComponentSpec(std::string type_name, std::string what)
      : type(std::move(type_name)), description(std::move(what)) {}

  template <class T>
  ComponentSpec& input(Topic<T> t, std::string qos, std::string what) {
    return port(std::string(t.name), std::string(type_name_of<T>), PortDirection::kInput,
                std::move(qos), false, std::move(what));
  }
  template <class T>
  ComponentSpec& optional_input(Topic<T> t, std::string qos, std::string what) {
    return port(std::string(t.name), std::string(type_name_of<T>), PortDirection::kInput,
                std::move(qos), true, std::move(what));
  }
  template <class T>
  ComponentSpec& output(Topic<T> t, std::string qos, std::string what) {
    return port(std::string(t.name), std::string(type_name_of<T>), PortDirection::kOutput,
                std::move(qos), false, std::move(what));
  }
  ComponentSpec& port(std::string topic, std::string type_name, PortDirection dir, std::string qos,
                      bool optional, std::string what);
  /// Declares how much an output sends (see PortRate); the port must be declared before.
  template <class T>
  ComponentSpec& rate(Topic<T> t, PortRateFn f) {
    return port_rate(t.name, std::move(f));
  }
  ComponentSpec& port_rate(std::string_view topic, PortRateFn f);
  /// Declares this component the one writer of an output whose writer is safety-relevant (the
  /// arbiter's state, the masters' forces, the robot's state, the guiding path): the graph
  /// refuses a second writer, and every reader of it refuses an intruder's samples and alarms.
  template <class T>
  ComponentSpec& sole_writer(Topic<T> t) {
    return port_sole_writer(t.name);
  }
  ComponentSpec& port_sole_writer(std::string_view topic);

  ComponentSpec& param_bool(std::string name, bool def, std::string what);
  ComponentSpec& param_int(std::string name, std::int64_t def, std::string unit, Range range,
                           std::string what);
  ComponentSpec& param_double(std::string name, double def, std::string unit, Range range,
                              std::string what);
  ComponentSpec& param_string(std::string name, std::string def, std::string what,
                              std::vector<std::string> choices = {});
  /// A list of numbers; `size` (if not 0) is how many it must hold, checked with the graph.
  ComponentSpec& param_doubles(std::string name, std::vector<double> def, std::string unit,
                               Range range, std::string what, std::size_t size = 0);
  ComponentSpec& param_strings(std::string name, std::vector<std::string> def, std::string what);
  /// The last `count` parameters declared are the whole graph's: set once under the graph
  /// file's top-level map `section:`, never by a component entry, so that the components that
  /// share them cannot disagree (the rig's teleoperation geometry,
  /// hubot/execution/teleop_parameters.hpp). Every type that declares a section declares it
  /// alike: the graph check says so otherwise.
  ComponentSpec& graph_section(const std::string& section, std::size_t count);
  /// Calls `declaration(*this)`: parameters several components share, declared once where
  /// they belong (a library's template over the spec type).
  template <class F>
  ComponentSpec& declare(F&& declaration) {
    declaration(*this);
    return *this;
  }
  /// The rig: a component that maps between the arms' frames and the task frame or checks
  /// the envelope reads the rig file the graph names once (`rig: FILE`, hubot/core/rig_file.hpp),
  /// as its parameter `rig` (empty: the simulated Raven, hubot::default_rig()).
  ComponentSpec& rig();
  /// A driver the component loads by name (hubot/runtime/catalog.hpp): the string parameter
  /// `name` (which driver of `kind`) and the list `<name>_params` ("key=value", checked with the
  /// graph against the driver's own declaration).
  ComponentSpec& param_driver(std::string name, std::string kind, std::string def,
                              std::string what);
  /// The declared parameter `name` may be changed while the graph runs (`hubot param set`),
  /// checked as the graph file's value is; the component takes it in
  /// Context::on_parameter_change, which it must set.
  ComponentSpec& changeable(std::string_view name);
  ComponentSpec& reads_chosen_topics(
      std::function<bool(const ParamMap&, const std::string& topic)> f) {
    reads_topics = std::move(f);
    return *this;
  }
  ComponentSpec& writes_chosen_topics(
      std::function<std::optional<std::vector<std::string>>(const ParamMap&)> f) {
    writes_topics = std::move(f);
    return *this;
  }
  ComponentSpec& run_on_own_thread(ThreadPriority p = ThreadPriority::kNormal) {
    own_thread = true;
    priority = p;
    return *this;
  }

  const PortSpec* find_port(std::string_view topic) const;
  const ParamSpec* find_param(std::string_view name) const;
};

// ---------------------------------------------------------------------------------------
// Run time.

/// What the runtime knows about a delivered sample.
struct SampleInfo {
  std::chrono::nanoseconds source_time{0};   ///< when the writer wrote it (writer's clock)
  std::chrono::nanoseconds receive_time{0};  ///< graph clock when it was delivered
  std::uint64_t writer_id = 0;               ///< stable hash of the writer's identity
  std::uint64_t sequence = 0;                ///< the writer's sequence number (1, 2, ...)
};

/// A topic as the runtime knows it: from the launched graph, or discovered on the domain.
struct TopicInfo {
  std::string topic;
  std::string type;    ///< DDS type name
  QosProfile qos;      ///< what its writers offer (the graph's profile for graph topics)
  std::string writer;  ///< the component of the graph that writes it; empty if none does
};

/// The state of a single-writer topic (a command to the robot) that this component reads or
/// writes: who is obeyed and who is refused. Its readers take samples only from the writer the
/// graph names (the first to appear when the graph names none) and refuse every other.
struct WriterAlarm {
  std::string topic;
  std::string owner;                ///< identity of the writer obeyed; empty when none is
  std::vector<std::string> others;  ///< identities of the other writers; empty: all is well
  bool alarm() const { return !others.empty(); }
};

/// What the launch that runs this process says of another of the graph's processes on this
/// host (docs/deployment.md, "When a process dies"): it died and is being restarted, it runs
/// again, or it is down for good.
struct LaunchNotice {
  enum class Kind { kDied, kBack, kDown };
  Kind kind = Kind::kDied;
  std::string process;  ///< HOST/PROCESS
  std::string text;     ///< what happened and what the launch does, for the surgeon
};

/// Serialized samples (CDR with its 4-byte encapsulation header) of a topic of any type.
using RawDelivery = std::function<void(std::span<const std::uint8_t> payload, const SampleInfo&)>;

/// What a raw subscription can tell about itself.
class RawSubscription {
 public:
  virtual ~RawSubscription() = default;
  virtual const TopicInfo& topic() const = 0;
  /// Samples DDS reported lost (best-effort gaps, history overflow).
  virtual std::uint64_t lost_samples() const = 0;
  virtual int matched_writers() const = 0;
};

/// Publishes serialized samples on a topic of any type.
class RawPublisher {
 public:
  virtual ~RawPublisher() = default;
  virtual bool publish(std::span<const std::uint8_t> payload) = 0;
  virtual int subscribers() const = 0;
};

/// A named count of a component, shown in the launch summary under it (packets rejected by
/// reason, link drops...). Cheap to copy; add() and set() are lock-free and callable from
/// any thread.
class Counter {
 public:
  Counter() = default;
  explicit Counter(std::shared_ptr<std::atomic<std::uint64_t>> v) : value_(std::move(v)) {}
  void add(std::uint64_t n = 1) const {
    if (value_) value_->fetch_add(n, std::memory_order_relaxed);
  }
  void set(std::uint64_t v) const {
    if (value_) value_->store(v, std::memory_order_relaxed);
  }
  std::uint64_t value() const { return value_ ? value_->load(std::memory_order_relaxed) : 0; }

 private:
  std::shared_ptr<std::atomic<std::uint64_t>> value_;
};

namespace detail {
struct TriggerTarget;
}

/// Runs a callback of its component on the component's strand when notified, from any thread
/// or any other component's callback: the way to hand the component an event that is neither
/// a sample nor a timer (a datagram on an in-process link). Under the simulated clock the
/// callback runs inside notify() when the component is idle, or as soon as its running
/// callback returns, so runs stay deterministic. Valid while its component lives.
class Trigger {
 public:
  Trigger() = default;
  explicit Trigger(detail::TriggerTarget* t) : target_(t) {}
  void notify() const;

 private:
  detail::TriggerTarget* target_ = nullptr;
};

namespace detail {
/// Type-erased writer implemented by the runtime.
class Writer {
 public:
  virtual ~Writer() = default;
  /// `sample` points to the message class of the port's type.
  virtual bool write(const void* sample) = 0;
  virtual int matched_readers() const = 0;
  /// Hands the sample to the readers on the publisher's own dataflow thread, at once and
  /// before any other reader has it (Publisher::publish): no lock, no allocation.
  virtual void feed_dataflow(const void* /*sample*/) {}
};
/// A message type's copy and swap, type-erased (the inbox of a typed reader on a dataflow
/// thread: the writer copies into a slot, the reader swaps it out to deliver it).
struct MessageOps {
  void (*copy)(void* to, const void* from);
  void (*swap)(void* a, void* b);
};
template <class T>
inline constexpr MessageOps message_ops{
    [](void* to, const void* from) { *static_cast<T*>(to) = *static_cast<const T*>(from); },
    [](void* a, void* b) {
      using std::swap;
      swap(*static_cast<T*>(a), *static_cast<T*>(b));
    }};
using Delivery = std::function<void(const void* sample, const SampleInfo&)>;
}  // namespace detail

namespace detail {
/// Samples a ring-backed publisher has queued, written to DDS by the runtime's publishing thread.
class Deferred {
 public:
  virtual ~Deferred() = default;
  /// Publishing thread: writes every queued sample, oldest first.
  virtual void drain() = 0;
};
/// Wakes the publishing thread: no lock, no allocation, no system call when it is awake.
struct DeferredWake {
  std::atomic<std::uint32_t> pending{0};
  void wake() {
    if (pending.exchange(1, std::memory_order_acq_rel) == 0) pending.notify_one();
  }
};
}  // namespace detail

/// Publishes samples of one output port. Cheap to copy.
///
/// The outputs of a real-time component (ThreadPriority::kRealtime) on the wall clock are
/// ring-backed, so that its control loop neither allocates nor blocks in DDS (ros2_control's
/// RealtimePublisher, without its lock): publish() copies the sample into a preallocated ring
/// and a thread of the runtime writes it to DDS. A full ring drops the sample and counts it
/// ("<port> dropped"); publish() then returns false. A copy reuses the slot's memory, so a
/// sample with strings or sequences allocates only while a slot first grows to its size.
/// Otherwise (and always under the simulated clock, so runs stay deterministic) publish()
/// writes at once and returns false if DDS refused the sample.
template <class T>
class Publisher {
  struct Ring final : detail::Deferred {
    Ring(std::shared_ptr<detail::Writer> w, std::size_t n, detail::DeferredWake* k, Counter d)
        : writer(std::move(w)), slots(n), wake(k), dropped(std::move(d)) {}
    bool push(const T& sample) {
      const std::size_t t = tail.load(std::memory_order_relaxed);
      if (t - head.load(std::memory_order_acquire) == slots.size()) {
        dropped.add();
        return false;
      }
      slots[t % slots.size()] = sample;
      tail.store(t + 1, std::memory_order_release);
      wake->wake();
      return true;
    }
    void drain() override {
      std::size_t h = head.load(std::memory_order_relaxed);
      const std::size_t t = tail.load(std::memory_order_acquire);
      for (; h != t; ++h) {
        writer->write(&slots[h % slots.size()]);
        head.store(h + 1, std::memory_order_release);
      }
    }
    std::shared_ptr<detail::Writer> writer;
    std::vector<T> slots;
    std::atomic<std::size_t> head{0}, tail{0};
    detail::DeferredWake* wake;
    Counter dropped;
  };

 public:
  Publisher() = default;
  bool publish(const T& sample) const {
    if (!writer_) return false;
    writer_->feed_dataflow(&sample);
    if (ring_) return ring_->push(sample);
    return writer_->write(&sample);
  }
  int subscribers() const { return writer_ ? writer_->matched_readers() : 0; }
  explicit operator bool() const { return static_cast<bool>(writer_); }
  /// Makes room in every slot of the ring before anything runs: `shape(T&)` reserves a
  /// sample's strings and sequences, so that no copy into a slot allocates later (a sample
  /// no larger than the room). Nothing to do without a ring.
  template <class F>
  void reserve_slots(F&& shape) {
    if (ring_)
      for (auto& slot : ring_->slots) shape(slot);
  }

 private:
  friend class Context;
  Publisher(std::shared_ptr<detail::Writer> w, std::shared_ptr<Ring> r)
      : writer_(std::move(w)), ring_(std::move(r)) {}
  std::shared_ptr<detail::Writer> writer_;
  std::shared_ptr<Ring> ring_;
};

class ComponentHost;  // the runtime's side of a context
class LoopLog;

/// A component's window on the world. Valid for the component's whole life.
class Context {
 public:
  explicit Context(ComponentHost& host) : host_(host) {}
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  /// Instance name from the graph file.
  const std::string& name() const;
  spdlog::logger& log() const;
  /// The log of a control loop's cycle (hubot/runtime/loop_log.hpp): no allocation, no lock. Made
  /// on the first call, in the constructor or on_start; from the component's own callbacks only
  /// (not its slow side, which uses log()).
  LoopLog& loop_log();
  /// Graph clock: Unix time under the wall clock, time since start under the simulated clock.
  std::chrono::nanoseconds now() const;
  /// A clock that never jumps, for how long ago something arrived (freshness, timeouts): the
  /// graph clock when simulated, the steady clock otherwise. A step of the system clock (NTP,
  /// a hand set) then never makes a stale input look fresh, or a fresh one stale. Stamps, and
  /// ages of stamps set on another host, stay on now().
  std::chrono::nanoseconds steady_now() const;
  bool simulated_clock() const;

  /// A publisher on a declared output port (by its default topic name). `ring`: the depth of
  /// its ring (see Publisher); 0 gives a real-time component's outputs a ring of
  /// kRealtimeRingDepth and every other component's none.
  template <class T>
  Publisher<T> publisher(Topic<T> port, std::size_t ring = 0) {
    auto w = make_writer(port.name, type_name_of<T>);
    const std::size_t depth = ring != 0 ? ring : (realtime() ? kRealtimeRingDepth : 0);
    if (depth == 0 || simulated_clock()) return Publisher<T>(std::move(w), nullptr);
    auto r = std::make_shared<typename Publisher<T>::Ring>(
        w, depth, &deferred_wake(), counter(std::string(port.name) + " dropped"));
    add_deferred(r);
    return Publisher<T>(std::move(w), std::move(r));
  }
  /// The ring of a real-time component's outputs: 64 samples, 64 ms of a 1 kHz loop.
  static constexpr std::size_t kRealtimeRingDepth = 64;
  /// This component was declared real-time (run_on_own_thread(ThreadPriority::kRealtime)).
  bool realtime() const;

  /// Calls `callback(const T&)` or `callback(const T&, const SampleInfo&)` for each sample
  /// on a declared input port. Callbacks of one component never run concurrently.
  template <class T, class F>
  void subscribe(Topic<T> port, F&& callback) {
    if constexpr (std::is_invocable_v<F&, const T&, const SampleInfo&>) {
      make_reader(
          port.name, type_name_of<T>,
          [cb = std::forward<F>(callback)](const void* s, const SampleInfo& i) mutable {
            cb(*static_cast<const T*>(s), i);
          },
          false, &detail::message_ops<T>);
    } else {
      static_assert(std::is_invocable_v<F&, const T&>,
                    "callback must take (const T&) or (const T&, const SampleInfo&)");
      make_reader(
          port.name, type_name_of<T>,
          [cb = std::forward<F>(callback)](const void* s, const SampleInfo&) mutable {
            cb(*static_cast<const T*>(s));
          },
          false, &detail::message_ops<T>);
    }
  }

  /// Slow work, off the control thread: like subscribe(), but `callback` runs on the
  /// component's slow side — under the wall clock a thread of its own at normal priority,
  /// named "<component> slow" — one callback at a time, and at the same time as the
  /// component's other callbacks. What it makes reaches them through a Mailbox
  /// (hubot/core/mailbox.hpp), which needs no lock. For inputs whose handling allocates (a path to
  /// re-anchor, a model to load) in a real-time component. Under the simulated clock the
  /// callback runs at once on the delivering thread, so runs stay deterministic. Made in the
  /// constructor or on_start.
  template <class T, class F>
  void subscribe_slow(Topic<T> port, F&& callback) {
    static_assert(std::is_invocable_v<F&, const T&>, "callback must take (const T&)");
    make_reader(
        port.name, type_name_of<T>,
        [cb = std::forward<F>(callback)](const void* s, const SampleInfo&) mutable {
          cb(*static_cast<const T*>(s));
        },
        true);
  }

  /// Calls `callback` every `period` (graph clock), first after one period. Statistics of
  /// its period (lateness, overruns) appear in the launch summary under `name`.
  void timer(std::chrono::nanoseconds period, std::function<void()> callback,
             std::string name = "timer");

  /// Calls `callback` on the strand whenever the writers of a single-writer topic this
  /// component reads or writes change: a second writer appears (an alarm) or goes.
  void on_writer_alarm(std::function<void(const WriterAlarm&)> callback);

  /// Calls `callback` on the strand when the launch says another process of the graph on this
  /// host died, runs again or is down (LaunchNotice). Only a process that a launch supervises
  /// (more than one process, or a restart policy) hears any. Set in the constructor or on_start.
  void on_launch_notice(std::function<void(const LaunchNotice&)> callback);

  /// Calls `callback(name, value)` on the strand when `hubot param set` changes a parameter
  /// the spec declares changeable; the value is already checked against its type and range.
  /// It returns an empty string to take the value, or the reason it refuses it. Keep it short:
  /// it runs between the component's other callbacks. Set in the constructor or on_start.
  /// (param() keeps giving the value the graph was launched with.)
  void on_parameter_change(
      std::function<std::string(const std::string& name, const ParamValue& value)> callback);
  /// A callback on this component's strand that anything may set off (see Trigger).
  Trigger trigger(std::function<void()> callback, std::string name = "trigger");

  /// Calls `callback` on the component's own thread whenever `fd` is readable (level
  /// triggered: read until it would block). Wall clock and own thread only; the component
  /// keeps `fd` open for its whole life. Created in the constructor or on_start.
  void on_readable(int fd, std::function<void()> callback, std::string name = "readable");

  /// Durations shown under this component in the launch summary (count, p50, p99, max), by
  /// name; 1 µs bins up to `range`. Valid for the component's life; add() from any thread.
  Histogram& histogram(const std::string& name,
                       std::chrono::microseconds range = std::chrono::milliseconds(20));

  /// A count shown under this component in the launch summary, by name (the same name gives
  /// the same counter).
  Counter counter(const std::string& name);

  /// The value of a declared parameter, already checked against its type and range.
  template <class T>
  T param(std::string_view name) const {
    const ParamValue& v = param_value(name);
    if (const T* p = std::get_if<T>(&v)) return *p;
    throw std::logic_error("parameter '" + std::string(name) + "' of component '" + this->name() +
                           "' is read with the wrong C++ type");
  }

  /// Ends the launch cleanly (a simulated trial is over, a replay has finished...).
  void request_shutdown(const std::string& reason);
  /// Marks the launch failed (exit status 1) without stopping it: for what is found at the
  /// end, like a recorder that lost samples.
  void report_failure(const std::string& what);

  // For components that handle topics of any type (recorder, player): topics outside the
  // declared ports, as serialized payloads.

  /// The topics of the launched graph and, under the wall clock, those that other
  /// participants on the domain write.
  std::vector<TopicInfo> topics() const;
  /// The graph file this process was launched from, and its text (empty without one).
  const std::string& graph_file() const;
  const std::string& graph_text() const;
  /// Every component's parameters in the launched graph, "<component>.<parameter>" to its
  /// typed value as the graph resolved it (read-only; empty for a tool run alone).
  const std::vector<std::pair<std::string, ParamValue>>& graph_parameters() const;
  /// Subscribes to `topic` as serialized payloads. Callable from the constructor, on_start
  /// and the component's own callbacks; deliveries run on the component's strand like every
  /// other callback.
  std::shared_ptr<const RawSubscription> subscribe_raw(const TopicInfo& topic,
                                                       RawDelivery callback);
  std::shared_ptr<RawPublisher> publisher_raw(const TopicInfo& topic);

 private:
  std::shared_ptr<detail::Writer> make_writer(std::string_view port, std::string_view type);
  detail::DeferredWake& deferred_wake();
  void add_deferred(std::shared_ptr<detail::Deferred> queue);
  /// `ops`: the type's copy and swap, for the inbox of a reader its writer feeds on their
  /// shared dataflow thread (null: slow subscriptions, which are never on it).
  void make_reader(std::string_view port, std::string_view type, detail::Delivery delivery,
                   bool slow = false, const detail::MessageOps* ops = nullptr);
  const ParamValue& param_value(std::string_view name) const;

  ComponentHost& host_;
};

/// Base of every component. The constructor (taking a Context&) creates the ports and
/// timers; nothing is delivered before every component of the process is constructed.
class Component {
 public:
  virtual ~Component() = default;
  /// After every component of the process is constructed, before any callback.
  virtual void on_start() {}
  /// After the last callback, before destruction: flush, print a summary.
  virtual void on_stop() {}
};

// ---------------------------------------------------------------------------------------
// Registration: one macro per plugin library.

inline constexpr int kComponentAbiVersion = 2;  // 2: dataflow threads (Writer::feed_dataflow)

struct ComponentFactory {
  int abi_version;
  ComponentSpec (*spec)();
  std::unique_ptr<Component> (*create)(Context&);
};

}  // namespace hubot

#define HUBOT_COMPONENT_EXPORT extern "C" __attribute__((visibility("default")))

/// Registers `Class` (with `static hubot::ComponentSpec spec()` and a constructor taking
/// `hubot::Context&`) as the component of this shared library.
#define HUBOT_REGISTER_COMPONENT(Class)                                               \
  HUBOT_COMPONENT_EXPORT const ::hubot::ComponentFactory* hubot_component_factory() { \
    static const ::hubot::ComponentFactory factory{                                   \
        ::hubot::kComponentAbiVersion, &Class::spec,                                  \
        [](::hubot::Context& ctx) -> std::unique_ptr<::hubot::Component> {            \
          return std::make_unique<Class>(ctx);                                        \
        }};                                                                           \
    return &factory;                                                                  \
  }
