// The Context: a component's one handle on the runtime (ports, timers, triggers, counters,
// parameters), and the sources of callbacks it creates.
#include <algorithm>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "clock_skew.hpp"
#include "host.hpp"

namespace hubot {

namespace {

/// Another host's clock, from the samples of a wall-clock graph (clock_skew.hpp): one warning per
/// process, naming the topic, the size and the remedy.
void check_clock(detail::ClockSkewProbe& probe, Process::Impl& proc, ComponentHost* host,
                 const std::string& topic, const SampleInfo& info) {
  if (proc.options.clock != ClockKind::kWall) return;
  const auto skew = probe.add(info.writer_id, (info.receive_time - info.source_time).count());
  if (!skew || proc.clock_skew_said.exchange(true) || !host) return;
  const double ms = static_cast<double>(*skew) * 1e-6;
  host->logger().warn(
      "clock: the samples of '{}' arrive {:.0f} ms {} their writer stamped them: its host's clock "
      "is {} this one's by {} that "
      "(stamps, freshness across hosts and hand-eye pairing need the clocks within 20 ms: "
      "synchronise them, docs/deployment.md, \"Clocks\")",
      topic, std::abs(ms), ms < 0 ? "before" : "after", ms < 0 ? "ahead of" : "behind",
      ms < 0 ? "at least" : "up to");
}

}  // namespace

struct SubscriptionSource : Source {
  SubscriptionSource(std::string n, detail::Delivery d, const TypeInfo* t, Process::Impl& proc)
      : Source(std::move(n)),
        delivery(std::move(d)),
        support(t->create_support()),
        sample(support->createData()),
        process_(proc) {}
  ~SubscriptionSource() override {
    reader.reset();  // no more listener calls
    inbox.reset();
    support->deleteData(sample);
  }

  void process() override {
    pending.store(0, std::memory_order_release);
    if (!ready.load(std::memory_order_acquire)) return;  // its reader is being made
    SampleInfo info;
    if (inbox)
      while (const void* s = inbox->next(info)) deliver(s, info, false);
    while (reader->take(sample, info)) deliver(sample, info, true);
  }
  void deliver(const void* s, SampleInfo& info, bool from_afar) {
    if (guard && !guard->accepts(info.writer_id)) {
      refused.add();
      guard->refused(info.writer_id, host->logger());
      return;
    }
    info.receive_time = nanoseconds(process_.now_ns());
    if (from_afar) check_clock(clock_, process_, host, topic, info);
    run_callback([&] { delivery(s, info); });
  }

  detail::ClockSkewProbe clock_;
  std::string topic, type;
  QosProfile qos;
  const detail::MessageOps* ops = nullptr;  // the type's copy (a dataflow inbox)

  detail::Delivery delivery;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support;
  void* sample;
  WriterGuard* guard = nullptr;  // a single-writer topic: samples of other writers are refused
  Counter refused;
  std::unique_ptr<DdsReader> reader;
  std::atomic<bool> ready{false};  // `reader` is set
  std::unique_ptr<Inbox> inbox;    // fed by writers on its dataflow thread
  Strand* strand = nullptr;
  ComponentHost* host = nullptr;
  Process::Impl& process_;
};

Inbox::Inbox(eprosima::fastdds::dds::TopicDataType& support, const detail::MessageOps& ops,
             std::size_t depth, ThreadLoop* loop, Strand& strand, Source& source)
    : support_(support),
      ops_(ops),
      depth_(depth),
      loop_(loop),
      strand_(strand),
      source_(source),
      slots_(depth),
      delivered_(support.createData()),
      infos_(depth) {
  for (auto& s : slots_) s = support_.createData();
}

Inbox::~Inbox() {
  for (void* s : slots_) support_.deleteData(s);
  support_.deleteData(delivered_);
  for (auto& [s, info] : foreign_) support_.deleteData(s);
  if (foreign_taken_) support_.deleteData(foreign_taken_);
}

void Inbox::put(const void* sample, const SampleInfo& info) {
  if (loop_ && !loop_->on_this_thread()) {
    void* copy = support_.createData();
    ops_.copy(copy, sample);
    {
      std::lock_guard<std::mutex> lock(foreign_mutex_);
      foreign_.emplace_back(copy, info);
      if (foreign_.size() > depth_) {
        support_.deleteData(foreign_.front().first);
        foreign_.pop_front();
      }
    }
    foreign_pending_.store(true, std::memory_order_release);
    strand_.notify(&source_);
    return;
  }
  if (tail_ - head_ == depth_) ++head_;  // keep last: the oldest goes
  const std::size_t i = tail_ % depth_;
  ops_.copy(slots_[i], sample);
  infos_[i] = info;
  ++tail_;
  strand_.notify(&source_);
}

const void* Inbox::next(SampleInfo& info) {
  if (head_ != tail_) {
    const std::size_t i = head_++ % depth_;
    ops_.swap(delivered_, slots_[i]);  // the slot keeps the old sample's memory
    info = infos_[i];
    return delivered_;
  }
  if (!foreign_pending_.load(std::memory_order_acquire)) return nullptr;
  std::lock_guard<std::mutex> lock(foreign_mutex_);
  if (foreign_taken_) support_.deleteData(foreign_taken_);
  foreign_taken_ = nullptr;
  if (foreign_.empty()) {
    foreign_pending_.store(false, std::memory_order_release);
    return nullptr;
  }
  std::tie(foreign_taken_, info) = foreign_.front();
  foreign_.pop_front();
  return foreign_taken_;
}

void wire_dataflow(Process::Impl& proc) {
  const bool sim = proc.options.clock == ClockKind::kSimulated;
  for (const auto& writing : proc.hosts) {
    ThreadLoop* loop = writing->strand().loop();
    if (!loop && !sim) continue;
    for (const auto& w : writing->writers)
      for (const auto& reading : proc.hosts) {
        if (reading->strand().loop() != loop) continue;
        for (SubscriptionSource* s : reading->subscriptions) {
          // Keep-last readers only: a keep-all one keeps every sample the bus's way.
          if (s->topic != w->topic || s->type != w->type || !s->ops ||
              s->qos.history != QosProfile::History::kKeepLast ||
              qos_incompatibility(w->qos, s->qos))
            continue;
          if (!proc.session->bypass(*w->writer, *s->reader)) return;  // no in-process bus
          if (!s->inbox)
            s->inbox = std::make_unique<Inbox>(*s->support, *s->ops,
                                               static_cast<std::size_t>(std::max(1, s->qos.depth)),
                                               loop, reading->strand(), *s);
          w->dataflow.push_back(s->inbox.get());
          w->dataflow_id = w->writer->id();
          w->proc = &proc;
        }
      }
  }
}

namespace {

struct RawSubscriptionSource : Source, RawSubscription {
  RawSubscriptionSource(TopicInfo t, RawDelivery d, Process::Impl& proc)
      : Source("subscription " + t.topic),
        info_(std::move(t)),
        delivery(std::move(d)),
        process_(proc) {}
  ~RawSubscriptionSource() override { reader.reset(); }

