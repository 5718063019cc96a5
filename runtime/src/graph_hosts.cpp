// The graph across machines: host addresses given at launch, and the topics that cross
// between hosts with the bandwidth their writers' declared rates imply.
#include <algorithm>
#include <functional>
#include <set>

#include "graph_steps.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/catalog.hpp"

namespace hubot {

using namespace graph_steps;

std::string host_address(const Graph& g, const std::string& host) {
  for (const auto& h : g.hosts)
    if (h.name == host) return h.address;
  return "";
}

std::vector<Problem> set_host_addresses(CheckedGraph& cg,
                                        const std::map<std::string, std::string>& addresses) {
  std::vector<Problem> problems;
  std::set<std::string> names;
  for (const auto& h : cg.graph.hosts) names.insert(h.name);
  for (const auto& [name, address] : addresses) {
    auto h = std::find_if(cg.graph.hosts.begin(), cg.graph.hosts.end(),
                          [&](const HostEntry& x) { return x.name == name; });
    if (h == cg.graph.hosts.end()) {
      problems.push_back(
          {Mark{cg.graph.file, 0, 0},
           "--host-address " + name + "=" + address + ": the graph names no host '" + name +
               "' (hosts: " + (names.empty() ? std::string("none") : join_names(names)) + ")"});
      continue;
    }
    if (!valid_ipv4(address)) {
      problems.push_back({Mark{cg.graph.file, 0, 0}, "--host-address " + name + "=" + address +
                                                         ": '" + address +
                                                         "' is not an IPv4 address (a.b.c.d)"});
      continue;
    }
    h->address = address;
  }
  return problems;
}

// From tcpdump on the test's link during a trial of sim_two_hosts.yaml: the three 1 kHz topics
// crossing went as UDP datagrams of 304, 276 and 208 B for samples of about 161, 113 (plus the
// reason's text) and 76 B — 130 to 165 B of RTPS header, INFO_DST, INFO_TS and DATA, taken here
// as 143 — each with 42 B of UDP, IP and Ethernet; and a fourth 1 kHz stream of 112 B
// datagrams, the reliable writer's heartbeats. Which datagram is which topic is read from the
// sizes, not from a decode.
constexpr double kSampleOverheadBytes = 143 + 42;
constexpr double kHeartbeatBytes = 112 + 42;

double Crossing::wire_bytes_per_second() const {
  return hz * (bytes + kSampleOverheadBytes + (reliable ? kHeartbeatBytes : 0.0));
}

namespace {

/// The serialized size of a sample with every field zero and every sequence empty.
double fixed_size(const std::string& type) {
  if (!find_type(type)) return 0;
  try {
    return static_cast<double>(
        cdr::encode(type_library(), type, cdr::zero_value(type_library(), type)).size());
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

std::vector<Crossing> crossings(const CheckedGraph& cg) {
  struct End {
    const ResolvedComponent* rc;
    const ResolvedPort* port;
  };
  std::map<std::string, std::vector<End>> writers, readers;
  for (const auto& rc : cg.components)
    for (const auto& p : rc.ports)
      (p.spec.direction == PortDirection::kOutput ? writers : readers)[p.topic].push_back(
          {&rc, &p});

  // A writer's rate: its own, or that of the topic its `per_input` port reads (depth-limited:
  // a loop of per-input declarations has no rate).
  std::function<double(const End&, int)> rate_of = [&](const End& w, int depth) -> double {
    if (!w.port->spec.rate || depth > 8) return 0;
    const PortRate r = w.port->spec.rate(w.rc->params);
    if (r.per_input.empty()) return r.hz;
    for (const auto& in : w.rc->ports)
      if (in.spec.direction == PortDirection::kInput && in.spec.topic == r.per_input) {
        double hz = 0;
        if (auto it = writers.find(in.topic); it != writers.end())
          for (const auto& up : it->second) hz += rate_of(up, depth + 1);
        return hz;
      }
    return 0;
  };

  std::vector<Crossing> out;
  for (const auto& [topic, ws] : writers) {
    std::set<std::string> from, reader_hosts;
    for (const auto& w : ws) from.insert(w.rc->entry->host);
    if (auto rit = readers.find(topic); rit != readers.end())
      for (const auto& r : rit->second) reader_hosts.insert(r.rc->entry->host);
    for (const auto& rc :
         cg.components)  // readers of topics their parameters choose (the recorder)
      if (rc.plugin && rc.plugin->spec.reads_topics &&
          rc.plugin->spec.reads_topics(rc.params, topic))
        reader_hosts.insert(rc.entry->host);
    std::set<std::string> elsewhere;  // hosts of readers on another host than some writer
    for (const auto& h : reader_hosts)
      for (const auto& f : from)
        if (h != f) elsewhere.insert(h);
    if (elsewhere.empty()) continue;
    Crossing c;
    c.topic = topic;
    c.type = ws.front().port->spec.type;
    c.qos_name = ws.front().port->qos_name;
    c.reliable = ws.front().port->qos.reliability == QosProfile::Reliability::kReliable;
    c.from.assign(from.begin(), from.end());
    c.to.assign(elsewhere.begin(), elsewhere.end());
    double bytes = 0;
    for (const auto& w : ws) {
      c.hz += rate_of(w, 0);
      if (w.port->spec.rate) bytes = std::max(bytes, w.port->spec.rate(w.rc->params).bytes);
    }
    c.bytes = bytes > 0 ? bytes : fixed_size(c.type);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace hubot
