// Graph files: loading with includes, ${NAME:-default} substitution, namespaces and QoS
// profiles; checking against the catalog. Problems are collected, not thrown, so that
// `hubot graph check` can print them all.
#include "hubot/files.hpp"
#include "hubot/yaml_check.hpp"
#include "hubot/runtime/graph.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "hubot/runtime/catalog.hpp"

namespace fs = std::filesystem;

namespace hubot {

std::string Mark::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string Problem::str() const { return mark.str() + ": " + message; }

std::string ComponentEntry::full_name() const { return ns.empty() ? name : ns + "/" + name; }

namespace {

Mark mark_of(const YAML::Node& n, const std::string& file) {
  const auto m = n.Mark();
  if (m.line < 0) return Mark{file, 0, 0};
  return Mark{file, m.line + 1, m.column + 1};
}

std::string join_names(const std::set<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool valid_identifier(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

bool valid_topic(const std::string& s) {
  if (s.empty() || s.back() == '/' || s.find("//") != std::string::npos) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) return false;
  return true;
}

std::string join_ns(const std::string& outer, const std::string& inner) {
  if (inner.empty()) return outer;
  if (inner[0] == '/') return inner.substr(1);
  if (outer.empty()) return inner;
  return outer + "/" + inner;
}

std::string resolve_topic(const std::string& name, const std::string& ns) {
  if (!name.empty() && name[0] == '/') return name.substr(1);
  return join_ns(ns, name);
}

std::optional<double> to_number(const std::string& s) {
  double v = 0;
  const char* b = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(b, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

using Vars = std::map<std::string, std::string>;

constexpr std::size_t kMaxIncludeDepth = 16;

class Loader {
 public:
  Loader(const GraphArgs& cli, Graph& graph, std::vector<Problem>& problems)
      : cli_(cli), graph_(graph), problems_(problems) {}

  void problem(const Mark& m, const std::string& msg) { problems_.push_back({m, msg}); }

  /// Loads one file's text. `top` for the graph file itself.
  void load(const std::string& text, const std::string& file, const std::string& ns,
            const Vars& given, const std::string& host, const std::string& process, bool top) {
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
        "graph", "description", "domain", "clock", "duration", "default_host", "args",
        "qos_profiles", "qos_overrides", "external", "components"};
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      if (!keys.count(key))
        problem(mark_of(kv.first, file), "unknown key '" + key + "' (expected one of: " +
                                             join_names(keys) + ")");
    }

    // Arguments: what the includer gave, then the command line, then this file's defaults.
    Vars vars = given;
    for (const auto& [k, v] : cli_) vars.emplace(k, v);
    if (const auto args = root["args"]) {
      if (!args.IsMap()) {
        problem(mark_of(args, file), "'args' is a map of argument names to default values");
      } else {
        for (const auto& kv : args) {
          const auto name = kv.first.as<std::string>();
          declared_args_.insert(name);
          const YAML::Node def = kv.second.IsMap() ? kv.second["default"] : kv.second;
          if (def && def.IsScalar()) vars.emplace(name, def.Scalar());
        }
      }
    }
    file_ = file;
    vars_ = &vars;

    if (top) {
      graph_.name = scalar(root["graph"], "");
      if (graph_.name.empty())
        problem(Mark{file, 1, 1}, "missing 'graph:' (the graph's name)");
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
        if (!v || !(*v > 0) || !std::isfinite(*v))
          problem(mark_of(d, file), "duration must be a positive number of seconds, got '" + s + "'");
        else
          graph_.duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*v * 1e9));
      }
      graph_.default_host = scalar(root["default_host"], "local");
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
                          (base == name ? "itself" : "defined after it") + " (a cycle?): a base is defined before the profiles built on it");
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
    if (const auto ext = root["external"]) {
      if (!ext.IsSequence()) {
        problem(mark_of(ext, file), "'external' is a list of topics that come from outside the graph");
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
        include(c, file, ns, host, process);
      else
        component(c, file, ns, host, process);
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
  void include(const YAML::Node& c, const std::string& file, const std::string& ns,
               const std::string& host, const std::string& process) {
    static const std::set<std::string> keys = {"include", "namespace", "args", "host", "process"};
    check_keys(c, keys, "an include entry");
    const auto rel = subst(c["include"]);
    fs::path path = fs::path(rel).is_absolute() ? fs::path(rel) : fs::path(file).parent_path() / rel;
    const Mark m = mark_of(c["include"], file);
    std::string text;
    try {
      text = files::read_text(path.string(), files::kMaxYamlBytes);  // regular files of graph size only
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
    Vars given;
    if (const auto a = c["args"]) {
      if (!a.IsMap())
        problem(mark_of(a, file), "'args' of an include is a map");
      else
        for (const auto& kv : a) given[kv.first.as<std::string>()] = subst(kv.second);
    }
    const auto inner_ns = join_ns(ns, c["namespace"] ? subst(c["namespace"]) : "");
    const auto inner_host = c["host"] ? subst(c["host"]) : host;
    const auto inner_process = c["process"] ? subst(c["process"]) : process;
    stack_.push_back(canonical);
    const Vars* saved = vars_;
    load(ss.str(), path.string(), inner_ns, given, inner_host, inner_process, false);
    vars_ = saved;
    file_ = file;
    stack_.pop_back();
  }

  void component(const YAML::Node& c, const std::string& file, const std::string& ns,
                 const std::string& host, const std::string& process) {
    static const std::set<std::string> keys = {"name", "type", "host", "process", "namespace",
                                               "params", "remap", "qos", "own_thread",
                                               "description"};
    check_keys(c, keys, "a component entry");
    ComponentEntry e;
    e.mark = mark_of(c, file);
    e.name = subst(c["name"]);
    if (!c["name"])
      problem(e.mark, "component entry without 'name:'");
    else if (!valid_identifier(e.name))
      problem(mark_of(c["name"], file), "component name '" + e.name +
                                            "' may hold only letters, digits, '_' and '-'");
    e.type = subst(c["type"]);
    e.type_mark = c["type"] ? mark_of(c["type"], file) : e.mark;
    if (!c["type"])
      problem(e.mark, "component '" + e.name + "' has no 'type:'");
    else if (e.type.empty())
      problem(e.type_mark, "component '" + e.name + "' has an empty 'type:'");
    e.ns = join_ns(ns, c["namespace"] ? subst(c["namespace"]) : "");
    e.host = c["host"] ? subst(c["host"]) : (host.empty() ? graph_.default_host : host);
    e.process = c["process"] ? subst(c["process"]) : (process.empty() ? "main" : process);
    if (const auto t = c["own_thread"]) {
      const auto s = subst(t);
      if (s == "true" || s == "false")
        e.own_thread = s == "true";
      else
        problem(mark_of(t, file), "own_thread must be true or false, got '" + s + "'");
    }
    auto settings = [&](const char* key, std::vector<ComponentEntry::Setting>& out) {
      const auto n = c[key];
      if (!n) return;
      if (!n.IsMap()) {
        problem(mark_of(n, file), std::string("'") + key + "' of component '" + e.name + "' is a map");
        return;
      }
      for (const auto& kv : n)
        out.push_back({kv.first.as<std::string>(), substituted(kv.second), mark_of(kv.first, file)});
    };
    settings("params", e.params);
    settings("remap", e.remaps);
    settings("qos", e.qos);
    graph_.components.push_back(std::move(e));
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

  /// ${NAME} and ${NAME:-default}: include args, --arg, args: defaults, then the environment.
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
        problem(m, "'${" + body + "}' names no argument: write ${NAME} or ${NAME:-default}, NAME of letters, digits and '_'");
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
                       "${" + name + ":-default}");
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

struct Endpoint {
  const ResolvedComponent* component;
  const ResolvedPort* port;
};

}  // namespace

std::optional<QosProfile> parse_qos(const YAML::Node& node,
                                    const std::map<std::string, QosProfile>& known,
                                    std::string& error) {
  auto names = [&] {
    std::set<std::string> s;
    for (const auto& [k, v] : known) s.insert(k);
    return join_names(s);
  };
  if (node.IsScalar()) {
    auto it = known.find(node.Scalar());
    if (it == known.end()) {
      error = "unknown QoS profile '" + node.Scalar() + "' (known: " + names() + ")";
      return std::nullopt;
    }
    return it->second;
  }
  if (!node.IsMap()) {
    error = "a QoS profile is a name or a map";
    return std::nullopt;
  }
  QosProfile q;
  if (const auto base = node["base"]) {
    auto b = parse_qos(base, known, error);
    if (!b) return std::nullopt;
    q = *b;
  }
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    const auto v = kv.second.IsScalar() ? kv.second.Scalar() : std::string();
    if (key == "base") continue;
    if (key == "reliability") {
      if (v == "reliable") q.reliability = QosProfile::Reliability::kReliable;
      else if (v == "best_effort") q.reliability = QosProfile::Reliability::kBestEffort;
      else { error = "reliability must be reliable or best_effort, got '" + v + "'"; return std::nullopt; }
    } else if (key == "durability") {
      if (v == "volatile") q.durability = QosProfile::Durability::kVolatile;
      else if (v == "transient_local") q.durability = QosProfile::Durability::kTransientLocal;
      else { error = "durability must be volatile or transient_local, got '" + v + "'"; return std::nullopt; }
    } else if (key == "history") {
      if (v == "keep_last") q.history = QosProfile::History::kKeepLast;
      else if (v == "keep_all") q.history = QosProfile::History::kKeepAll;
      else { error = "history must be keep_last or keep_all, got '" + v + "'"; return std::nullopt; }
    } else if (key == "depth") {
      const auto n = to_number(v);
      if (!n || *n < 1 || *n > 100000 || *n != std::floor(*n)) {
        error = "depth must be an integer in [1, 100000], got '" + v + "'";
        return std::nullopt;
      }
      q.depth = static_cast<int>(*n);
    } else if (key == "deadline_ms") {
      const auto n = to_number(v);
      if (!n || *n < 0 || !std::isfinite(*n)) {
        error = "deadline_ms must be a number >= 0 (0 = none), got '" + v + "'";
        return std::nullopt;
      }
      q.deadline = std::chrono::nanoseconds(static_cast<std::int64_t>(*n * 1e6));
    } else if (key == "single_writer") {
      if (v != "true" && v != "false") {
        error = "single_writer must be true or false, got '" + v + "'";
        return std::nullopt;
      }
      q.single_writer = v == "true";
    } else {
      error = "unknown QoS field '" + key +
              "' (expected base, reliability, durability, history, depth, deadline_ms, single_writer)";
      return std::nullopt;
    }
  }
  return q;
}

std::string format_param(const ParamValue& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      std::ostringstream s;
      s << d;
      return s.str();
    }
    std::string operator()(const std::string& s) const { return s.empty() ? "\"\"" : s; }
    std::string operator()(const std::vector<double>& l) const {
      std::string s = "[";
      for (std::size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + (*this)(l[i]);
      return s + "]";
    }
    std::string operator()(const std::vector<std::string>& l) const {
      std::string s = "[";
      for (std::size_t i = 0; i < l.size(); ++i) s += (i ? ", " : "") + l[i];
      return s + "]";
    }
  };
  return std::visit(V{}, v);
}

std::optional<ParamValue> parse_param(const ParamSpec& spec, const YAML::Node& value,
                                      std::string& error) {
  auto in_range = [&](double v, const std::string& shown) -> bool {
    if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max)) {
      std::ostringstream s;
      s << "is " << shown << ", outside the allowed range [";
      if (spec.min) s << *spec.min; else s << "-inf";
      s << ", ";
      if (spec.max) s << *spec.max; else s << "inf";
      s << "]" << (spec.unit.empty() ? "" : " " + spec.unit);
      error = s.str();
      return false;
    }
    return true;
  };
  auto number = [&](const YAML::Node& n, double& out) -> bool {
    if (!n.IsScalar()) {
      error = "must be a number";
      return false;
    }
    const auto v = to_number(n.Scalar());
    if (!v) {
      error = "must be a number, got '" + n.Scalar() + "'";
      return false;
    }
    if (!std::isfinite(*v)) {
      error = "must be finite, got '" + n.Scalar() + "'";
      return false;
    }
    out = *v;
    return in_range(*v, n.Scalar());
  };
  switch (spec.type) {
    case ParamType::kBool: {
      const auto s = value.IsScalar() ? value.Scalar() : "";
      if (s == "true" || s == "True") return ParamValue(true);
      if (s == "false" || s == "False") return ParamValue(false);
      error = "must be true or false, got '" + s + "'";
      return std::nullopt;
    }
    case ParamType::kInt: {
      const auto s = value.IsScalar() ? value.Scalar() : "";
      std::int64_t v = 0;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
        error = "must be an integer, got '" + s + "'";
        return std::nullopt;
      }
      if (!in_range(static_cast<double>(v), s)) return std::nullopt;
      return ParamValue(v);
    }
    case ParamType::kDouble: {
      double v = 0;
      if (!number(value, v)) return std::nullopt;
      return ParamValue(v);
    }
    case ParamType::kString: {
      if (!value.IsScalar()) {
        error = "must be a string";
        return std::nullopt;
      }
      const auto s = value.Scalar();
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
        std::string c;
        for (const auto& x : spec.choices) c += (c.empty() ? "" : ", ") + x;
        error = "is '" + s + "', not one of: " + c;
        return std::nullopt;
      }
      return ParamValue(s);
    }
    case ParamType::kDoubleList: {
      if (!value.IsSequence()) {
        error = "must be a list of numbers";
        return std::nullopt;
      }
      std::vector<double> out;
      for (const auto& e : value) {
        double v = 0;
        if (!number(e, v)) {
          error = "element " + std::to_string(out.size()) + " " + error;
          return std::nullopt;
        }
        out.push_back(v);
      }
      if (spec.size != 0 && out.size() != spec.size) {
        error = "must hold " + std::to_string(spec.size) + " numbers, not " + std::to_string(out.size());
        return std::nullopt;
      }
      return ParamValue(out);
    }
    case ParamType::kStringList: {
      if (!value.IsSequence()) {
        error = "must be a list of strings";
        return std::nullopt;
      }
      std::vector<std::string> out;
      for (const auto& e : value) {
        if (!e.IsScalar()) {
          error = "element " + std::to_string(out.size()) + " must be a string";
          return std::nullopt;
        }
        out.push_back(e.Scalar());
      }
      return ParamValue(out);
    }
  }
  return std::nullopt;
}

