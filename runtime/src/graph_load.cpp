// Step 1, load: a graph file's text and its includes, args and ${NAME:-default} substituted,
// namespaces, hosts and processes applied, into the graph model (graph_steps.hpp).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "graph_steps.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/yaml_check.hpp"

namespace hubot::graph_steps {

namespace fs = std::filesystem;

namespace {

/// Where a file's entries go: its file, namespace, host and process, and the args it was given.
struct Scope {
  std::string file;
  std::string ns;
  Vars args;            ///< given by the including entry (the top file: none)
  std::string host;     ///< empty: the graph's default_host
  std::string process;  ///< empty: "main"
  bool top = false;     ///< the graph file itself, not an include
};

constexpr std::size_t kMaxIncludeDepth = 16;
/// The longest graph run, 31 years: well inside the nanosecond clock's 292.
constexpr double kMaxDurationS = 1e9;

class Loader {
 public:
  Loader(const GraphArgs& cli, Graph& graph, std::vector<Problem>& problems)
      : cli_(cli), graph_(graph), problems_(problems) {}

  void problem(const Mark& m, const std::string& msg) { problems_.push_back({m, msg}); }

  /// Loads one file's text: the graph file itself (scope.top) or an include.
  void load(const std::string& text, const Scope& scope) {
    const std::string& file = scope.file;
    const std::string& ns = scope.ns;
    const bool top = scope.top;
    YAML::Node root;
    try {
      if (const auto issue = load_checked_yaml(text, root)) {
        problem(Mark{file, issue->line, issue->column}, issue->message);
        return;
      }
    } catch (const YAML::ParserException& e) {
      problem(Mark{file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
      return;
    }
    if (!root.IsMap()) {
      problem(mark_of(root, file), "a graph file is a YAML map (graph:, components:, ...)");
      return;
    }
    static const std::set<std::string> keys = {
        "graph",    "description", "domain",    "clock",     "duration",     "default_host",
        "hosts",    "discovery",   "security",  "args",      "qos_profiles", "qos_overrides",
        "external", "rig",         "processes", "components"};
    // Any other key holding a map is a parameter section the components may declare
    // (ComponentSpec::graph_section): which are declared, the resolve step knows.
    std::vector<std::pair<std::string, YAML::Node>> sections;
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      if (keys.count(key)) continue;
      if (kv.second.IsMap())
        sections.emplace_back(key, kv.first);
      else
        problem(mark_of(kv.first, file), "unknown key '" + key +
                                             "' (expected one of: " + join_names(keys) +
                                             ", or a parameter section of the components, a map)");
    }

    // Arguments: what the includer gave, then the command line, then this file's defaults.
    Vars vars = scope.args;
    for (const auto& [k, v] : cli_) vars.emplace(k, v);
    file_ = file;
    vars_ = &vars;
    if (const auto args = root["args"]) {
      if (!args.IsMap()) {
        problem(mark_of(args, file), "'args' is a map of argument names to default values");
      } else {
        for (const auto& kv : args) {
          const auto name = kv.first.as<std::string>();
          declared_args_.insert(name);
          const YAML::Node def = kv.second.IsMap() ? kv.second["default"] : kv.second;
          // A default is read as any value is (${NAME} of an argument before it or of the
          // environment), only when no one gave the argument: one left unset is an error.
          if (def && def.IsScalar() && !vars.count(name))
            vars.emplace(name, subst_text(def.Scalar(), mark_of(def, file)));
          const bool listed = std::any_of(graph_.args.begin(), graph_.args.end(),
                                          [&](const GraphArg& a) { return a.name == name; });
          if (!scope.args.count(name) && !listed) {
            const YAML::Node about = kv.second.IsMap() ? kv.second["description"] : YAML::Node();
            graph_.args.push_back({name,
                                   def && def.IsScalar() ? with_file_dir(def.Scalar(), file) : "",
                                   about && about.IsScalar() ? about.Scalar() : "", file});
          }
        }
      }
    }

    if (top) {
      graph_.name = scalar(root["graph"], "");
      if (graph_.name.empty()) problem(Mark{file, 1, 1}, "missing 'graph:' (the graph's name)");
      if (const auto d = root["domain"]) {
        const auto s = scalar(d, "0");
        const auto v = to_number(s);
        if (!v || *v != std::floor(*v) || *v < 0 || *v > 232)
          problem(mark_of(d, file), "domain must be an integer in [0, 232], got '" + s + "'");
        else
          graph_.domain = static_cast<int>(*v);
      }
      if (const auto c = root["clock"]) {
        const auto s = scalar(c, "wall");
        if (s == "wall")
          graph_.clock = ClockKind::kWall;
        else if (s == "sim" || s == "simulated")
          graph_.clock = ClockKind::kSimulated;
        else
          problem(mark_of(c, file), "clock must be 'wall' or 'sim', got '" + s + "'");
      }
      if (const auto d = root["duration"]) {
        const auto s = scalar(d, "");
        const auto v = to_number(s);
        if (!v || !(*v > 0) || !(*v <= kMaxDurationS))
          problem(mark_of(d, file), "duration must be a positive number of seconds, at most " +
                                        std::to_string(static_cast<long long>(kMaxDurationS)) +
                                        " (the clock's range), got '" + s + "'");
        else
          graph_.duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*v * 1e9));
      }
      graph_.default_host = scalar(root["default_host"], "local");
    }
    for (const char* key : {"hosts", "discovery", "security"})
      if (root[key] && !top)
        problem(mark_of(root[key], file),
                std::string("'") + key +
                    "' is the whole rig's: it goes in the graph file itself, not in an include");
    if (top) {
      hosts(root["hosts"]);
      discovery(root["discovery"]);
      security(root["security"]);
    }

