#include "host.hpp"

#include <poll.h>
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <sys/prctl.h>

#include <algorithm>
#include <cstdlib>

namespace hubot {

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

void ComponentHost::run(Source& source, CallbackRef callback) {
  try {
    callback();
  } catch (const std::exception& e) {
    source.errors.fetch_add(1, std::memory_order_relaxed);
    logger_->error("{} threw: {}", source.name, e.what());
    proc_.fail("component '" + name_ + "' threw in " + source.name + ": " + e.what());
  } catch (...) {
    source.errors.fetch_add(1, std::memory_order_relaxed);
    logger_->error("{} threw an unknown exception", source.name);
    proc_.fail("component '" + name_ + "' threw in " + source.name);
  }
  source.callbacks.fetch_add(1, std::memory_order_relaxed);
}

Strand& ComponentHost::slow_strand() {
  if (!slow_strand_)
    slow_strand_ = std::make_unique<Strand>(proc_.options.clock == ClockKind::kWall);
  return *slow_strand_;
}

void ComponentHost::slow_thread_loop() {
  name_this_thread(name_ + " slow");
  Strand& strand = *slow_strand_;
  strand.run();  // releases the hold taken at construction
  std::vector<pollfd> fds(1);
  while (!strand.stopping()) {
    if (!strand.has_requests() && !strand.loop()->wait(0, fds)) break;
    if (strand.has_requests()) strand.run();
  }
}

void ComponentHost::thread_loop(const std::vector<ComponentHost*>& members) {
  ThreadLoop& loop = *members.front()->strand_.loop();
  // A control loop deserves the CPU when it is due.
  const bool wants_realtime = std::any_of(members.begin(), members.end(), [](ComponentHost* h) {
    return h->priority_ == ThreadPriority::kRealtime;
  });
  const bool realtime = wants_realtime && become_realtime();
  prctl(PR_SET_TIMERSLACK, 1UL);
  name_this_thread(loop.name());
  std::vector<pollfd> fds(1);
  std::vector<FdSource*> watched;
  for (ComponentHost* h : members) {
    h->realtime = realtime;
    h->strand_.run();  // releases the hold taken at construction
    for (FdSource* f : h->fd_sources) {
      fds.push_back(pollfd{f->fd, POLLIN, 0});
      watched.push_back(f);
    }
  }
  auto any_requests = [&] {
    return std::any_of(members.begin(), members.end(),
                       [](ComponentHost* h) { return h->strand_.has_requests(); });
  };
  while (!loop.stopping()) {
    std::int64_t deadline = 0;
    for (ComponentHost* h : members)
      if (!h->own_timers.empty() && (deadline == 0 || h->own_timers.next_due() < deadline))
        deadline = h->own_timers.next_due();
    if (!any_requests() && (deadline == 0 || deadline > steady_ns())) {
      if (!loop.wait(deadline, fds)) break;
      for (std::size_t i = 1; i < fds.size(); ++i)
        if (fds[i].revents & (POLLIN | POLLERR | POLLHUP))
          watched[i - 1]->strand->post_local(watched[i - 1]);
    }
    const std::int64_t now = steady_ns();
    for (ComponentHost* h : members)
      while (!h->own_timers.empty() && h->own_timers.next_due() <= now) {
        auto e = h->own_timers.pop();
        h->own_timers.push(e.timer->serve(e.due, now), e.timer);
        h->strand_.post_local(e.timer);
      }
    // Until every member is idle: what one publishes to another on this thread is that one's
    // input, and runs now, with no hand-off.
    for (bool ran = true; ran && !loop.stopping();) {
      ran = false;
      for (ComponentHost* h : members)
        if (h->strand_.has_requests()) {
          h->strand_.run();
          ran = true;
        }
    }
  }
}

void FdSource::process() {
  pending.store(0, std::memory_order_release);
  run_callback(callback);
}

void detail::TriggerTarget::process() {
  if (pending.exchange(0, std::memory_order_acq_rel) == 0) return;
  run_callback(callback);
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
    auto& log = host->logger();
    if (a.alarm()) {
      std::string others;
      for (const auto& o : a.others) others += (others.empty() ? "'" : ", '") + o + "'";
      log.warn("{}: another writer: {}; refused{}", a.topic, others,
               a.owner.empty() ? ", and no writer is obeyed" : ", obeying '" + a.owner + "'");
    } else if (!a.owner.empty()) {
      log.info("{}: one writer, '{}'", a.topic, a.owner);
    }
    if (callback) run_callback([&] { callback(a); });
  }
}

WriterGuard& Process::Impl::guard(const std::string& topic, ComponentHost& watcher) {
  if (!watcher.alarms) {
    auto source = std::make_unique<AlarmSource>();
    source->proc = this;
    watcher.alarms = watcher.adopt(std::move(source));
  }
  WriterGuard* g = nullptr;
  {
    std::lock_guard<std::mutex> lock(guard_mutex);
    auto& slot = guards[topic];
    if (!slot) {
      std::string expected;
      for (const auto& t : options.topics)
        if (t.topic == topic && !t.writer.empty())
          expected = writer_identity(graph_name(), t.writer);
      slot = std::make_unique<WriterGuard>(topic, expected, *session);
    }
    g = slot.get();
    if (std::find(g->watchers.begin(), g->watchers.end(), &watcher) == g->watchers.end())
      g->watchers.push_back(&watcher);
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

std::string writer_identity(const std::string& graph, const std::string& component) {
  return graph + "/" + component;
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
      timer_cv.wait_until(lock, std::chrono::steady_clock::time_point(nanoseconds(due)));
      continue;
    }
    auto e = wall_timers.pop();
    TimerSource* t = e.timer;
    wall_timers.push(t->serve(e.due, steady_ns()), t);
    lock.unlock();
    t->strand->notify(t);
    lock.lock();
  }
}

}  // namespace hubot
