// Component tests with fake publishers: load registered components in-process on an
// isolated DDS domain under the simulated clock, feed their inputs (with faults: drop,
// delay, duplicate, NaN or out-of-range values), step time, read what they publish.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hubot/runtime/component.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/graph.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot::testing {

using namespace std::chrono_literals;

/// A DDS domain no other process on this machine uses while this process lives.
int isolated_domain();

/// Whether this process's control-loop threads get SCHED_FIFO (the permission is there and
/// HUBOT_REALTIME is not 0): what a test of their scheduling may expect.
bool realtime_scheduling_allowed();

namespace detail {
/// Serialized form of a typed sample, and the way back (through the type support).
std::vector<std::uint8_t> serialize(const std::string& type, const void* sample);
/// Replaces the value at `path` ("arms[0].tip.position.x") in a serialized sample.
std::vector<std::uint8_t> with_field(const std::string& type, const std::vector<std::uint8_t>& cdr,
                                     const std::string& path, const std::string& yaml_scalar);
}  // namespace detail

class Harness;

/// Publishes samples of T into the graph, with faults armed for the next samples.
template <class T>
class FakePublisher {
 public:
  /// Publishes now (or after the armed delay), subject to the armed faults.
  void publish(const T& sample) {
    ++offered_;
    if (drop_ > 0) {
      --drop_;
      ++dropped_;
      return;
    }
    auto bytes = detail::serialize(type_, &sample);
    if (!field_path_.empty()) {
      bytes = detail::with_field(type_, bytes, field_path_, field_value_);
      if (--field_count_ <= 0) field_path_.clear();
    }
    if (lose_ > 0) {
      --lose_;
      ++lost_;
      writer_->write_raw_lost(bytes);
      return;
    }
    const int copies = 1 + (duplicate_ > 0 ? 1 : 0);
    if (duplicate_ > 0) --duplicate_;
    for (int i = 0; i < copies; ++i) send(bytes);
  }
  /// The next `n` samples are written but lost on the way: readers see a gap in the
  /// writer's sequence numbers (drop_next never writes them).
  FakePublisher& lose_next(int n = 1) {
    lose_ += n;
    return *this;
  }
  std::uint64_t lost() const { return lost_; }
  /// The next `n` samples are lost.
  FakePublisher& drop_next(int n = 1) {
    drop_ += n;
    return *this;
  }
  /// The next `n` samples arrive twice.
  FakePublisher& duplicate_next(int n = 1) {
    duplicate_ += n;
    return *this;
  }
  /// Every sample from now on arrives `d` later (simulated clock).
  FakePublisher& delay(std::chrono::nanoseconds d) {
    delay_ = d;
    return *this;
  }
  /// In the next `n` samples, the field at `path` is set to `yaml_scalar` (".nan", "1e9").
  FakePublisher& set_field_next(const std::string& path, const std::string& yaml_scalar,
                                int n = 1) {
    field_path_ = path;
    field_value_ = yaml_scalar;
    field_count_ = n;
    return *this;
  }
  FakePublisher& nan_next(const std::string& path, int n = 1) {
    return set_field_next(path, ".nan", n);
  }

  std::uint64_t offered() const { return offered_; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t sent() const { return sent_; }

 private:
  friend class Harness;
  FakePublisher(Process& p, std::shared_ptr<DdsWriter> w, std::string type)
      : process_(&p), writer_(std::move(w)), type_(std::move(type)) {}
  void send(const std::vector<std::uint8_t>& bytes) {
    if (delay_.count() > 0) {
      auto w = writer_;
      process_->at(process_->now() + delay_, [w, bytes] { w->write_raw(bytes); });
    } else {
      writer_->write_raw(bytes);
    }
    ++sent_;
  }

  Process* process_;
  std::shared_ptr<DdsWriter> writer_;
  std::string type_;
  int drop_ = 0;
  int lose_ = 0;
  std::uint64_t lost_ = 0;
  int duplicate_ = 0;
  std::chrono::nanoseconds delay_{0};
  std::string field_path_;
  std::string field_value_;
  int field_count_ = 0;
  std::uint64_t offered_ = 0, dropped_ = 0, sent_ = 0;
};

/// Everything published on one topic, with receive times.
template <class T>
class Probe {
 public:
  const std::deque<T>& samples() const { return samples_; }
  const std::deque<SampleInfo>& infos() const { return infos_; }
  std::size_t count() const { return samples_.size(); }
  bool empty() const { return samples_.empty(); }
  const T& last() const { return samples_.back(); }
  void clear() {
    samples_.clear();
    infos_.clear();
  }