  void process() override {
    pending.store(0, std::memory_order_release);
    if (!ready.load(std::memory_order_acquire)) return;  // its reader is being made
    SampleInfo info;
    while (reader->take_raw(payload, info)) {
      info.receive_time = nanoseconds(process_.now_ns());
      check_clock(clock_, process_, host, info_.topic, info);
      run_callback([&] { delivery(payload, info); });
    }
  }
  detail::ClockSkewProbe clock_;
  const TopicInfo& topic() const override { return info_; }
  std::uint64_t lost_samples() const override { return reader->lost_samples(); }
  int matched_writers() const override { return reader->matched_writers(); }

  TopicInfo info_;
  RawDelivery delivery;
  std::vector<std::uint8_t> payload;
  std::unique_ptr<DdsReader> reader;
  std::atomic<bool> ready{false};  // `reader` is set
  Strand* strand = nullptr;
  ComponentHost* host = nullptr;
  Process::Impl& process_;
};

struct RawWriter : RawPublisher {
  explicit RawWriter(std::shared_ptr<DdsWriter> w) : writer(std::move(w)) {}
  bool publish(std::span<const std::uint8_t> p) override { return writer->write_raw(p); }
  int subscribers() const override { return writer->matched_readers(); }
  std::shared_ptr<DdsWriter> writer;
};

}  // namespace

const std::string& Context::name() const { return host_.name(); }
spdlog::logger& Context::log() const { return host_.logger(); }
nanoseconds Context::now() const { return nanoseconds(host_.proc().now_ns()); }
nanoseconds Context::steady_now() const {
  if (simulated_clock()) return now();
  return std::chrono::duration_cast<nanoseconds>(
      std::chrono::steady_clock::now().time_since_epoch());
}
bool Context::simulated_clock() const {
  return host_.proc().options.clock == ClockKind::kSimulated;
}

std::shared_ptr<detail::Writer> Context::make_writer(std::string_view port_topic,
                                                     std::string_view type) {
  const ResolvedPort& p = host_.port(port_topic, PortDirection::kOutput, type);
  auto& proc = host_.proc();
  if (p.qos.single_writer) proc.guard(p.topic, host_);  // then the writer's creation updates it
  auto w = proc.session->create_writer(p.topic, p.spec.type, p.qos,
                                       writer_identity(proc.graph_name(), host_.name()));
  auto counting = std::make_shared<ComponentHost::CountingWriter>(std::move(w), p);
  {
    std::lock_guard<std::mutex> lock(host_.counters_mutex);
    host_.writers.push_back(counting);
  }
  return counting;
}

void Context::make_reader(std::string_view port_topic, std::string_view type,
                          detail::Delivery delivery, bool slow, const detail::MessageOps* ops) {
  const ResolvedPort& p = host_.port(port_topic, PortDirection::kInput, type);
  const TypeInfo* info = find_type(p.spec.type);
  if (!info) throw std::logic_error("type " + p.spec.type + " is not registered");
  if (slow && host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': slow subscriptions are made in the constructor or on_start");
  Strand* strand = slow ? &host_.slow_strand() : &host_.strand();
  SubscriptionSource* s = host_.adopt(std::make_unique<SubscriptionSource>(
                                          (slow ? "slow subscription " : "subscription ") + p.topic,
                                          std::move(delivery), info, host_.proc()),
                                      *strand);
  s->topic = p.topic;
  s->type = p.spec.type;
  s->qos = p.qos;
  if (!slow) {
    s->ops = ops;
    std::lock_guard<std::mutex> lock(host_.counters_mutex);
    host_.subscriptions.push_back(s);
  }
  if (p.qos.single_writer) {
    s->guard = &host_.proc().guard(p.topic, host_);
    s->refused = counter(p.topic + " refused (not its writer)");
  }
  s->reader = host_.proc().session->create_reader(p.topic, p.spec.type, p.qos,
                                                  [strand, s] { strand->notify(s); });
  // What arrived while the reader was made (a latched sample) is taken now.
  s->ready.store(true, std::memory_order_release);
  strand->notify(s);
}

void Context::on_writer_alarm(std::function<void(const WriterAlarm&)> callback) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': on_writer_alarm is set in the constructor or on_start");
  if (!host_.alarms)
    throw std::logic_error("component '" + host_.name() +
                           "' asks for writer alarms but reads or writes no single-writer topic "
                           "(create its port first)");
  host_.alarms->callback = std::move(callback);
}

void Context::timer(nanoseconds period, std::function<void()> callback, std::string name) {
  if (period.count() <= 0)
    throw std::invalid_argument("component '" + host_.name() + "': timer '" + name +
                                "' needs a positive period");
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': timers are created in the constructor or on_start");
  host_.timers.push_back(host_.adopt(std::make_unique<TimerSource>(
      "timer " + name, period.count(), std::move(callback), !simulated_clock())));
}

Trigger Context::trigger(std::function<void()> callback, std::string name) {
  return Trigger(
      host_.adopt(std::make_unique<detail::TriggerTarget>("trigger " + name, std::move(callback))));
}

void Context::on_readable(int fd, std::function<void()> callback, std::string name) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': descriptors are watched from the constructor or on_start");
  if (fd < 0)
    throw std::invalid_argument("component '" + host_.name() + "': '" + name +
                                "' watches no descriptor");
  if (!host_.strand().own_thread())
    throw std::logic_error(
        "component '" + host_.name() + "' watches a file descriptor ('" + name +
        "'), which needs " +
        (simulated_clock() ? "the wall clock (under the simulated clock use an in-process link)"
                           : "its own thread (own_thread: true)"));
  host_.fd_sources.push_back(
      host_.adopt(std::make_unique<FdSource>("readable " + name, fd, std::move(callback))));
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

bool Context::realtime() const { return host_.priority() == ThreadPriority::kRealtime; }

detail::DeferredWake& Context::deferred_wake() { return host_.proc().deferred_wake; }

void Context::add_deferred(std::shared_ptr<detail::Deferred> queue) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': real-time publishers are created in the constructor or on_start");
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
      // The runtime's own topics (hubot/nodes, parameter requests) are the graphs' business,
      // not a recording's or a viewer's.
      if (!e.writer || e.topic.rfind("hubot/", 0) == 0) continue;
      const bool known = std::any_of(out.begin(), out.end(),
                                     [&](const TopicInfo& t) { return t.topic == e.topic; });
      if (!known) out.push_back({e.topic, e.type, e.qos, {}});
    }
  }
  return out;
}