    if (const auto profiles = root["qos_profiles"]) {
      if (!profiles.IsMap()) {
        problem(mark_of(profiles, file), "'qos_profiles' is a map of profile names to profiles");
      } else {
        std::set<std::string> here;
        for (const auto& kv : profiles) here.insert(kv.first.as<std::string>());
        for (const auto& kv : profiles) {
          const auto name = kv.first.as<std::string>();
          if (kv.second.IsMap() && kv.second["base"] && kv.second["base"].IsScalar()) {
            const std::string base = kv.second["base"].Scalar();
            if (here.count(base) && !graph_.profiles.count(base)) {
              problem(mark_of(kv.second["base"], file),
                      "QoS profile '" + name + "': its base '" + base + "' is " +
                          (base == name ? "itself" : "defined after it") +
                          " (a cycle?): a base is defined before the profiles built on it");
              continue;
            }
          }
          std::string err;
          auto q = parse_qos(substituted(kv.second), graph_.profiles, err);
          if (!q)
            problem(mark_of(kv.second, file), "QoS profile '" + name + "': " + err);
          else
            graph_.profiles[name] = *q;
        }
      }
    }
    if (const auto overrides = root["qos_overrides"]) {
      if (!overrides.IsMap()) {
        problem(mark_of(overrides, file), "'qos_overrides' is a map of topics to QoS profiles");
      } else {
        for (const auto& kv : overrides)
          graph_.qos_overrides.push_back({resolve_topic(subst(kv.first), ns),
                                          substituted(kv.second), mark_of(kv.first, file)});
      }
    }
    for (const auto& [section, key_node] : sections) {
      if (!top) {
        problem(mark_of(key_node, file),
                "'" + section +
                    "' is the whole graph's: it goes in the graph file itself, not in an include");
        continue;
      }
      graph_.section_marks[section] = mark_of(key_node, file);
      auto& settings = graph_.sections[section];
      for (const auto& kv : root[section])
        settings.push_back(
            {kv.first.as<std::string>(), substituted(kv.second), mark_of(kv.first, file)});
    }
    if (const auto rig = root["rig"]) {
      if (!top)
        problem(mark_of(rig, file),
                "'rig' is the whole graph's: it goes in the graph file itself, not in an include");
      else if (!rig.IsScalar())
        problem(mark_of(rig, file), "'rig' names the rig file (launch_configs/rigs/*.yaml)");
      else
        graph_.rig = ComponentEntry::Setting{"rig", substituted(rig), mark_of(rig, file)};
    }
    if (const auto procs = root["processes"]) processes(procs, top);
    if (const auto ext = root["external"]) {
      if (!ext.IsSequence()) {
        problem(mark_of(ext, file),
                "'external' is a list of topics that come from outside the graph");
      } else {
        for (const auto& t : ext)
          graph_.external.push_back({resolve_topic(subst(t), ns), YAML::Node(), mark_of(t, file)});
      }
    }