 private:
  friend class Harness;
  void drain() {
    T s;
    SampleInfo info;
    while (reader_->take(&s, info)) {
      info.receive_time = process_->now();
      samples_.push_back(s);
      infos_.push_back(info);
    }
  }
  Process* process_ = nullptr;
  std::unique_ptr<DdsReader> reader_;
  std::deque<T> samples_;
  std::deque<SampleInfo> infos_;
};

class Harness {
 public:
  /// One component of `type` named `name`, with parameters given as a YAML map.
  /// Its inputs are declared external, so the fake publishers feed them.
  explicit Harness(const std::string& type, const std::string& params_yaml = "{}",
                   const std::string& name = "under_test");
  /// The same on the wall clock: own threads, real time, real-time publishers queueing, for
  /// what only the running threads show (a control loop that must not allocate). advance()
  /// then runs for `dt` of real time; probes need the simulated clock.
  static std::unique_ptr<Harness> on_wall_clock(const std::string& type,
                                                const std::string& params_yaml = "{}",
                                                const std::string& name = "under_test");
  /// A whole graph (its clock is forced to the simulated one).
  static std::unique_ptr<Harness> from_graph(const std::string& graph_yaml);

  ~Harness();

  template <class T>
  FakePublisher<T> publisher(const std::string& topic) {
    const std::string type(type_name_of<T>);
    return FakePublisher<T>(*process_, make_writer(topic, type), type);
  }
  /// A writer on any topic of the graph (one a component reads or writes) that announces
  /// `identity`, as another program on the domain would: a second writer of a command topic.
  template <class T>
  FakePublisher<T> foreign_publisher(const std::string& topic, const std::string& identity) {
    const std::string type(type_name_of<T>);
    return FakePublisher<T>(*process_, make_foreign_writer(topic, type, identity), type);
  }
  template <class T>
  Probe<T>& probe(const std::string& topic) {
    if (!process_->simulated()) throw std::logic_error("Harness: probes need the simulated clock");
    auto p = std::make_shared<Probe<T>>();
    p->process_ = process_.get();
    Probe<T>* raw = p.get();
    p->reader_ = make_reader(topic, std::string(type_name_of<T>), [raw] { raw->drain(); });
    keep_.push_back(p);
    return *raw;
  }

  /// Starts the components (once), then advances the simulated clock by `dt` (on the wall
  /// clock: lets them run for `dt`).
  void advance(std::chrono::nanoseconds dt);
  std::chrono::nanoseconds now() const;
  Process& process() { return *process_; }
  /// `hubot param set` on a component of the graph: starts the components if needed and
  /// returns the outcome, once the component has taken the value or refused it.
  ParameterChange set_parameter(const std::string& name, const std::string& yaml_value,
                                const std::string& component = "under_test");
  /// Exceptions thrown by component callbacks, by name.
  std::vector<std::string> failures() const { return process_->failures(); }
  const CheckedGraph& graph() const { return graph_; }

 private:
  Harness() = default;
  void load(const std::string& graph_yaml, ClockKind clock = ClockKind::kSimulated);
  static std::string single_component_graph(const Catalog& catalog, const std::string& type,
                                            const std::string& params_yaml,
                                            const std::string& name);
  std::shared_ptr<DdsWriter> make_writer(const std::string& topic, const std::string& type);
  std::shared_ptr<DdsWriter> make_foreign_writer(const std::string& topic, const std::string& type,
                                                 const std::string& identity);
  std::unique_ptr<DdsReader> make_reader(const std::string& topic, const std::string& type,
                                         std::function<void()> on_data);
  const ResolvedPort* find_port(const std::string& topic, PortDirection dir) const;

  std::unique_ptr<Catalog> catalog_;
  CheckedGraph graph_;
  std::unique_ptr<Process> process_;
  std::vector<std::shared_ptr<void>> keep_;
};

}  // namespace hubot::testing
