// Step 3, check: the topics across the resolved graph — a writer for every reader (or the
// topic declared external), the same type and compatible QoS at both ends, one writer of a
// command topic, one process under the simulated clock (graph_steps.hpp).
#include <algorithm>

#include "graph_steps.hpp"
#include "hubot/runtime/dds.hpp"

namespace hubot::graph_steps {

namespace {
struct Endpoint {
  const ResolvedComponent* component;
  const ResolvedPort* port;
};
}  // namespace

void check(CheckedGraph& cg) {
  const Graph& g = cg.graph;
  auto problem = [&](const Mark& m, const std::string& msg) { cg.problems.push_back({m, msg}); };

  std::set<std::string> processes;
  for (const auto& e : g.components) processes.insert(e.host + "/" + e.process);
  if (g.clock == ClockKind::kSimulated && processes.size() > 1)
    problem(Mark{g.file, 0, 0},
            "a graph on the simulated clock runs in one process, but its components are placed "
            "in " +
                std::to_string(processes.size()) + " (host/process): " + join_names(processes));

  // Hosts: where a graph names its machines, every component is on one of them, and the
  // discovery server is on one with an address.
  std::set<std::string> host_names;
  for (const auto& h : g.hosts) {
    if (!host_names.insert(h.name).second) problem(h.mark, "host '" + h.name + "' is named twice");
  }
  if (!g.hosts.empty())
    for (const auto& e : g.components)
      if (!host_names.count(e.host))
        problem(e.mark, "component '" + e.full_name() + "' is placed on host '" + e.host +
                            "', which 'hosts:' does not name (hosts: " + join_names(host_names) +
                            ")");
  if (const auto& d = g.discovery; !d.server_host.empty()) {
    const auto h = std::find_if(g.hosts.begin(), g.hosts.end(),
                                [&](const HostEntry& x) { return x.name == d.server_host; });
    if (h == g.hosts.end())
      problem(
          d.mark,
          "discovery: the server's host '" + d.server_host + "' is not named under 'hosts:'" +
              (host_names.empty() ? std::string() : " (hosts: " + join_names(host_names) + ")"));
    else if (h->address.empty())
      problem(d.mark, "discovery: the server's host '" + d.server_host +
                          "' has no address (every participant must reach it)");
    if (g.clock == ClockKind::kSimulated)
      problem(d.mark,
              "discovery: a graph on the simulated clock is one closed process: it has no "
              "discovery server");
  }
  if (!g.security.keys.empty() && !g.discovery.server_host.empty())
    if (const auto why = secure_discovery_server_unsupported(); !why.empty())
      problem(g.security.mark, "security: " + why + "; this graph names discovery server '" +
                                   g.discovery.server_host + "'");
  if (!g.security.keys.empty() && g.clock == ClockKind::kSimulated)
    problem(
        g.security.mark,
        "security: a graph on the simulated clock is one closed process that no other participant "
        "reaches; DDS Security is for graphs on the wall clock");

  // Topics: writers and readers.
  std::map<std::string, std::vector<Endpoint>> writers, readers;
  for (const auto& rc : cg.components)
    for (const auto& p : rc.ports)
      (p.spec.direction == PortDirection::kOutput ? writers : readers)[p.topic].push_back(
          {&rc, &p});
  std::set<std::string> external;
  for (const auto& x : g.external) {
    external.insert(x.key);
    if (auto w = writers.find(x.key); w != writers.end())
      problem(x.mark, "'" + x.key + "' is declared external, but '" +
                          w->second.front().component->entry->full_name() +
                          "' of the graph publishes it");
  }
  for (const auto& o : g.qos_overrides)
    if (!writers.count(o.key) && !readers.count(o.key))
      problem(o.mark,
              "qos override of '" + o.key + "': no component of the graph reads or writes it");

  auto who = [](const Endpoint& e) { return "'" + e.component->entry->full_name() + "'"; };
  for (const auto& [topic, rs] : readers) {
    const auto wit = writers.find(topic);
    for (const auto& r : rs) {
      if (wit == writers.end()) {
        if (!r.port->spec.optional && !external.count(topic))
          problem(r.port->mark, "topic '" + topic + "' subscribed by " + who(r) +
                                    " has no publisher in the graph (declare it under 'external:' "
                                    "if it comes from outside)");
        continue;
      }
      for (const auto& w : wit->second) {
        if (w.port->spec.type != r.port->spec.type) {
          problem(r.port->mark, "topic '" + topic + "' is published by " + who(w) + " as " +
                                    w.port->spec.type + " but subscribed by " + who(r) + " as " +
                                    r.port->spec.type);
          continue;
        }
        if (auto why = qos_incompatibility(w.port->qos, r.port->qos))
          problem(r.port->mark, "incompatible QoS on topic '" + topic + "': " + who(w) + " " +
                                    *why + " " + who(r));
      }
    }
  }
  for (const auto& [topic, ws] : writers) {
    for (std::size_t i = 1; i < ws.size(); ++i)
      if (ws[i].port->spec.type != ws[0].port->spec.type)
        problem(ws[i].port->mark, "topic '" + topic + "' is published by " + who(ws[0]) + " as " +
                                      ws[0].port->spec.type + " and by " + who(ws[i]) + " as " +
                                      ws[i].port->spec.type);
    bool single = false;
    for (const auto& w : ws) single = single || w.port->qos.single_writer;
    if (auto rit = readers.find(topic); rit != readers.end())
      for (const auto& r : rit->second) single = single || r.port->qos.single_writer;
    if (single && ws.size() > 1) {
      std::string names;
      for (const auto& w : ws) names += (names.empty() ? "" : ", ") + who(w);
      problem(ws[1].port->mark,
              "topic '" + topic +
                  "' takes a single writer (its QoS, or its writer's declaration) but has " +
                  std::to_string(ws.size()) + " writers: " + names);
    }
  }
}

}  // namespace hubot::graph_steps
