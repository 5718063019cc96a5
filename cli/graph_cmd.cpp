// hubot component ..., hubot graph ..., hubot type ...
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/rig_file.hpp"
#include "hubot/idl/parser.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/catalog.hpp"

namespace hubot::cli {

namespace {

/// NAME=VALUE pairs of a repeatable option; nullopt (and a message naming `option`) when one is
/// malformed or a name is given twice. `value_needed`: an empty value is malformed too.
std::optional<std::map<std::string, std::string>> parse_pairs(const std::vector<std::string>& raw,
                                                              const std::string& option,
                                                              const std::string& form,
                                                              bool value_needed) {
  std::map<std::string, std::string> out;
  for (const auto& a : raw) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || (value_needed && eq + 1 == a.size())) {
      std::cerr << "hubot: " << option << " '" << a << "' is not " << form << "\n";
      return std::nullopt;
    }
    if (!out.emplace(a.substr(0, eq), a.substr(eq + 1)).second) {
      std::cerr << "hubot: " << option << " " << a.substr(0, eq) << " is given twice\n";
      return std::nullopt;
    }
  }
  return out;
}

}  // namespace

std::optional<GraphArgs> parse_args(const std::vector<std::string>& raw) {
  return parse_pairs(raw, "--arg", "NAME=VALUE", false);
}

std::optional<std::map<std::string, std::string>> parse_host_addresses(
    const std::vector<std::string>& raw) {
  return parse_pairs(raw, "--host-address", "NAME=ADDR", true);
}

namespace {
void print_params(const std::vector<ParamSpec>& params, const char* indent) {
  for (const auto& q : params) {
    std::string range;
    if (q.min || q.max) {
      std::ostringstream r;
      r << " [";
      if (q.min)
        r << *q.min;
      else
        r << "-inf";
      r << ", ";
      if (q.max)
        r << *q.max;
      else
        r << "inf";
      r << "]";
      range = r.str();
    }
    std::string choices;
    for (const auto& ch : q.choices) choices += (choices.empty() ? " {" : ", ") + ch;
    if (!choices.empty()) choices += "}";
    // A graph section's parameter is set once for the graph, not in a component entry.
    const std::string where = q.section.empty() ? ""
                              : q.section == kRigSection
                                  ? " (the graph's 'rig: FILE')"
                                  : " (the graph's '" + q.section + ":' section)";
    std::printf("%s%-20s %-11s default %-10s%s%s%s  %s%s\n", indent, q.name.c_str(),
                std::string(param_type_name(q.type)).c_str(), format_param(q.default_value).c_str(),
                q.unit.empty() ? "" : (" [" + q.unit + "]").c_str(), range.c_str(), choices.c_str(),
                q.description.c_str(), where.c_str());
  }
}
void print_plugin_errors(const Catalog& c) {
  for (const auto& e : c.errors()) std::cerr << "error: " << e.path << ": " << e.why << "\n";
}
}  // namespace

int component_list() {
  const Catalog c = Catalog::load();
  for (const auto& p : c.plugins())
    std::printf("%-20s %s\n", p.spec.type.c_str(), p.spec.description.c_str());
  print_plugin_errors(c);
  if (c.plugins().empty() && c.errors().empty()) {
    std::cerr << "no components found on the search path:";
    for (const auto& d : Catalog::default_search_path()) std::cerr << " " << d;
    std::cerr << " (set HUBOT_COMPONENT_PATH)\n";
    return 1;
  }
  return c.errors().empty() ? 0 : 1;
}

