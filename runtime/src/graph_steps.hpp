// The three steps from a graph file to a checked graph, internal to the runtime:
//   load     the file's text and its includes, with args and ${NAME:-default} substituted,
//            into the graph model (graph_load.cpp);
//   resolve  each component against the catalog: parameters, remaps, each port's topic and
//            QoS (graph_resolve.cpp);
//   check    the topics across the graph: a writer for every reader, types and QoS that
//            match, one writer of a command topic, placement (graph_check.cpp).
// Each step adds problems (FILE:LINE:COL and a message) instead of throwing.
#pragma once

#include <arpa/inet.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/graph.hpp"

namespace hubot::graph_steps {

void load(const std::string& text, const GraphArgs& args, Graph& graph,
          std::vector<Problem>& problems);
void resolve(CheckedGraph& cg, const Catalog& catalog);
void check(CheckedGraph& cg);

inline Mark mark_of(const YAML::Node& n, const std::string& file) {
  const auto m = n.Mark();
  if (m.line < 0) return Mark{file, 0, 0};
  return Mark{file, m.line + 1, m.column + 1};
}

inline std::string join_names(const std::set<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

inline bool valid_identifier(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

inline bool valid_topic(const std::string& s) {
  if (s.empty() || s.back() == '/' || s.find("//") != std::string::npos) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) return false;
  return true;
}

inline bool valid_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

inline std::string join_ns(const std::string& outer, const std::string& inner) {
  if (inner.empty()) return outer;
  if (inner[0] == '/') return inner.substr(1);
  if (outer.empty()) return inner;
  return outer + "/" + inner;
}

inline std::string resolve_topic(const std::string& name, const std::string& ns) {
  if (!name.empty() && name[0] == '/') return name.substr(1);
  return join_ns(ns, name);
}

inline std::optional<double> to_number(const std::string& s) {
  double v = 0;
  const char* b = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(b, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

using Vars = std::map<std::string, std::string>;

}  // namespace hubot::graph_steps
