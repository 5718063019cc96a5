// What a process reports of its components: the launch summary, counters and histograms.
#include <cinttypes>
#include <cstdio>
#include <sstream>

#include "host.hpp"

namespace hubot {

namespace {
/// "  [own thread]", "  [thread control, SCHED_FIFO]" (a dataflow thread it shares).
std::string thread_text(ComponentHost& h) {
  const std::string& thread = h.strand().loop()->name();
  return std::string("  [") + (thread == h.name() ? "own thread" : "thread " + thread) +
         (h.realtime ? ", SCHED_FIFO]" : "]");
}
}  // namespace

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
                      ? thread_text(*h).c_str()
                      : (!h->timers.empty() && impl_->timers_realtime
                             ? "  [timers on the process timer thread, SCHED_FIFO]"
                             : ""));
    out << line;
    for (const TimerSource* t : h->timers) {
      if (impl_->options.clock == ClockKind::kWall) {
        std::snprintf(line, sizeof line,
                      "    %-20s period %.3f ms  ticks %" PRIu64 "  missed %" PRIu64
                      "  overruns %" PRIu64
                      "  lateness p50 %.0f us  p99 %.0f us  max %.0f us  "
                      "busy max %.0f us\n",
                      t->name.c_str(), static_cast<double>(t->period) / 1e6, t->callbacks.load(),
                      t->missed.load(), t->overruns.load(), t->lateness.quantile_us(0.5),
                      t->lateness.quantile_us(0.99), t->lateness.max_us(),
                      static_cast<double>(t->busy_max_ns.load()) / 1e3);
      } else {
        std::snprintf(line, sizeof line,
                      "    %-20s period %.3f ms  ticks %" PRIu64 "  busy max %.0f us\n",
                      t->name.c_str(), static_cast<double>(t->period) / 1e6, t->callbacks.load(),
                      static_cast<double>(t->busy_max_ns.load()) / 1e3);
      }
      out << line;
    }
    std::lock_guard<std::mutex> lock(h->counters_mutex);
    for (const auto& [n, hist] : h->histograms) {
      std::snprintf(line, sizeof line,
                    "    %-20s n %" PRIu64 "  p50 %.0f us  p99 %.0f us  max %.0f us\n", n.c_str(),
                    hist->count(), hist->quantile_us(0.5), hist->quantile_us(0.99), hist->max_us());
      out << line;
    }
    if (!h->counters.empty()) {
      std::string counts = "    counters:";
      for (const auto& [n, v] : h->counters)
        counts += " " + n + " " + std::to_string(v->load()) + ",";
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
      out.push_back({h->name(), n, hist->count(), hist->quantile_us(0.5), hist->quantile_us(0.99),
                     hist->max_us()});
  }
  return out;
}

}  // namespace hubot
