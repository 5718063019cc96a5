// The process: its components, started, run and stopped under the wall clock or the
// simulated clock. Under the simulated clock one thread advances time, fires timers in time
// order, and each sample is delivered inside the write that published it, so a run is a
// deterministic function of the graph. The executor's core is strand.hpp and timers.hpp.
#include "hubot/runtime/process.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <limits>

#include "host.hpp"

namespace hubot {

std::vector<std::pair<std::string, ParamValue>> graph_parameters(const CheckedGraph& g) {
  std::vector<std::pair<std::string, ParamValue>> out;
  for (const auto& rc : g.components)
    for (const auto& [name, value] : rc.params)
      out.emplace_back(rc.entry->full_name() + "." + name, value);
  return out;
}

std::vector<TopicInfo> graph_topics(const CheckedGraph& g) {
  std::map<std::string, TopicInfo> out;
  for (const bool outputs : {true, false})
    for (const auto& rc : g.components)
      for (const auto& p : rc.ports) {
        if ((p.spec.direction == PortDirection::kOutput) != outputs || out.count(p.topic)) continue;
        out[p.topic] =
            TopicInfo{p.topic, p.spec.type, p.qos, outputs ? rc.entry->full_name() : std::string()};
      }
  std::vector<TopicInfo> v;
  for (auto& [k, t] : out) v.push_back(std::move(t));
  return v;
}

Process::Process(const ProcessOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->sim_now.store(options.clock == ClockKind::kSimulated ? options.clock_origin_ns : 0);
  impl_->session = std::make_unique<DdsSession>(options.domain, options.name,
                                                options.clock == ClockKind::kSimulated,
                                                options.network, options.security);
  Impl* impl = impl_.get();
  impl_->session->on_writers_changed(
      [impl](const std::string& topic) { impl->writers_changed(topic); });
  impl_->session->use_clock([impl] { return impl->now_ns(); });
  if (options.clock == ClockKind::kSimulated) {
    std::vector<std::string> topics;
    for (const auto& t : options.topics) topics.push_back(t.topic);
    impl_->session->announce_closed_world(options.name, topics);
  }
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
      const std::int64_t first = t0 + t->period;
      if (sim)
        impl_->sim_queue.push(first, t);
      else if (h->strand().own_thread())
        h->own_timers.push(first, t);
      else {
        impl_->wall_timers.push(first, t);
        impl_->timers_realtime_wanted =
            impl_->timers_realtime_wanted || h->priority() == ThreadPriority::kRealtime;
      }
    }
  }
  if (!sim) impl_->timer_thread = std::thread([this] { impl_->wall_timer_loop(); });
  // The publishing thread asks for SCHED_FIFO when it carries the outputs of a control loop
  // with a thread of its own to the other components. A loop on a dataflow thread hands its
  // outputs to its stages there itself; what it leaves to the publishing thread is for the
  // others (the recorder, the view, other processes), which must not take a core from the loop.
  for (auto& h : impl_->hosts)
    impl_->deferred_realtime_wanted =
        impl_->deferred_realtime_wanted || (h->priority() == ThreadPriority::kRealtime &&
                                            h->dataflow_thread().empty() && !h->writers.empty());
  if (!impl_->deferred.empty())
    impl_->deferred_thread = std::thread([this] { impl_->deferred_loop(); });
  // The components of one dataflow thread feed each other on it (context.cpp); under the
  // simulated clock, all of them.
  wire_dataflow(*impl_);
  std::map<ThreadLoop*, std::vector<ComponentHost*>> threads;
  for (auto& h : impl_->hosts)
    if (ThreadLoop* loop = h->strand().loop()) threads[loop].push_back(h.get());
  for (auto& h : impl_->hosts) {
    ComponentHost* hp = h.get();
    ThreadLoop* loop = h->strand().loop();
    if (loop && !loop->started()) {
      const auto members = threads[loop];
      h->strand().enable([members] { ComponentHost::thread_loop(members); });
    } else {
      h->strand().enable({});
    }
    if (Strand* slow = h->slow_strand_if_any()) slow->enable([hp] { hp->slow_thread_loop(); });
  }
  // A secured graph's permissions name only its own topics (docs/introspection.md);
  // HUBOT_INTROSPECTION=0 leaves it out (to measure what it costs).
  const char* introspect = std::getenv("HUBOT_INTROSPECTION");
  if (!sim && !impl_->options.security.enabled() && !(introspect && std::string(introspect) == "0"))
    impl_->introspection = std::make_unique<Introspection>(*this, *impl_);
  if (!sim) impl_->start_notices();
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
  using Clock = std::chrono::steady_clock;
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
  impl_->stop_notices();  // no notice is posted to a strand after this
  {
    std::lock_guard<std::mutex> lock(impl_->timer_mutex);
    impl_->timers_stop = true;
  }
  impl_->timer_cv.notify_all();
  if (impl_->timer_thread.joinable()) impl_->timer_thread.join();
  for (auto& h : impl_->hosts) {
    h->strand().disable();
    if (Strand* slow = h->slow_strand_if_any()) slow->disable();
  }
  impl_->introspection.reset();  // no strand runs now: none of its replies is pending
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
