// Step 2, resolve: each component of the graph model against the catalog — its plugin, its
// parameters checked against their specs, its remaps, each port's topic and QoS profile with
// the graph's overrides (graph_steps.hpp).
#include <set>

#include "graph_steps.hpp"
#include "hubot/core/rig_file.hpp"
#include "hubot/runtime/catalog.hpp"

namespace hubot::graph_steps {

void resolve(CheckedGraph& cg, const Catalog& catalog) {
  Graph& g = cg.graph;
  auto problem = [&](const Mark& m, const std::string& msg) { cg.problems.push_back({m, msg}); };

  // The graph's parameter sections, each checked once against its declaration: that of the
  // first type of this graph that declares it (the others must declare it alike), else of the
  // first type of the catalog that does.
  std::set<std::string> used;
  for (const auto& e : g.components) used.insert(e.type);
  std::map<std::string, std::map<std::string, const ParamSpec*>> declared;  // section, parameter
  std::map<std::string, std::string> declared_by;
  for (const bool of_graph : {true, false})
    for (const auto& plugin : catalog.plugins()) {
      if (used.count(plugin.spec.type) != static_cast<std::size_t>(of_graph)) continue;
      for (const auto& p : plugin.spec.params) {
        if (p.section.empty() || p.section == kRigSection) continue;
        const auto by = declared_by.emplace(p.section, plugin.spec.type).first->second;
        if (by != plugin.spec.type) {
          if (!of_graph) continue;  // declared by a type of this graph already
          const auto d = declared[p.section].find(p.name);
          if (d == declared[p.section].end() || d->second->type != p.type ||
              d->second->default_value != p.default_value || d->second->min != p.min ||
              d->second->max != p.max || d->second->size != p.size)
            problem(g.section_marks.count(p.section) ? g.section_marks.at(p.section)
                                                     : Mark{g.file, 1, 1},
                    "component type '" + plugin.spec.type + "' declares '" + p.section + "." +
                        p.name + "' unlike '" + by +
                        "': a section has one declaration for every component");
          continue;
        }
        declared[p.section][p.name] = &p;
      }
    }
  std::map<std::string, ParamValue> shared;  // parameter: value (names are unique across sections)
  for (const auto& [section, settings] : g.sections) {
    const auto found = declared.find(section);
    if (found == declared.end()) {
      std::set<std::string> known;
      for (const auto& [s, params] : declared) known.insert(s);
      problem(
          g.section_marks.at(section),
          "unknown key '" + section + "': no component declares a section of that name (" +
              (known.empty() ? std::string("none does") : "the sections: " + join_names(known)) +
              ")");
      continue;
    }
    for (const auto& s : settings) {
      const auto p = found->second.find(s.key);
      if (p == found->second.end()) {
        std::set<std::string> names;
        for (const auto& [n, spec] : found->second) names.insert(n);
        problem(s.mark, "'" + section + "' has no parameter '" + s.key +
                            "' (it holds: " + join_names(names) + ")");
        continue;
      }
      std::string err;
      if (auto v = parse_param(*p->second, s.value, err))
        shared[s.key] = *v;
      else
        problem(s.mark, section + " parameter '" + s.key + "' " + err);
    }
  }

  // The rig file, read and checked once: a bad one stops the graph here, by line and key.
  if (g.rig) {
    const std::string file = g.rig->value.IsScalar() ? g.rig->value.Scalar() : "";
    if (file.empty()) {
      problem(g.rig->mark, "'rig' names the rig file (launch_configs/rigs/*.yaml)");
    } else {
      try {
        (void)load_rig_file(file);
        shared[kRigSection] = ParamValue{std::string(file)};
      } catch (const RigFileError& e) {
        problem(g.rig->mark, e.what());
      }
    }
  }

  // Process policies name processes of the graph.
  {
    std::set<std::string> known;
    for (const auto& e : g.components) {
      known.insert(e.process);
      known.insert(e.host + "/" + e.process);
    }
    for (const auto& p : g.processes)
      if (!known.count(p.name)) {
        std::set<std::string> names;
        for (const auto& e : g.components) names.insert(e.process);
        problem(p.mark, "processes: no process '" + p.name +
                            "' in the graph (its processes: " + join_names(names) + ")");
      }
  }

  std::map<std::string, const ComponentEntry*> by_name;
  for (const auto& e : g.components) {
    if (!e.name.empty()) {
      auto [it, fresh] = by_name.emplace(e.full_name(), &e);
      if (!fresh)
        problem(e.mark, "duplicate component name '" + e.full_name() + "' (first defined at " +
                            it->second->mark.str() + ")");
    }
    if (e.type.empty()) continue;
    const PluginInfo* plugin = catalog.find(e.type);
    if (!plugin) {
      problem(e.type_mark,
              "unknown component type '" + e.type + "' (available: " + catalog.type_list() + ")");
      continue;
    }
    const ComponentSpec& spec = plugin->spec;
    const std::string who = "component '" + e.full_name() + "' (" + e.type + ")";
    ResolvedComponent rc;
    rc.entry = &e;
    rc.plugin = plugin;
    rc.own_thread = !e.thread.empty() || e.own_thread.value_or(spec.own_thread);
    rc.thread = e.thread;
    for (const auto& p : spec.params) {
      rc.params[p.name] = p.default_value;
      if (auto it = shared.find(p.name); !p.section.empty() && it != shared.end())
        rc.params[p.name] = it->second;
    }
    for (const auto& s : e.params) {
      const ParamSpec* ps = spec.find_param(s.key);
      if (!ps) {
        std::set<std::string> names;
        for (const auto& p : spec.params) names.insert(p.name);
        problem(s.mark, who + " has no parameter '" + s.key + "' (parameters: " +
                            (names.empty() ? std::string("none") : join_names(names)) + ")");
        continue;
      }
      if (ps->section == kRigSection) {
        problem(
            s.mark,
            "parameter 'rig' of " + who +
                " is the graph's rig file, one for every component: name it once as 'rig: FILE'");
        continue;
      }
      if (!ps->section.empty()) {
        problem(s.mark, "parameter '" + s.key + "' of " + who + " is the graph's '" + ps->section +
                            "' section's, one for every component: set it once under '" +
                            ps->section + ":'");
        continue;
      }
      std::string err;
      auto v = parse_param(*ps, s.value, err);
      if (!v)
        problem(s.mark, "parameter '" + s.key + "' of " + who + " " + err);
      else
        rc.params[s.key] = *v;
    }
    // A driver the component loads by name: its settings checked against its own declaration,
    // when it is on this machine (a graph is often checked away from the host that runs it).
    for (const auto& p : spec.params) {
      if (p.driver_kind.empty()) continue;
      const auto* name = std::get_if<std::string>(&rc.params[p.name]);
      const auto* settings = std::get_if<std::vector<std::string>>(&rc.params[p.name + "_params"]);
      if (!name || !settings) continue;
      Mark at = e.mark;
      for (const auto& s : e.params)
        if (s.key == p.name + "_params") at = s.mark;
      std::string why;
      const std::string path = Catalog::find_driver(p.driver_kind, *name, catalog.dirs(), why);
      if (path.empty()) {
        cg.warnings.push_back({at, who + ": " + p.name + " '" + *name + "': " + why +
                                       ": its parameters are not checked here"});
        continue;
      }
      const auto driver = Catalog::describe_driver(p.driver_kind, path, why);
      if (!driver) {
        cg.warnings.push_back({at, who + ": " + p.name + " '" + *name + "' (" + path + "): " + why +
                                       ": its parameters are not checked here"});
        continue;
      }
      std::vector<std::string> faults;
      (void)driver_params(driver->spec, *settings, faults);
      for (const auto& f : faults) problem(at, who + ": " + p.name + "_params: " + f);
    }
    std::map<std::string, std::string> remap;
    for (const auto& r : e.remaps) {
      if (!spec.find_port(r.key)) {
        std::set<std::string> names;
        for (const auto& p : spec.ports) names.insert(p.topic);
        problem(r.mark, "remap of '" + r.key + "': " + who + " has no port '" + r.key +
                            "' (ports: " + join_names(names) + ")");
        continue;
      }
      remap[r.key] = r.value.IsScalar() ? r.value.Scalar() : "";
    }
    std::map<std::string, QosProfile> port_qos;
    for (const auto& q : e.qos) {
      if (!spec.find_port(q.key)) {
        problem(q.mark, "qos of '" + q.key + "': " + who + " has no port '" + q.key + "'");
        continue;
      }
      std::string err;
      auto profile = parse_qos(q.value, g.profiles, err);
      if (!profile)
        problem(q.mark, "qos of '" + q.key + "' of " + who + ": " + err);
      else
        port_qos[q.key] = *profile;
    }
    for (const auto& p : spec.ports) {
      ResolvedPort rp;
      rp.spec = p;
      rp.mark = e.mark;
      for (const auto& r : e.remaps)
        if (r.key == p.topic) rp.mark = r.mark;
      const auto it = remap.find(p.topic);
      rp.topic = resolve_topic(it != remap.end() ? it->second : p.topic, e.ns);
      if (!valid_topic(rp.topic)) {
        problem(rp.mark, "topic '" + rp.topic + "' of " + who +
                             " is not a valid topic name (letters, digits, '_', '/')");
        continue;
      }
      rp.qos_name = p.qos;
      auto profile_it = g.profiles.find(p.qos);
      if (profile_it == g.profiles.end()) {
        problem(e.type_mark,
                who + " port '" + p.topic + "' uses unknown QoS profile '" + p.qos + "'");
        continue;
      }
      rp.qos = profile_it->second;
      for (const auto& o : g.qos_overrides) {
        if (o.key != rp.topic) continue;
        std::string err;
        auto q = parse_qos(o.value, g.profiles, err);
        if (!q) {
          problem(o.mark, "qos override of '" + o.key + "': " + err);
        } else {
          rp.qos = *q;
          rp.qos_name = o.value.IsScalar() ? o.value.Scalar() : "override";
        }
      }
      if (auto q = port_qos.find(p.topic); q != port_qos.end()) {
        rp.qos = q->second;
        rp.qos_name = "component override";
      }
      if (p.sole_writer)
        rp.qos.single_writer = true;  // a declared rule, which no QoS override lifts
      rc.ports.push_back(std::move(rp));
    }
    cg.components.push_back(std::move(rc));
  }
  // A topic whose writer declares itself its sole writer: every reader of it guards it, in
  // the graph (the topic as remapped) and wherever its writer is not in the graph (a port of
  // the name some component of the catalog declares so). A recorder's or a bridge's generic
  // readers keep every writer's samples.
  std::set<std::string> sole, sole_ports;
  for (const auto& c : cg.components)
    for (const auto& rp : c.ports)
      if (rp.spec.direction == PortDirection::kOutput && rp.spec.sole_writer) sole.insert(rp.topic);
  for (const auto& plugin : catalog.plugins())
    for (const auto& p : plugin.spec.ports)
      if (p.direction == PortDirection::kOutput && p.sole_writer) sole_ports.insert(p.topic);
  for (auto& c : cg.components)
    for (auto& rp : c.ports)
      if (rp.spec.direction == PortDirection::kInput &&
          (sole.count(rp.topic) || sole_ports.count(rp.spec.topic)))
        rp.qos.single_writer = true;
}

}  // namespace hubot::graph_steps

namespace hubot {

const char* on_exit_name(OnExit e) {
  switch (e) {
    case OnExit::kAlarm:
      return "alarm";
    case OnExit::kRestart:
      return "restart";
    case OnExit::kStopGraph:
      return "stop_graph";
  }
  return "alarm";
}

ProcessPolicy Graph::policy_of(const std::string& host, const std::string& process) const {
  for (const auto& p : processes)
    if (p.name == host + "/" + process) return p;
  for (const auto& p : processes)
    if (p.name == process) return p;
  ProcessPolicy none;
  none.name = process;
  return none;
}

}  // namespace hubot