    const auto comps = root["components"];
    if (!comps) {
      if (top) problem(Mark{file, 1, 1}, "missing 'components:' (the list of components)");
      return;
    }
    if (!comps.IsSequence()) {
      problem(mark_of(comps, file), "'components' is a list");
      return;
    }
    for (const auto& c : comps) {
      file_ = file;
      vars_ = &vars;
      if (!c.IsMap()) {
        problem(mark_of(c, file), "a component entry is a map (name:, type:, ...)");
        continue;
      }
      if (c["include"])
        include(c, scope);
      else
        component(c, scope);
    }
  }

  void finish() {
    for (const auto& [k, v] : cli_)
      if (!declared_args_.count(k) && !used_vars_.count(k))
        problem(Mark{graph_.file, 0, 0},
                "argument '" + k + "' given with --arg is not declared under 'args:' (declared: " +
                    (declared_args_.empty() ? std::string("none") : join_names(declared_args_)) +
                    ")");
  }

 private:
  void include(const YAML::Node& c, const Scope& outer) {
    const std::string& file = outer.file;
    static const std::set<std::string> keys = {"include", "namespace", "args", "host", "process"};
    check_keys(c, keys, "an include entry");
    const auto rel = subst(c["include"]);
    fs::path path =
        fs::path(rel).is_absolute() ? fs::path(rel) : fs::path(file).parent_path() / rel;
    const Mark m = mark_of(c["include"], file);
    std::string text;
    try {
      text = files::read_text(path.string(),
                              files::kMaxYamlBytes);  // regular files of graph size only
    } catch (const std::exception& e) {
      problem(m, std::string("cannot include: ") + e.what());
      return;
    }
    const auto canonical = fs::weakly_canonical(path).string();
    for (const auto& s : stack_)
      if (s == canonical) {
        problem(m, "include cycle: '" + path.string() + "' includes itself");
        return;
      }
    if (stack_.size() >= kMaxIncludeDepth) {
      problem(m, "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
      return;
    }
    std::stringstream ss;
    ss << text;
    Scope inner;
    inner.file = path.string();
    if (const auto a = c["args"]) {
      if (!a.IsMap())
        problem(mark_of(a, file), "'args' of an include is a map");
      else
        for (const auto& kv : a) inner.args[kv.first.as<std::string>()] = subst(kv.second);
    }
    inner.ns = join_ns(outer.ns, c["namespace"] ? subst(c["namespace"]) : "");
    inner.host = c["host"] ? subst(c["host"]) : outer.host;
    inner.process = c["process"] ? subst(c["process"]) : outer.process;
    stack_.push_back(canonical);
    const Vars* saved = vars_;
    load(ss.str(), inner);
    vars_ = saved;
    file_ = file;
    stack_.pop_back();
  }

  void component(const YAML::Node& c, const Scope& scope) {
    const std::string& file = scope.file;
    const std::string& host = scope.host;
    const std::string& process = scope.process;
    static const std::set<std::string> keys = {"name",       "type",   "host",       "process",
                                               "namespace",  "params", "remap",      "qos",
                                               "own_thread", "thread", "description"};
    check_keys(c, keys, "a component entry");
    ComponentEntry e;
    e.mark = mark_of(c, file);
    e.name = subst(c["name"]);
    if (!c["name"])
      problem(e.mark, "component entry without 'name:'");
    else if (!valid_identifier(e.name))
      problem(mark_of(c["name"], file),
              "component name '" + e.name + "' may hold only letters, digits, '_' and '-'");
    e.type = subst(c["type"]);
    e.type_mark = c["type"] ? mark_of(c["type"], file) : e.mark;
    if (!c["type"])
      problem(e.mark, "component '" + e.name + "' has no 'type:'");
    else if (e.type.empty())
      problem(e.type_mark, "component '" + e.name + "' has an empty 'type:'");
    e.ns = join_ns(scope.ns, c["namespace"] ? subst(c["namespace"]) : "");
    e.host = c["host"] ? subst(c["host"]) : (host.empty() ? graph_.default_host : host);
    e.process = c["process"] ? subst(c["process"]) : (process.empty() ? "main" : process);
    if (const auto t = c["own_thread"]) {
      const auto s = subst(t);
      if (s == "true" || s == "false")
        e.own_thread = s == "true";
      else
        problem(mark_of(t, file), "own_thread must be true or false, got '" + s + "'");
    }
    if (const auto t = c["thread"]) {
      e.thread = subst(t);
      if (!valid_identifier(e.thread))
        problem(mark_of(t, file), "thread '" + e.thread + "' of component '" + e.name +
                                      "': a thread name of letters, digits, '_' and '-'");
      else if (e.own_thread == false)
        problem(mark_of(t, file),
                "component '" + e.name + "' has 'thread: " + e.thread +
                    "' and 'own_thread: false': a thread of the runtime's, or the "
                    "delivering thread (remove one)");
    }
    auto settings = [&](const char* key, std::vector<ComponentEntry::Setting>& out) {
      const auto n = c[key];
      if (!n) return;
      if (!n.IsMap()) {
        problem(mark_of(n, file),
                std::string("'") + key + "' of component '" + e.name + "' is a map");
        return;
      }
      for (const auto& kv : n)
        out.push_back(
            {kv.first.as<std::string>(), substituted(kv.second), mark_of(kv.first, file)});
    };
    settings("params", e.params);
    settings("remap", e.remaps);
    settings("qos", e.qos);
    graph_.components.push_back(std::move(e));
  }

  /// `hosts: {NAME: ADDRESS}` or `hosts: {NAME: {address: ADDRESS, description: ...}}`.
  void hosts(const YAML::Node& n) {
    if (!n) return;
    if (!n.IsMap()) {
      problem(mark_of(n, file_),
              "'hosts' is a map of host names to their addresses (console: 10.0.0.1)");
      return;
    }
    for (const auto& kv : n) {
      HostEntry h;
      h.name = kv.first.as<std::string>();
      h.mark = mark_of(kv.first, file_);
      if (!valid_identifier(h.name))
        problem(h.mark, "host name '" + h.name + "' may hold only letters, digits, '_' and '-'");
      YAML::Node address = kv.second;
      if (kv.second.IsMap()) {
        check_keys(kv.second, {"address", "description"}, "host '" + h.name + "'");
        address = kv.second["address"];
      }
      h.address = address && !address.IsNull() ? subst(address) : "";
      if (!h.address.empty() && !valid_ipv4(h.address))
        problem(mark_of(address, file_), "host '" + h.name + "': address '" + h.address +
                                             "' is not an IPv4 address (a.b.c.d)");
      graph_.hosts.push_back(std::move(h));
    }
  }

  /// `discovery: {server: HOST, port: 11811, id: 0, external: false}`.
  void discovery(const YAML::Node& n) {
    if (!n) return;
    if (!n.IsMap()) {
      problem(mark_of(n, file_),
              "'discovery' is a map: server (a host of 'hosts:'), port, id, external");
      return;
    }
    check_keys(n, {"server", "port", "id", "external"}, "'discovery'");
    auto& d = graph_.discovery;
    d.mark = mark_of(n, file_);
    d.server_host = scalar(n["server"], "");  // empty (an argument left empty): multicast
    auto integer = [&](const char* key, int lo, int hi, int& out) {
      if (!n[key]) return;
      const auto s = scalar(n[key], "");
      const auto v = to_number(s);
      if (!v || *v != std::floor(*v) || *v < lo || *v > hi)
        problem(mark_of(n[key], file_), std::string("discovery: '") + key +
                                            "' must be an integer in [" + std::to_string(lo) +
                                            ", " + std::to_string(hi) + "], got '" + s + "'");
      else
        out = static_cast<int>(*v);
    };
    integer("port", 1, 65535, d.port);
    integer("id", 0, 255, d.id);
    if (n["external"]) {
      const auto s = scalar(n["external"], "false");
      if (s != "true" && s != "false")
        problem(mark_of(n["external"], file_),
                "discovery: 'external' must be true or false, got '" + s + "'");
      d.external = s == "true";
    }
  }

  void processes(const YAML::Node& n, bool top) {
    if (!top)
      return problem(
          mark_of(n, file_),
          "'processes' is the whole graph's: it goes in the graph file itself, not in an include");
    if (!n.IsMap())
      return problem(mark_of(n, file_),
                     "'processes' is a map of process names to {on_exit: restart | alarm | "
                     "stop_graph, max_restarts: N}");
    for (const auto& kv : n) {
      ProcessPolicy p;
      p.name = subst(kv.first);
      p.mark = mark_of(kv.first, file_);
      const YAML::Node& v = kv.second;
      if (!v.IsMap()) {
        problem(mark_of(v, file_),
                "process '" + p.name +
                    "': a map {on_exit: restart | alarm | stop_graph, max_restarts: N}");
        continue;
      }
      check_keys(v, {"on_exit", "max_restarts"}, "process '" + p.name + "'");
      if (v["on_exit"]) {
        const std::string e = scalar(v["on_exit"], "");
        if (e == "alarm")
          p.on_exit = OnExit::kAlarm;
        else if (e == "restart")
          p.on_exit = OnExit::kRestart;
        else if (e == "stop_graph")
          p.on_exit = OnExit::kStopGraph;
        else
          problem(mark_of(v["on_exit"], file_),
                  "process '" + p.name + "': on_exit must be restart, alarm or stop_graph, got '" +
                      e + "'");
      }
      if (v["max_restarts"]) {
        const std::string s = scalar(v["max_restarts"], "");
        const auto x = to_number(s);
        if (!x || *x != std::floor(*x) || *x < 0 || *x > 100)
          problem(mark_of(v["max_restarts"], file_),
                  "process '" + p.name + "': max_restarts must be an integer in [0, 100], got '" +
                      s + "'");
        else
          p.max_restarts = static_cast<int>(*x);
      }
      graph_.processes.push_back(p);
    }
  }

  void security(const YAML::Node& n) {
    if (!n) return;
    if (!n.IsMap()) {
      problem(mark_of(n, file_),
              "'security' is a map: keys (the folder 'hubot security init' wrote)");
      return;
    }
    check_keys(n, {"keys"}, "'security'");
    graph_.security.mark = mark_of(n, file_);
    graph_.security.keys = scalar(n["keys"], "");  // empty (an argument left empty): not secured
  }

  void check_keys(const YAML::Node& c, const std::set<std::string>& keys, const std::string& what) {
    for (const auto& kv : c) {
      const auto key = kv.first.as<std::string>();
      if (!keys.count(key))
        problem(mark_of(kv.first, file_), "unknown key '" + key + "' in " + what +
                                              " (expected one of: " + join_names(keys) + ")");
    }
  }

  std::string scalar(const YAML::Node& n, const std::string& def) {
    if (!n) return def;
    if (!n.IsScalar()) {
      problem(mark_of(n, file_), "expected a single value");
      return def;
    }
    return subst(n);
  }

  std::string subst(const YAML::Node& n) {
    if (!n) return "";
    if (!n.IsScalar()) {
      problem(mark_of(n, file_), "expected a single value");
      return "";
    }
    return subst_text(n.Scalar(), mark_of(n, file_));
  }

  /// `${FILE_DIR}` in an argument's default is the folder of the file that declares it.
  static std::string with_file_dir(std::string text, const std::string& file) {
    const std::string key = "${FILE_DIR}",
                      dir = fs::absolute(fs::path(file)).parent_path().string();
    for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + dir.size()))
      text.replace(at, key.size(), dir);
    return text;
  }

