// A running graph, as its processes tell it (docs/introspection.md): `hubot node list|info`,
// `hubot param list|get|set` and `hubot graph show --live`. Every process of a wall-clock
// graph publishes what it runs on hubot/nodes (latched) and answers hubot/parameter_requests.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "commands.hpp"
#include "hubot/idl/topics.hpp"
#include "hubot/runtime/process.hpp"
#include "inbox.hpp"

namespace hubot::cli {

namespace {

using Clock = std::chrono::steady_clock;

QosProfile latched_reader() {
  QosProfile q = builtin_qos_profiles().at("latched");
  q.depth = 256;  // one latest state per process: many processes may answer at once
  return q;
}

/// What the running graphs on the domain tell: each process's latest state, by graph and process.
struct RunningGraphs {
  std::unique_ptr<DdsSession> session;
  std::map<std::tuple<std::string, std::string, std::string>, msg::ProcessState>
      processes;  // by graph, host, process
  std::vector<ClosedWorld> closed;

  struct Found {
    const msg::ProcessState* process = nullptr;
    const msg::NodeState* node = nullptr;
  };
  std::vector<Found> nodes() const {
    std::vector<Found> out;
    for (const auto& [key, p] : processes)
      for (const auto& n : p.nodes()) out.push_back({&p, &n});
    return out;
  }
};

/// The writers of hubot/nodes that discovery knows: one per process of a running graph.
std::size_t state_writers(const DdsSession& s) {
  std::size_t n = 0;
  for (const auto& e : s.discovered()) n += e.writer && e.topic == topics::graph_nodes.name;
  return n;
}

/// Listens on hubot/nodes until every process discovery knows of has told its state and
/// discovery has settled (nothing new for half a second), for `wait_s` at most.
std::optional<RunningGraphs> listen(const TopicOptions& o) {
  RunningGraphs g;
  g.session = tool_session(o);
  if (!g.session) return std::nullopt;
  auto wake = std::make_shared<Inbox>();
  auto reader = g.session->create_reader(std::string(topics::graph_nodes.name),
                                         std::string(type_name_of<msg::ProcessState>),
                                         latched_reader(), [wake] { wake->notify(); });
  const auto start = Clock::now();
  const auto until = start + std::chrono::nanoseconds(static_cast<std::int64_t>(o.wait_s * 1e9));
  auto last_new = start;
  std::size_t writers = 0;
  msg::ProcessState s;
  SampleInfo info;
  while (Clock::now() < until) {
    wake->wait(until);
    while (reader->take(&s, info)) {
      auto key = std::make_tuple(s.graph(), s.host(), s.process());
      if (!g.processes.count(key)) last_new = Clock::now();
      g.processes[key] = s;
    }
    if (const std::size_t w = state_writers(*g.session); w != writers) {
      writers = w;
      last_new = Clock::now();
    }
    // Each process's latest state arrives as soon as discovery matches it (latched); a process
    // whose first announcement this tool missed is heard at its next (3 s later), so stop early
    // only once every graph seen has told of all its processes.
    std::map<std::string, std::pair<std::size_t, std::size_t>>
        told;  // graph: processes heard, of how many
    for (const auto& [key, p] : g.processes) {
      auto& t = told[std::get<0>(key)];
      ++t.first;
      t.second = std::max<std::size_t>(t.second, p.processes());
    }
    bool complete = !g.processes.empty() && g.processes.size() >= writers;
    for (const auto& [graph, t] : told) complete = complete && t.second > 0 && t.first >= t.second;
    if (complete && Clock::now() - last_new > std::chrono::milliseconds(300)) break;
  }
  g.closed = g.session->closed_worlds();
  return g;
}

/// Why no running graph answered, for the user.
void say_none(const TopicOptions& o, const RunningGraphs& g) {
  std::cerr << "hubot: no running graph answered on domain " << o.domain << " within " << o.wait_s
            << " s";
  if (!g.closed.empty()) {
    std::cerr << "; ";
    for (std::size_t i = 0; i < g.closed.size(); ++i)
      std::cerr << (i ? ", " : "") << "'" << g.closed[i].graph << "'";
    std::cerr << (g.closed.size() == 1 ? " runs" : " run")
              << " on the simulated clock: a closed world that tells nothing outside its process";
  }
  std::cerr << " (graphs on the wall clock tell what they run, unless launched with "
               "HUBOT_INTROSPECTION=0; a secured graph"
               " does not)\n";
}

std::string full_name(const RunningGraphs::Found& f) {
  return f.process->graph() + "/" + f.node->name();
}

/// The node `name` ("arbiter", or "graph/arbiter" when several graphs have one); null and a
/// message otherwise.
std::optional<RunningGraphs::Found> find_node(const TopicOptions& o, const RunningGraphs& g,
                                              const std::string& name) {
  if (g.processes.empty()) {
    say_none(o, g);
    return std::nullopt;
  }
  std::vector<RunningGraphs::Found> found;
  for (const auto& f : g.nodes())
    if (f.node->name() == name || full_name(f) == name) found.push_back(f);
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    std::cerr << "hubot: no node '" << name << "' runs on domain " << o.domain << " (running:";
    for (const auto& f : g.nodes()) std::cerr << " " << full_name(f);
    std::cerr << ")\n";
  } else {
    std::cerr << "hubot: node '" << name << "' runs in several graphs; name one of:";
    for (const auto& f : found) std::cerr << " " << full_name(f);
    std::cerr << "\n";
  }
  return std::nullopt;
}

const msg::NodeParameter* find_param(const msg::NodeState& n, const std::string& name) {
  for (const auto& p : n.parameters())
    if (p.name() == name) return &p;
  return nullptr;
}

std::string where(const msg::ProcessState& p) {
  return "process '" + p.process() + "' (pid " + std::to_string(p.pid()) + ") on host '" +
         p.host() + "' (machine '" + p.machine() + "')";
}

}  // namespace