const std::string& Context::graph_file() const { return host_.proc().options.graph_file; }
const std::string& Context::graph_text() const { return host_.proc().options.graph_text; }
const std::vector<std::pair<std::string, ParamValue>>& Context::graph_parameters() const {
  return host_.proc().options.parameters;
}

std::shared_ptr<const RawSubscription> Context::subscribe_raw(const TopicInfo& topic,
                                                              RawDelivery callback) {
  {
    std::lock_guard<std::mutex> lock(host_.counters_mutex);
    host_.raw_ports.emplace_back(topic, false);
  }
  RawSubscriptionSource* s = host_.adopt(
      std::make_unique<RawSubscriptionSource>(topic, std::move(callback), host_.proc()));
  Strand* strand = &host_.strand();
  s->reader = host_.proc().session->create_reader(topic.topic, topic.type, topic.qos,
                                                  [strand, s] { strand->notify(s); });
  s->ready.store(true, std::memory_order_release);
  strand->notify(s);  // what arrived while the reader was made
  // The source lives as long as the host; the handle does not own it.
  return std::shared_ptr<const RawSubscription>(std::shared_ptr<void>(), s);
}

std::shared_ptr<RawPublisher> Context::publisher_raw(const TopicInfo& topic) {
  auto& proc = host_.proc();
  {
    std::lock_guard<std::mutex> lock(host_.counters_mutex);
    host_.raw_ports.emplace_back(topic, true);
  }
  return std::make_shared<RawWriter>(proc.session->create_writer(
      topic.topic, topic.type, topic.qos, writer_identity(proc.graph_name(), host_.name())));
}

}  // namespace hubot