int component_describe(const std::string& type) {
  const Catalog c = Catalog::load();
  const PluginInfo* p = c.find(type);
  if (!p) {
    std::cerr << "hubot: unknown component type '" << type << "' (available: " << c.type_list()
              << ")\n";
    print_plugin_errors(c);
    return 1;
  }
  const auto& s = p->spec;
  std::printf("%s: %s\n  plugin: %s\n", s.type.c_str(), s.description.c_str(), p->path.c_str());
  if (s.own_thread)
    std::printf("  runs on its own thread%s\n", s.priority == ThreadPriority::kRealtime
                                                    ? " (a control loop: SCHED_FIFO when allowed)"
                                                    : "");
  std::printf("\nports:\n");
  for (const auto& port : s.ports)
    std::printf("  %-6s %-28s %-28s qos %-8s%s  %s\n",
                port.direction == PortDirection::kInput ? "in" : "out", port.topic.c_str(),
                port.type.c_str(), port.qos.c_str(), port.optional ? " (optional)" : "",
                port.description.c_str());
  std::printf("\nparameters:\n");
  print_params(s.params, "  ");
  // The drivers it may load, each with its own parameters (set as <param>_params: key=value).
  for (const auto& q : s.params) {
    if (q.driver_kind.empty()) continue;
    std::vector<std::string> errors;
    const auto drivers = Catalog::drivers(q.driver_kind, c.dirs(), errors);
    std::printf(
        "\n%s: the drivers on this machine (libhubot_%s_*.so), their parameters set in "
        "%s_params:\n",
        q.name.c_str(), q.driver_kind.c_str(), q.name.c_str());
    if (drivers.empty()) std::printf("  none found\n");
    for (const auto& d : drivers) {
      std::printf("  %s: %s\n    file: %s\n", d.spec.type.c_str(), d.spec.description.c_str(),
                  d.path.c_str());
      print_params(d.spec.params, "    ");
    }
    for (const auto& e : errors) std::cerr << "error: " << e << "\n";
  }
  return 0;
}