int node_list(const TopicOptions& o, bool verbose) {
  const auto g = listen(o);
  if (!g) return 2;
  if (g->processes.empty()) {
    say_none(o, *g);
    return 1;
  }
  for (const auto& f : g->nodes()) {
    std::cout << full_name(f);
    if (verbose) std::cout << "  [" << f.node->type() << "]  " << where(*f.process);
    std::cout << "\n";
  }
  return 0;
}

int node_info(const TopicOptions& o, const std::string& name) {
  const auto g = listen(o);
  if (!g) return 2;
  const auto f = find_node(o, *g, name);
  if (!f) return 1;
  const auto& n = *f->node;
  std::cout << full_name(*f) << "\n"
            << "  type: " << n.type() << "\n"
            << "  " << where(*f->process) << "\n"
            << "  state: " << n.state() << "; callbacks " << n.callbacks() << ", errors "
            << n.errors() << ", published " << n.published() << "\n";
  for (const bool out : {false, true}) {
    std::cout << (out ? "  publishers:\n" : "  subscribers:\n");
    for (const auto& p : n.ports())
      if (p.output() == out)
        std::cout << "    " << p.topic() << ": " << p.type() << "  [" << p.qos() << "]\n";
  }
  std::cout << "  parameters:\n";
  for (const auto& p : n.parameters())
    std::cout << "    " << p.name() << ": " << p.value() << (p.unit().empty() ? "" : " " + p.unit())
              << "  (" << p.type() << (p.changeable() ? ", changeable" : "") << ")\n";
  if (!n.counters().empty()) {
    std::cout << "  counters:\n";
    for (const auto& c : n.counters()) std::cout << "    " << c.name() << ": " << c.value() << "\n";
  }
  return 0;
}

int param_list(const TopicOptions& o, const std::string& node) {
  const auto g = listen(o);
  if (!g) return 2;
  const auto f = find_node(o, *g, node);
  if (!f) return 1;
  for (const auto& p : f->node->parameters())
    std::cout << p.name() << (p.changeable() ? "  (changeable)" : "") << "\n";
  return 0;
}

int param_get(const TopicOptions& o, const std::string& node, const std::string& name) {
  const auto g = listen(o);
  if (!g) return 2;
  const auto f = find_node(o, *g, node);
  if (!f) return 1;
  const auto* p = find_param(*f->node, name);
  if (!p) {
    std::cerr << "hubot: node '" << full_name(*f) << "' has no parameter '" << name
              << "' (see 'hubot param list " << node << "')\n";
    return 1;
  }
  std::cout << p->value() << "\n";
  return 0;
}

