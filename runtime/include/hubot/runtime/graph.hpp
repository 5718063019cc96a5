// Graph files: loading (includes, substitutions, namespaces, QoS profiles) and checking
// against the component catalog, with every problem placed at FILE:LINE:COL.
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hubot/runtime/component.hpp"
#include "hubot/runtime/qos.hpp"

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
  std::string name;  ///< as written
  std::string ns;    ///< namespace, from includes and the entry ("left_rig")
  std::string type;
  std::string host;     ///< placement label
  std::string process;  ///< process group
  std::optional<bool> own_thread;
  /// `thread: NAME`: the dataflow thread it shares with the other components of its process
  /// given the same name; empty: none.
  std::string thread;
  Mark mark, type_mark;
  struct Setting {
    std::string key;
    YAML::Node value;  ///< substitutions applied
    Mark mark;
  };
  std::vector<Setting> params;
  std::vector<Setting> remaps;    ///< key: port topic, value: new topic
  std::vector<Setting> qos;       ///< key: port topic, value: profile name or inline profile
  std::string full_name() const;  ///< "ns/name" or "name"
};

/// A machine of the rig (`hosts:`), and the address its DDS traffic uses.
struct HostEntry {
  std::string name;
  std::string address;  ///< IPv4; empty: every interface of the machine
  Mark mark;
};

/// How the graph's participants find each other (`discovery:`). No server: multicast (the DDS
/// default, simple discovery). With one: every participant is a client of Fast DDS's discovery
/// server at `server_host`'s address and `port` (hospital networks often block multicast).
struct DiscoverySpec {
  std::string server_host;  ///< empty: multicast
  int port = 11811;
  int id = 0;             ///< the server's id (`fastdds discovery -i ID`): its GUID prefix
  bool external = false;  ///< run by `fastdds discovery`, not by `hubot launch --host SERVER_HOST`
  Mark mark;
};

/// What `hubot launch` does when a process of the graph dies after it started (`processes:`):
/// a process that ends by itself (exit 0: the trial is over, the replay ended) ends the graph.
enum class OnExit {
  kAlarm,      ///< logged, counted, the rest of the graph runs on (the default)
  kRestart,    ///< started again, up to max_restarts times; then an alarm
  kStopGraph,  ///< the whole graph stops
};
struct ProcessPolicy {
  std::string name;  ///< a process (on every host) or HOST/PROCESS
  OnExit on_exit = OnExit::kAlarm;
  int max_restarts = 3;
  Mark mark;
};
const char* on_exit_name(OnExit e);

/// DDS Security for the graph's participants (`security:`, docs/security.md).
struct SecuritySpec {
  std::string keys;  ///< the keys folder of `hubot security init`; empty: not secured
  Mark mark;
};

/// An argument a user may set with --arg: declared under `args:` of the graph file, or of an
/// included file whose includer does not set it.
struct GraphArg {
  std::string name;
  std::string default_value;
  std::string description;
  std::string file;  ///< where it is declared
};

struct Graph {
  std::string name;
  std::string file;
  std::string text;  ///< the top file's text, for recordings
  int domain = 0;
  ClockKind clock = ClockKind::kWall;
  std::optional<std::chrono::nanoseconds> duration;
  std::string default_host = "local";
  std::vector<HostEntry> hosts;  ///< empty: the graph names no machines
  DiscoverySpec discovery;
  SecuritySpec security;
  std::map<std::string, QosProfile> profiles;          ///< built-in and graph-defined
  std::vector<ComponentEntry::Setting> qos_overrides;  ///< key: topic
  std::vector<ComponentEntry::Setting> external;       ///< key: topic
  /// The graph's parameter sections (a top-level map the components declare with
  /// ComponentSpec::graph_section, as `teleoperation:`), by section: key, parameter.
  std::map<std::string, std::vector<ComponentEntry::Setting>> sections;
  /// Where each section's key stands, for what the check says of it.
  std::map<std::string, Mark> section_marks;
  /// The rig file (`rig:`), for every component that declares the rig; key "rig", empty value:
  /// none named (the simulated Raven's).
  std::optional<ComponentEntry::Setting> rig;
  /// Per process: what its death does (`processes:`); a process not named: OnExit::kAlarm.
  std::vector<ProcessPolicy> processes;
  /// The policy of the process `process` on host `host`.
  ProcessPolicy policy_of(const std::string& host, const std::string& process) const;
  std::vector<ComponentEntry> components;
  std::vector<GraphArg> args;  ///< in the order they are declared, the graph file's first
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
  std::string thread;  ///< the shared dataflow thread (own_thread then true); empty: none
};

struct CheckedGraph {
  Graph graph;
  std::vector<ResolvedComponent> components;  ///< valid only if problems is empty
  std::vector<Problem> problems;
  /// What the check could not check here, and why (a driver not on this machine).
  std::vector<Problem> warnings;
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

/// A topic whose writers and readers are on different hosts, and what it carries across.
struct Crossing {
  std::string topic;
  std::string type;
  std::string qos_name;
  std::vector<std::string> from;  ///< hosts of its writers
  std::vector<std::string> to;    ///< hosts of its readers on another host than a writer's
  double hz = 0;                  ///< declared rate (the sum over writers); 0: not declared
  double bytes = 0;               ///< bytes per sample
  bool reliable = false;
  double bytes_per_second() const { return hz * bytes; }
  /// On the wire, per reading host: each sample's RTPS, UDP, IP and Ethernet headers, and a
  /// reliable writer's heartbeat per sample (read from tcpdump on the two-host link,
  /// docs/deployment.md).
  double wire_bytes_per_second() const;
};
/// Topics that cross between hosts, with the bandwidth the ports' declared rates imply.
std::vector<Crossing> crossings(const CheckedGraph& g);

/// Applies `--host-address NAME=ADDR` to a checked graph; problems name the host.
std::vector<Problem> set_host_addresses(CheckedGraph& g,
                                        const std::map<std::string, std::string>& addresses);

/// The address of a host of the graph ("" if it has none or is not named).
std::string host_address(const Graph& g, const std::string& host);

/// Graphviz dot of a checked graph: components, topics, hosts as clusters.
std::string to_dot(const CheckedGraph& g);

}  // namespace hubot
