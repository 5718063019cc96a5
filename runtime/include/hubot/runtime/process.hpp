// One OS process's share of a graph: one DDS participant, the components in it, the
// executor that runs their callbacks under the wall clock or the simulated clock.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/graph.hpp"

namespace hubot {

/// A component that failed to start, by name.
class StartError : public std::runtime_error {
 public:
  StartError(const std::string& component, const std::string& why)
      : std::runtime_error("component '" + component + "' failed to start: " + why) {}
};

struct ProcessOptions {
  int domain = 0;
  ClockKind clock = ClockKind::kWall;
  std::string name = "hubot";
  /// The graph's topics and where it came from, for components that record or replay.
  std::vector<TopicInfo> topics;
  std::string graph_file;
  std::string graph_text;
  /// The graph's name: a component's writers announce "<graph name>/<component>" (empty: `name`).
  std::string graph_name;
  /// This host's address and the graph's discovery (dds.hpp).
  NetworkOptions network{};
  /// DDS Security: the process's identity (dds.hpp); not enabled: unsecured.
  SecurityOptions security{};
  /// The graph's parameters, every component's, "<component>.<parameter>" to its value as
  /// the graph resolved it (graph_parameters()), for components that show them (the live view).
  std::vector<std::pair<std::string, ParamValue>> parameters{};
  /// How many processes the whole graph has, on every host, for the tools that inspect it (0: not
  /// known).
  int graph_processes = 0;
  /// The simulated clock's reading at start, in nanoseconds since the Unix epoch: `hubot launch`
  /// gives the launch's wall time, so that the stamps and recordings of a simulated trial carry
  /// the date it ran (0: 1970-01-01, a bare simulation). Not used on the wall clock.
  std::int64_t clock_origin_ns = 0;
};

/// Every component's parameters of a checked graph, "<component>.<parameter>" to its value.
std::vector<std::pair<std::string, ParamValue>> graph_parameters(const CheckedGraph& graph);

/// The identity a component's writers announce, and the one a reader of a single-writer topic
/// obeys: "<graph>/<component>".
std::string writer_identity(const std::string& graph, const std::string& component);

/// Every topic of a checked graph with its type and the QoS its writers offer (a topic only
/// read takes its reader's profile).
std::vector<TopicInfo> graph_topics(const CheckedGraph& graph);

/// One named count of one component (Context::counter).
struct ComponentCount {
  std::string component;
  std::string name;
  std::uint64_t value = 0;
};

/// A component's histogram (Context::histogram), read at the moment of the call.
struct ComponentHistogram {
  std::string component;
  std::string name;
  std::uint64_t count = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

/// The outcome of a request to change a parameter while the graph runs (`hubot param set`).
struct ParameterChange {
  bool accepted = false;
  std::string reason;  ///< why not, when refused
  std::string value;   ///< the value in force afterwards (format_param)
};

class Process {
 public:
  explicit Process(const ProcessOptions& options);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// Constructs a component; throws StartError naming it on failure.
  void add(const ResolvedComponent& component);
  /// Calls on_start, then lets callbacks and timers run.
  void start();
  /// Runs until `duration` (graph clock) has passed, shutdown was requested or a component
  /// failed. Under the simulated clock time advances as fast as the CPU allows.
  void run(std::optional<std::chrono::nanoseconds> duration);
  /// Simulated clock only: advances time by `dt`, running everything due, in order.
  void advance(std::chrono::nanoseconds dt);
  /// Stops timers and deliveries, then calls on_stop. Idempotent.
  void stop();

  std::chrono::nanoseconds now() const;
  bool simulated() const;
  DdsSession& dds();
  /// Simulated clock only: runs `action` at graph time `t` (for fault injection).
  void at(std::chrono::nanoseconds t, std::function<void()> action);

  /// A stop was requested by a component, a signal or a failure.
  bool stop_requested() const;
  void request_stop(const std::string& reason);
  /// Why the run stopped first ("signal", "component 'x': ...", a failure); empty if running.
  std::string stop_reason() const;
  /// A component threw or failed; the launch must exit non-zero.
  bool failed() const;
  std::vector<std::string> failures() const;

  /// Per component: callbacks, errors, publications, timers with period statistics.
  std::string summary() const;
  /// Every component's counters, in creation order.
  std::vector<ComponentCount> counters() const;
  /// Every component's histograms, in creation order.
  std::vector<ComponentHistogram> histograms() const;
  /// Changes parameter `name` of `component` to `yaml_value`: refused at once (with the
  /// reason) if there is no such component or parameter, if it is not declared changeable, or
  /// if the value is not one the graph file could give it; otherwise handed to the component
  /// on its strand, which takes it or says why not. `done` is called once with the outcome:
  /// here when refused at once, else on the component's strand (under the simulated clock,
  /// before this returns when the component is idle).
  void change_parameter(const std::string& component, const std::string& name,
                        const std::string& yaml_value,
                        std::function<void(const ParameterChange&)> done);
  /// A component's parameters now in force (empty if there is no such component).
  ParamMap parameters(const std::string& component) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// What control-loop threads do (ThreadPriority::kRealtime, and the timer thread when it ticks
/// one): ask for SCHED_FIFO unless HUBOT_REALTIME=0. On a real-time kernel it bounds their
/// lateness; on some virtual machines it makes every wake-up slower (docs/performance.md).
/// Quietly stays at normal priority when the process may not; true if the calling thread got it.
bool become_realtime();

/// The environment variable by which a launch gives a process the read end of its notices of
/// the graph's other processes (LaunchNotice; one line each, "<died|back|down> HOST/PROCESS
/// <text>").
inline constexpr const char* kLaunchNoticeFd = "HUBOT_NOTICE_FD";
/// One line of those; nullopt if it is none.
std::optional<LaunchNotice> parse_launch_notice(const std::string& line);

/// Set by SIGINT/SIGTERM handlers installed by `install_stop_signals()`.
std::atomic<bool>& stop_signal();
void install_stop_signals();

}  // namespace hubot
