// Graph files: loading (includes, substitutions, namespaces, QoS profiles) and checking
// against the component catalog, with every problem placed at FILE:LINE:COL.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "hubot/component.hpp"
#include "hubot/qos.hpp"

namespace hubot {

class Catalog;
struct PluginInfo;

/// A place in a graph file; line and column are 1-based, 0 when unknown.
struct Mark {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;
};

struct Problem {
  Mark mark;
  std::string message;
  std::string str() const;  ///< "FILE:LINE:COL: message"
};

enum class ClockKind { kWall, kSimulated };

struct ComponentEntry {
  std::string name;       ///< as written
  std::string ns;         ///< namespace, from includes and the entry ("left_rig")
  std::string type;
  std::string host;       ///< placement label
  std::string process;    ///< process group
  std::optional<bool> own_thread;
  Mark mark, type_mark;
  struct Setting {
    std::string key;
    YAML::Node value;  ///< substitutions applied
    Mark mark;
  };
  std::vector<Setting> params;
  std::vector<Setting> remaps;  ///< key: port topic, value: new topic
  std::vector<Setting> qos;     ///< key: port topic, value: profile name or inline profile
  std::string full_name() const;  ///< "ns/name" or "name"
};

struct Graph {
  std::string name;
  std::string file;
  std::string text;  ///< the top file's text, for recordings
  int domain = 0;
  ClockKind clock = ClockKind::kWall;
  std::optional<std::chrono::nanoseconds> duration;
  std::string default_host = "local";
  std::map<std::string, QosProfile> profiles;  ///< built-in and graph-defined
  std::vector<ComponentEntry::Setting> qos_overrides;  ///< key: topic
  std::vector<ComponentEntry::Setting> external;       ///< key: topic
  /// The rig's teleoperation geometry (`teleoperation:`), for every component that declares it.
  std::vector<ComponentEntry::Setting> teleoperation;  ///< key: parameter
  std::vector<ComponentEntry> components;
};

/// A port with everything resolved: the DDS topic, its QoS.
struct ResolvedPort {
  PortSpec spec;
  std::string topic;
  std::string qos_name;
  QosProfile qos;
  Mark mark;
};

struct ResolvedComponent {
  const ComponentEntry* entry = nullptr;
  const PluginInfo* plugin = nullptr;
  std::map<std::string, ParamValue, std::less<>> params;
  std::vector<ResolvedPort> ports;
  bool own_thread = false;
};

struct CheckedGraph {
  Graph graph;
  std::vector<ResolvedComponent> components;  ///< valid only if problems is empty
  std::vector<Problem> problems;
  bool ok() const { return problems.empty(); }
};

using GraphArgs = std::map<std::string, std::string>;

/// Loads a graph file (or `text` standing for `file`) and checks it.
CheckedGraph check_graph_file(const std::string& file, const GraphArgs& args,
                              const Catalog& catalog);
CheckedGraph check_graph_text(const std::string& text, const std::string& file,
                              const GraphArgs& args, const Catalog& catalog);

/// Parses a QoS profile given by name or as a map (with optional `base:`).
std::optional<QosProfile> parse_qos(const YAML::Node& node,
                                    const std::map<std::string, QosProfile>& known,
                                    std::string& error);

/// Converts a YAML value to a parameter of `spec`, or explains why not.
std::optional<ParamValue> parse_param(const ParamSpec& spec, const YAML::Node& value,
                                      std::string& error);
std::string format_param(const ParamValue& v);

/// Graphviz dot of a checked graph: components, topics, hosts as clusters.
std::string to_dot(const CheckedGraph& g);

}  // namespace hubot