  /// ${NAME} and ${NAME:-default}: include args, --arg, args: defaults, then the environment;
  /// ${FILE_DIR} is the folder of the file being read (files beside a graph).
  std::string subst_text(const std::string& s, const Mark& m) {
    std::string out;
    std::size_t i = 0;
    while (i < s.size()) {
      const auto start = s.find("${", i);
      if (start == std::string::npos) {
        out += s.substr(i);
        break;
      }
      out += s.substr(i, start - i);
      const auto end = s.find('}', start);
      if (end == std::string::npos) {
        problem(m, "unterminated '${' in '" + s + "'");
        return out;
      }
      const std::string body = s.substr(start + 2, end - start - 2);
      const auto sep = body.find(":-");
      const std::string name = body.substr(0, sep);
      if (!valid_identifier(name) || name.find('-') != std::string::npos) {
        problem(m, "'${" + body +
                       "}' names no argument: write ${NAME} or ${NAME:-default}, NAME of letters, "
                       "digits and '_'");
        i = end + 1;
        continue;
      }
      if (name == "FILE_DIR") {  // built in: the folder of the file this value is written in
        out += with_file_dir("${FILE_DIR}", file_);
        i = end + 1;
        continue;
      }
      used_vars_.insert(name);
      if (auto it = vars_->find(name); it != vars_->end()) {
        out += it->second;
      } else if (const char* env = std::getenv(name.c_str())) {
        out += env;
      } else if (sep != std::string::npos) {
        out += body.substr(sep + 2);
      } else {
        problem(m, "'${" + name + "}' is not set: give --arg " + name +
                       "=VALUE, declare it under 'args:', set the environment variable, or write "
                       "${" +
                       name + ":-default}");
      }
      i = end + 1;
    }
    return out;
  }

  YAML::Node substituted(const YAML::Node& n) {
    if (!n) return n;
    if (n.IsScalar()) {
      YAML::Node out(subst_text(n.Scalar(), mark_of(n, file_)));
      return out;
    }
    if (n.IsSequence()) {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : n) out.push_back(substituted(e));
      return out;
    }
    if (n.IsMap()) {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& kv : n) out[kv.first.as<std::string>()] = substituted(kv.second);
      return out;
    }
    return n;
  }

  const GraphArgs& cli_;
  Graph& graph_;
  std::vector<Problem>& problems_;
  std::string file_;
  const Vars* vars_ = nullptr;
  std::vector<std::string> stack_;
  std::set<std::string> declared_args_;
  std::set<std::string> used_vars_;
};

}  // namespace

void load(const std::string& text, const GraphArgs& args, Graph& graph,
          std::vector<Problem>& problems) {
  Loader loader(args, graph, problems);
  Scope top;
  top.file = graph.file;
  top.top = true;
  loader.load(text, top);
  loader.finish();
}

}  // namespace hubot::graph_steps