namespace {

std::string rate_text(double bytes_per_second) {
  char buf[64];
  if (bytes_per_second >= 1e6)
    std::snprintf(buf, sizeof buf, "%.1f MB/s", bytes_per_second / 1e6);
  else if (bytes_per_second >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1f kB/s", bytes_per_second / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f B/s", bytes_per_second);
  return buf;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// The hosts, discovery and the topics that cross between hosts with their bandwidth.
void print_placement(const CheckedGraph& g) {
  std::map<std::string, int> per_host;
  for (const auto& rc : g.components) ++per_host[rc.entry->host];
  if (g.graph.hosts.empty() && per_host.size() <= 1) return;
  std::cout << "hosts:\n";
  for (const auto& h : g.graph.hosts)
    std::printf("  %-12s %-16s %d components\n", h.name.c_str(),
                h.address.empty() ? "(any address)" : h.address.c_str(), per_host[h.name]);
  if (g.graph.hosts.empty())
    for (const auto& [h, n] : per_host)
      std::printf("  %-12s %-16s %d components\n", h.c_str(), "(no address)", n);
  const auto& d = g.graph.discovery;
  if (d.server_host.empty())
    std::cout << "discovery: multicast (simple discovery)\n";
  else
    std::cout << "discovery: server " << d.id << " on host '" << d.server_host << "' at "
              << host_address(g.graph, d.server_host) << ":" << d.port << ", run by "
              << (d.external ? "'fastdds discovery -i " + std::to_string(d.id) + " -l " +
                                   host_address(g.graph, d.server_host) + " -p " +
                                   std::to_string(d.port) + "'"
                             : "'hubot launch --host " + d.server_host + "'")
              << "\n";
  const auto cs = crossings(g);
  if (cs.empty()) {
    std::cout << "no topic crosses between hosts\n";
    return;
  }
  std::cout << "topics crossing between hosts (at their declared rates; payload, and on the wire "
               "with headers):\n";
  std::map<std::string, double> per_link, wire_per_link;
  for (const auto& c : cs) {
    const std::string link = joined(c.from) + " -> " + joined(c.to);
    std::string rate = c.hz > 0 ? rate_text(c.bytes_per_second()) + ", wire " +
                                      rate_text(c.wire_bytes_per_second())
                                : "on change";
    char hz[32] = "";
    if (c.hz > 0) std::snprintf(hz, sizeof hz, "%g Hz x %.0f B", c.hz, c.bytes);
    std::printf("  %-28s %-20s %-8s %-22s %s\n", c.topic.c_str(), link.c_str(), c.qos_name.c_str(),
                hz, rate.c_str());
    per_link[link] += c.bytes_per_second() * static_cast<double>(c.to.size());
    wire_per_link[link] += c.wire_bytes_per_second() * static_cast<double>(c.to.size());
    if (c.bytes_per_second() > 10e6)
      std::cout << "    warning: " << c.topic << " takes " << rate_text(c.bytes_per_second())
                << " across the link: send images compressed (jpeg_quality) or keep their readers "
                   "on one host\n";
  }
  for (const auto& [link, bps] : per_link)
    std::cout << "  total " << link << ": " << rate_text(bps) << ", wire "
              << rate_text(wire_per_link[link]) << "\n";
}

}  // namespace

int graph_check(const std::string& file, const GraphArgs& args,
                const std::map<std::string, std::string>& host_addresses) {
  const Catalog c = Catalog::load();
  CheckedGraph g = check_graph_file(file, args, c);
  for (const auto& p : g.problems) std::cout << p.str() << "\n";
  for (const auto& w : g.warnings) std::cout << "warning: " << w.str() << "\n";
  if (!g.ok()) return 1;
  if (const auto problems = set_host_addresses(g, host_addresses); !problems.empty()) {
    for (const auto& p : problems) std::cout << p.str() << "\n";
    return 2;
  }
  std::set<std::string> topics;
  for (const auto& rc : g.components)
    for (const auto& p : rc.ports) topics.insert(p.topic);
  std::cout << file << ": ok: graph '" << g.graph.name << "', " << g.components.size()
            << " components, " << topics.size() << " topics, "
            << (g.graph.clock == ClockKind::kSimulated ? "simulated" : "wall") << " clock\n";
  // The rig: each arm's frame in the task frame (the file was checked with the graph).
  const std::string rig_file =
      g.graph.rig && g.graph.rig->value.IsScalar() ? g.graph.rig->value.Scalar() : "";
  const Rig rig = rig_of(rig_file);
  std::cout << "rig: " << rig.name << " ("
            << (rig_file.empty() ? "none named: the simulated Raven's, built in" : rig_file)
            << "); arms " << rig.arms[0].name << " in " << rig.arms[0].frame << ", "
            << rig.arms[1].name << " in " << rig.arms[1].frame << ", tool speed " << rig.tool_speed
            << " m/s\n";
  print_placement(g);
  return 0;
}

int graph_show(const std::string& file, const GraphArgs& args, const std::string& out,
               bool overwrite) {
  const Catalog c = Catalog::load();
  const CheckedGraph g = check_graph_file(file, args, c);
  for (const auto& p : g.problems) std::cerr << p.str() << "\n";
  if (!g.ok()) return 1;
  const auto dot = to_dot(g);
  if (out.empty()) {
    std::cout << dot;
    return 0;
  }
  if (const std::string why = files::refuse_output(out, {file}, overwrite); !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  files::AtomicFile f(out);
  std::string why;
  if (!(f.stream() << dot) || !f.commit(&why)) {
    std::cerr << "hubot: " << (why.empty() ? "cannot write " + out : why) << "\n";
    return 1;
  }
  return 0;
}

int type_list() {
  for (const auto& t : registered_types()) std::cout << t.name << "\n";
  return 0;
}

const TypeInfo* named_type(const std::string& name) {
  if (const TypeInfo* t = find_type(name)) return t;
  // A short name: the full name's last parts ("RobotState", "msg::RobotState").
  std::vector<const TypeInfo*> found;
  for (const auto& t : registered_types()) {
    const std::string_view full = t.name;
    if (full.size() > name.size() + 2 && full.ends_with(name) &&
        full.substr(full.size() - name.size() - 2, 2) == "::")
      found.push_back(&t);
  }
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    std::cerr << "hubot: unknown type '" << name << "' (see 'hubot type list')\n";
  } else {
    std::cerr << "hubot: type '" << name << "' is ambiguous: it may be";
    for (const auto* t : found) std::cerr << " " << t->name;
    std::cerr << "\n";
  }
  return nullptr;
}

int type_show(const std::string& type) {
  const TypeInfo* t = named_type(type);
  if (!t) return 2;
  std::cout << t->idl;
  return 0;
}

}  // namespace hubot::cli