namespace {

void check(CheckedGraph& cg, const Catalog& catalog) {
  Graph& g = cg.graph;
  auto problem = [&](const Mark& m, const std::string& msg) { cg.problems.push_back({m, msg}); };

  std::map<std::string, const ComponentEntry*> by_name;
  std::set<std::string> processes;
  for (const auto& e : g.components) {
    processes.insert(e.host + "/" + e.process);
    if (!e.name.empty()) {
      auto [it, fresh] = by_name.emplace(e.full_name(), &e);
      if (!fresh)
        problem(e.mark, "duplicate component name '" + e.full_name() + "' (first defined at " +
                            it->second->mark.str() + ")");
    }
    if (e.type.empty()) continue;
    const PluginInfo* plugin = catalog.find(e.type);
    if (!plugin) {
      problem(e.type_mark, "unknown component type '" + e.type + "' (available: " +
                               catalog.type_list() + ")");
      continue;
    }
    const ComponentSpec& spec = plugin->spec;
    const std::string who = "component '" + e.full_name() + "' (" + e.type + ")";
    ResolvedComponent rc;
    rc.entry = &e;
    rc.plugin = plugin;
    rc.own_thread = e.own_thread.value_or(spec.own_thread);
    for (const auto& p : spec.params) rc.params[p.name] = p.default_value;
    for (const auto& s : e.params) {
      const ParamSpec* ps = spec.find_param(s.key);
      if (!ps) {
        std::set<std::string> names;
        for (const auto& p : spec.params) names.insert(p.name);
        problem(s.mark, who + " has no parameter '" + s.key + "' (parameters: " +
                            (names.empty() ? std::string("none") : join_names(names)) + ")");
        continue;
      }
      std::string err;
      auto v = parse_param(*ps, s.value, err);
      if (!v)
        problem(s.mark, "parameter '" + s.key + "' of " + who + " " + err);
      else
        rc.params[s.key] = *v;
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
        problem(e.type_mark, who + " port '" + p.topic + "' uses unknown QoS profile '" + p.qos + "'");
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
      rc.ports.push_back(std::move(rp));
    }
    cg.components.push_back(std::move(rc));
  }

  if (g.clock == ClockKind::kSimulated && processes.size() > 1)
    problem(Mark{g.file, 0, 0},
            "a graph on the simulated clock runs in one process, but its components are placed "
            "in " + std::to_string(processes.size()) + " (host/process): " + join_names(processes));

  // Topics: writers and readers.
  std::map<std::string, std::vector<Endpoint>> writers, readers;
  for (const auto& rc : cg.components)
    for (const auto& p : rc.ports)
      (p.spec.direction == PortDirection::kOutput ? writers : readers)[p.topic].push_back({&rc, &p});
  std::set<std::string> external;
  for (const auto& x : g.external) {
    external.insert(x.key);
    if (auto w = writers.find(x.key); w != writers.end())
      problem(x.mark, "'" + x.key + "' is declared external, but '" + w->second.front().component->entry->full_name() +
                          "' of the graph publishes it");
  }
  for (const auto& o : g.qos_overrides)
    if (!writers.count(o.key) && !readers.count(o.key))
      problem(o.mark, "qos override of '" + o.key + "': no component of the graph reads or writes it");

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
      problem(ws[1].port->mark, "topic '" + topic +
                                    "' is a command topic (single writer) but has " +
                                    std::to_string(ws.size()) + " writers: " + names);
    }
  }
}