int param_set(const TopicOptions& o, const std::string& node, const std::string& name,
              const std::string& value, double timeout_s) {
  const auto g = listen(o);
  if (!g) return 2;
  const auto f = find_node(o, *g, node);
  if (!f) return 1;
  DdsSession& dds = *g->session;
  auto wake = std::make_shared<Inbox>();
  const QosProfile q = builtin_qos_profiles().at("default");
  auto replies = dds.create_reader(std::string(topics::parameter_replies.name),
                                   std::string(type_name_of<msg::ParameterReply>), q,
                                   [wake] { wake->notify(); });
  auto requests = dds.create_writer(std::string(topics::parameter_requests.name),
                                    std::string(type_name_of<msg::ParameterRequest>), q,
                                    "hubot param set (pid " + std::to_string(getpid()) + ")");
  // Every process that runs the graph must hear the request, and its answer must reach us.
  const int processes = static_cast<int>(g->processes.size());
  const auto until =
      Clock::now() + std::chrono::nanoseconds(static_cast<std::int64_t>(timeout_s * 1e9));
  while (Clock::now() < until &&
         (requests->matched_readers() < processes || replies->matched_writers() < processes))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  msg::ParameterRequest r;
  set_stamp(r.header(), std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch()));
  r.header().seq(1);
  r.request_id(std::to_string(getpid()) + "-" + std::to_string(stamp_ns(r.header())));
  r.graph(f->process->graph());
  r.node(f->node->name());
  r.name(name);
  r.value(value);
  if (!requests->write(&r)) {
    std::cerr << "hubot: the request could not be sent\n";
    return 1;
  }
  msg::ParameterReply reply;
  SampleInfo info;
  while (Clock::now() < until) {
    wake->wait(until);
    while (replies->take(&reply, info)) {
      if (reply.request_id() != r.request_id()) continue;
      if (reply.accepted()) {
        std::cout << full_name(*f) << " " << name << " = " << reply.value() << "\n";
        return 0;
      }
      std::cerr << "hubot: refused: " << reply.reason() << "\n";
      return 1;
    }
  }
  std::cerr << "hubot: node '" << full_name(*f) << "' did not answer within " << timeout_s
            << " s\n";
  return 1;
}

int graph_show_live(const TopicOptions& o) {
  const auto g = listen(o);
  if (!g) return 2;
  if (g->processes.empty()) {
    say_none(o, *g);
    return 1;
  }
  auto id = [](const std::string& s) {
    std::string r = "\"";
    for (char c : s) r += (c == '"' ? '\'' : c);
    return r + "\"";
  };
  std::ostringstream out;
  out << "digraph \"running\" {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
  std::map<std::string, std::vector<RunningGraphs::Found>> by_host;
  for (const auto& f : g->nodes()) by_host[f.process->host()].push_back(f);
  // Which hosts write and read each topic: a topic with ends on two hosts crosses the network.
  std::map<std::string, std::set<std::string>> hosts_of;
  std::map<std::string, std::string> type_of;
  for (const auto& f : g->nodes())
    for (const auto& p : f.node->ports()) {
      hosts_of[p.topic()].insert(f.process->host());
      type_of[p.topic()] = p.type();
    }
  int cluster = 0;
  for (const auto& [host, nodes] : by_host) {
    out << "  subgraph cluster_" << cluster++ << " {\n    label=" << id("host: " + host) << ";\n";
    for (const auto& f : nodes)
      out << "    " << id("c:" + full_name(f)) << " [shape=box, label="
          << id(full_name(f) + "\\n(" + f.node->type() + ", process " + f.process->process() + ")")
          << "];\n";
    out << "  }\n";
  }
  for (const auto& [topic, hosts] : hosts_of) {
    const bool crosses = hosts.size() > 1;
    out << "  " << id("t:" + topic)
        << " [shape=ellipse, label=" << id(topic + "\\n" + type_of[topic])
        << (crosses ? ", color=red, fontcolor=red" : "") << "];\n";
  }
  for (const auto& f : g->nodes())
    for (const auto& p : f.node->ports()) {
      const bool crosses = hosts_of[p.topic()].size() > 1;
      const std::string style = crosses ? " [color=red]" : "";
      if (p.output())
        out << "  " << id("c:" + full_name(f)) << " -> " << id("t:" + p.topic()) << style << ";\n";
      else
        out << "  " << id("t:" + p.topic()) << " -> " << id("c:" + full_name(f)) << style << ";\n";
    }
  out << "}\n";
  std::cout << out.str();
  return 0;
}

}  // namespace hubot::cli
