// What Hubot's YAML files (graphs, models, landmarks, reports) never hold, checked before they
// are read: a second document, a key given twice, an explicit tag (!!binary, !!python/object),
// and more nodes than a budget — the aliases of aliases of an "alias bomb" expand
// exponentially, and would be walked without end. Header-only; the caller includes yaml-cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hubot {

struct YamlIssue {
  int line = 0, column = 0;  ///< 1-based; 0 when unknown
  std::string message;
};

/// The node budget: this many, or one per byte of the text if that is more. A file of plain
/// values holds fewer nodes than bytes, so only aliases can exceed it, and whatever walks a
/// checked file walks at most as many nodes as it has bytes.
inline constexpr std::size_t kMaxYamlNodes = 200000;

namespace detail {
inline std::optional<YamlIssue> check_yaml_node(const YAML::Node& n, std::size_t& budget, int depth,
                                                std::size_t limit) {
  auto at = [](const YAML::Node& x, std::string m) {
    return YamlIssue{x.Mark().line + 1, x.Mark().column + 1, std::move(m)};
  };
  if (budget == 0 || --budget == 0)
    return at(n, "the file expands to more than " + std::to_string(limit) +
                     " YAML nodes (aliases of aliases?)");
  if (depth > 64) return at(n, "YAML nested deeper than 64 levels");
  const std::string& tag = n.Tag();
  if (!tag.empty() && tag != "?" && tag != "!" && tag != "tag:yaml.org,2002:str" &&
      tag != "tag:yaml.org,2002:map" && tag != "tag:yaml.org,2002:seq" &&
      tag != "tag:yaml.org,2002:int" && tag != "tag:yaml.org,2002:float" &&
      tag != "tag:yaml.org,2002:bool" && tag != "tag:yaml.org,2002:null")
    return at(n, "YAML tag '" + tag + "' is not allowed here (plain values only)");
  if (n.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : n) {
      if (kv.first.IsScalar() && !keys.insert(kv.first.Scalar()).second)
        return at(kv.first, "key '" + kv.first.Scalar() + "' is given twice");
      if (auto i = check_yaml_node(kv.first, budget, depth + 1, limit)) return i;
      if (auto i = check_yaml_node(kv.second, budget, depth + 1, limit)) return i;
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n)
      if (auto i = check_yaml_node(e, budget, depth + 1, limit)) return i;
  }
  return std::nullopt;
}
}  // namespace detail

/// Parses `text` (one document) and checks it; throws YAML::ParserException on a syntax error.
/// `root` is the document; the issue, if any, is returned.
inline std::optional<YamlIssue> load_checked_yaml(const std::string& text, YAML::Node& root) {
  // Flow nesting ([ and {) is counted before parsing: the parser's own limit says only "bad file".
  int depth = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false;
  for (const char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '#')
      comment = true;
    else if (c == '"' || c == '\'')
      quote = c;
    else if (c == '[' || c == '{') {
      if (++depth > 64) return YamlIssue{line, column, "YAML nested deeper than 64 levels"};
    } else if ((c == ']' || c == '}') && depth > 0)
      --depth;
  }
  const std::vector<YAML::Node> docs = YAML::LoadAll(text);
  if (docs.size() > 1) {
    // The second document starts at its "---": find it for the mark.
    int at_line = 1;
    std::size_t seen = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
      if ((i == 0 || text[i - 1] == '\n') && text.compare(i, 3, "---") == 0 &&
          ++seen == (text.compare(0, 3, "---") == 0 ? 2u : 1u))
        return YamlIssue{at_line, 1, "a second YAML document: one document per file"};
      if (text[i] == '\n') ++at_line;
    }
    return YamlIssue{0, 0, "a second YAML document: one document per file"};
  }
  root = docs.empty() ? YAML::Node() : docs.front();
  const std::size_t limit = std::max(kMaxYamlNodes, text.size());
  std::size_t budget = limit;
  return detail::check_yaml_node(root, budget, 0, limit);
}

}  // namespace hubot