CheckedGraph check_impl(const std::string& text, const std::string& file, const GraphArgs& args,
                        const Catalog& catalog) {
  CheckedGraph cg;
  cg.graph.file = file;
  cg.graph.text = text;
  cg.graph.profiles = builtin_qos_profiles();
  Loader loader(args, cg.graph, cg.problems);
  loader.load(text, file, "", {}, "", "", true);
  loader.finish();
  if (!cg.problems.empty() && cg.graph.components.empty()) return cg;
  check(cg, catalog);
  if (!cg.problems.empty()) cg.components.clear();
  return cg;
}

}  // namespace

CheckedGraph check_graph_text(const std::string& text, const std::string& file,
                              const GraphArgs& args, const Catalog& catalog) {
  return check_impl(text, file, args, catalog);
}

CheckedGraph check_graph_file(const std::string& file, const GraphArgs& args,
                              const Catalog& catalog) {
  std::string text;
  try {
    text = files::read_text(file, files::kMaxYamlBytes);  // a regular file of graph size
  } catch (const std::exception& e) {
    CheckedGraph cg;
    cg.graph.file = file;
    const std::string why = e.what();
    cg.problems.push_back({Mark{file, 0, 0}, "cannot read the graph file: " + why.substr(why.find(": ") + 2)});
    return cg;
  }
  return check_impl(text, file, args, catalog);
}

