// Graph files: the model, QoS profiles and parameters parsed from YAML, and the pipeline from
// a file to a checked graph (load → resolve → check, graph_steps.hpp). Problems are collected,
// not thrown, so that `hubot graph check` can print them all.
#include "hubot/runtime/graph.hpp"

#include <cmath>
#include <sstream>

#include "graph_steps.hpp"
#include "hubot/core/files.hpp"

namespace hubot {

using namespace graph_steps;

std::string Mark::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string Problem::str() const { return mark.str() + ": " + message; }

std::string ComponentEntry::full_name() const { return ns.empty() ? name : ns + "/" + name; }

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
      if (v == "reliable")
        q.reliability = QosProfile::Reliability::kReliable;
      else if (v == "best_effort")
        q.reliability = QosProfile::Reliability::kBestEffort;
      else {
        error = "reliability must be reliable or best_effort, got '" + v + "'";
        return std::nullopt;
      }
    } else if (key == "durability") {
      if (v == "volatile")
        q.durability = QosProfile::Durability::kVolatile;
      else if (v == "transient_local")
        q.durability = QosProfile::Durability::kTransientLocal;
      else {
        error = "durability must be volatile or transient_local, got '" + v + "'";
        return std::nullopt;
      }
    } else if (key == "history") {
      if (v == "keep_last")
        q.history = QosProfile::History::kKeepLast;
      else if (v == "keep_all")
        q.history = QosProfile::History::kKeepAll;
      else {
        error = "history must be keep_last or keep_all, got '" + v + "'";
        return std::nullopt;
      }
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
      error =
          "unknown QoS field '" + key +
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
      if (spec.min)
        s << *spec.min;
      else
        s << "-inf";
      s << ", ";
      if (spec.max)
        s << *spec.max;
      else
        s << "inf";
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
      // A list given as one text, "[0.05, 0.07, -0.12]" (what `--arg site=[...]` substitutes).
      YAML::Node list = value;
      if (value.IsScalar() && !value.Scalar().empty() && value.Scalar().front() == '[') {
        try {
          list = YAML::Load(value.Scalar());
        } catch (const YAML::Exception&) {
          error = "must be a list of numbers, got '" + value.Scalar() + "'";
          return std::nullopt;
        }
      }
      if (!list.IsSequence()) {
        error = "must be a list of numbers";
        return std::nullopt;
      }
      std::vector<double> out;
      for (const auto& e : list) {
        double v = 0;
        if (!number(e, v)) {
          error = "element " + std::to_string(out.size()) + " " + error;
          return std::nullopt;
        }
        out.push_back(v);
      }
      if (spec.size != 0 && out.size() != spec.size) {
        error = "must hold " + std::to_string(spec.size) + " numbers, not " +
                std::to_string(out.size());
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

CheckedGraph check_impl(const std::string& text, const std::string& file, const GraphArgs& args,
                        const Catalog& catalog) {
  CheckedGraph cg;
  cg.graph.file = file;
  cg.graph.text = text;
  cg.graph.profiles = builtin_qos_profiles();
  graph_steps::load(text, args, cg.graph, cg.problems);
  if (!cg.problems.empty() && cg.graph.components.empty()) return cg;
  graph_steps::resolve(cg, catalog);
  graph_steps::check(cg);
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
    cg.problems.push_back(
        {Mark{file, 0, 0}, "cannot read the graph file: " + why.substr(why.find(": ") + 2)});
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
      out << "    " << id("c:" + rc->entry->full_name())
          << " [shape=box, label=" << id(rc->entry->full_name() + "\\n(" + rc->entry->type + ")")
          << "];\n";
    out << "  }\n";
  }
  std::set<std::string> topics;
  for (const auto& rc : cg.components)
    for (const auto& p : rc.ports) {
      if (topics.insert(p.topic).second)
        out << "  " << id("t:" + p.topic)
            << " [shape=ellipse, label=" << id(p.topic + "\\n" + p.spec.type) << "];\n";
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