std::string to_dot(const CheckedGraph& cg) {
  std::ostringstream out;
  auto id = [](const std::string& s) {
    std::string r = "\"";
    for (char c : s) r += (c == '"' ? '\'' : c);
    return r + "\"";
  };
  out << "digraph " << id(cg.graph.name.empty() ? "graph" : cg.graph.name) << " {\n"
      << "  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
  std::map<std::string, std::vector<const ResolvedComponent*>> by_host;
  for (const auto& rc : cg.components) by_host[rc.entry->host].push_back(&rc);
  int cluster = 0;
  for (const auto& [host, comps] : by_host) {
    out << "  subgraph cluster_" << cluster++ << " {\n    label=" << id("host: " + host) << ";\n";
    for (const auto* rc : comps)
      out << "    " << id("c:" + rc->entry->full_name()) << " [shape=box, label="
          << id(rc->entry->full_name() + "\\n(" + rc->entry->type + ")") << "];\n";
    out << "  }\n";
  }
  std::set<std::string> topics;
  for (const auto& rc : cg.components)
    for (const auto& p : rc.ports) {
      if (topics.insert(p.topic).second)
        out << "  " << id("t:" + p.topic) << " [shape=ellipse, label="
            << id(p.topic + "\\n" + p.spec.type) << "];\n";
      if (p.spec.direction == PortDirection::kOutput)
        out << "  " << id("c:" + rc.entry->full_name()) << " -> " << id("t:" + p.topic) << ";\n";
      else
        out << "  " << id("t:" + p.topic) << " -> " << id("c:" + rc.entry->full_name())
            << (p.spec.optional ? " [style=dashed]" : "") << ";\n";
    }
  out << "}\n";
  return out.str();
}

}  // namespace hubot
