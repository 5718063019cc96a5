// The hubot command line's wiring (command_line.hpp): components, graphs, launch, discovery,
// security.
#include "command_line.hpp"

namespace hubot::cli {

CommandLine::CommandLine(CLI::App& a) : app(a) {
  add_component_commands();
  add_graph_commands();
  add_launch_commands();
  add_discovery_commands();
  add_security_commands();
  add_topic_commands();
  add_node_param_commands();
  add_type_commands();
  add_learning_commands();
  add_study_commands();
  add_trial_commands();
  add_bag_commands();
  add_view_commands();
  add_vision_commands();
}

void CommandLine::add_component_commands() {
  // component
  auto* component = app.add_subcommand("component", "Component types (plugins)");
  component->require_subcommand(1);
  component->add_subcommand("list", "List the component types on the search path")
      ->callback([=, this] { status = component_list(); });
  auto* describe = component->add_subcommand("describe", "Show a type's ports and parameters");
  describe->add_option("TYPE", type_arg, "component type")->required();
  describe->callback([=, this] { status = component_describe(type_arg); });
}

void CommandLine::add_graph_commands() {
  // graph
  auto* graph = app.add_subcommand("graph", "Graph files");
  graph->require_subcommand(1);
  auto* check = graph->add_subcommand("check", "Validate a graph file; one line per problem");
  check->add_option("FILE", graph_file, "graph file")->required();
  check->add_option("--arg", graph_args, "graph argument NAME=VALUE (repeatable)");
  check->add_option("--host-address", check_hosts,
                    "a host's address NAME=ADDR, instead of the graph's (repeatable)");
  check->callback([=, this] {
    auto a = parse_args(graph_args);
    auto h = parse_host_addresses(check_hosts);
    status = a && h ? graph_check(graph_file, *a, *h) : 2;
  });
  auto* show = graph->add_subcommand(
      "show", "Print a graph as Graphviz dot: a file's, or the running graphs' (--live)");
  show->add_option("FILE", graph_file, "graph file");
  show->add_option("--arg", graph_args, "graph argument NAME=VALUE (repeatable)");
  show->add_option("-o,--output", dot_out, "write the dot text to this file");
  show->add_flag("--overwrite", show_overwrite, "replace the output file if it exists");
  show->add_flag("--live", show_live,
                 "the graphs running on the domain, as their processes tell them, by host");
  live_options.domain = default_domain();
  live_options.wait_s = 5.0;
  show->add_option("--domain", live_options.domain,
                   "with --live: DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  show->callback([=, this] {
    if (show_live) {
      if (!graph_file.empty() || !dot_out.empty()) {
        std::cerr
            << "hubot graph show: --live draws the running graphs: give no FILE and no --output\n";
        status = 2;
        return;
      }
      status = graph_show_live(live_options);
      return;
    }
    if (graph_file.empty()) {
      std::cerr << "hubot graph show: give a graph FILE, or --live for the running graphs\n";
      status = 2;
      return;
    }
    auto a = parse_args(graph_args);
    status = a ? graph_show(graph_file, *a, dot_out, show_overwrite) : 2;
  });
}

void CommandLine::add_launch_commands() {
  // launch
  auto* launch_cmd =
      app.add_subcommand("launch", "Check a graph, then run it (or this host's part)");
  launch_cmd->add_option("FILE", lo.file, "graph file")->required();
  launch_cmd->add_option("--arg", lo.raw_args, "graph argument NAME=VALUE (repeatable)");
  launch_cmd->add_option("--host", lo.host, "launch only the components placed on this host");
  launch_cmd->add_option("--host-address", lo.raw_host_addresses,
                         "a host's address NAME=ADDR, instead of the graph's (repeatable)");
  launch_cmd->add_option("--only", lo.only, "launch only these components")->delimiter(',');
  launch_cmd->add_option("--except", lo.except, "launch all but these components")->delimiter(',');
  auto* dur =
      launch_cmd->add_option("--duration", duration, "stop after this many seconds (graph clock)")
          ->check(kSeconds);
  launch_cmd->add_option("--process", lo.process,
                         "run only this process group, HOST/PROCESS (used by launch itself)");
  launch_cmd->add_flag("--show-args", lo.show_args,
                       "list the graph's arguments, their defaults and descriptions; run nothing");
  launch_cmd->add_option(
      "--clock-origin", lo.clock_origin,
      "where a simulated clock starts: now (the default), a UTC date such as 2026-12-20T09:30:00Z, "
      "or nanoseconds since 1970 (0: 1970-01-01, every run alike)");
  launch_cmd->add_option("--security", lo.security,
                         "DDS Security: the keys folder of 'hubot security init' (instead of the "
                         "graph's security: keys)");
  launch_cmd->callback([=, this] {
    if (dur->count()) lo.duration_s = duration;
    auto a = parse_args(lo.raw_args);
    if (!a) {
      status = 2;
      return;
    }
    lo.args = *a;
    auto h = parse_host_addresses(lo.raw_host_addresses);
    if (!h) {
      status = 2;
      return;
    }
    lo.host_addresses = *h;
    status = launch(lo);
  });
}

void CommandLine::add_discovery_commands() {
  // discovery
  auto* discovery =
      app.add_subcommand("discovery", "Fast DDS discovery server, for networks without multicast");
  discovery->require_subcommand(1);
  auto* serve = discovery->add_subcommand(
      "server", "Run a discovery server until SIGINT/SIGTERM (as 'fastdds discovery' does)");
  dso.domain = default_domain();
  serve->add_option("--address", dso.address, "IPv4 address to listen on")->required();
  serve->add_option("--port", dso.port, "UDP port")->check(CLI::Range(1, 65535));
  serve->add_option("--id", dso.id, "server id (its GUID prefix, as 'fastdds discovery -i')")
      ->check(CLI::Range(0, 255));
  serve->add_option("--domain", dso.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  serve->add_option("--security", dso.security,
                    "DDS Security: the keys folder; the server joins as identity 'discovery'");
  serve->callback([=, this] { status = discovery_server(dso); });
}

void CommandLine::add_security_commands() {
  // security
  auto* security = app.add_subcommand(
      "security", "DDS Security: keys, governance and permissions from the graph");
  security->require_subcommand(1);
  auto* sec_init =
      security->add_subcommand("init", "Make or update the keys folder of a graph (idempotent)");
  sec_init->add_option("GRAPH", sec_graph, "graph file")->required();
  sec_init->add_option("-o,--output", sec_keys, "the keys folder")->required();
  sec_init->add_option("--arg", sec_args, "graph argument NAME=VALUE (repeatable)");
  sec_init->add_option(
      "--ca", sec_ca,
      "an existing authority's folder (ca.cert.pem, ca.key.pem); default: the keys folder's own");
  sec_init->add_option("--days", sec_days, "validity of new identity certificates [days]")
      ->check(CLI::Range(1, 3650));
  sec_init->callback([=, this] {
    auto a = parse_args(sec_args);
    status = a ? security_init(sec_graph, *a, sec_keys, sec_ca, sec_days) : 2;
  });
  auto* sec_check = security->add_subcommand(
      "check", "Check a keys folder against a graph: expiry, permissions, file modes, governance");
  sec_check->add_option("GRAPH", sec_graph, "graph file")->required();
  sec_check->add_option("KEYS", sec_keys, "the keys folder")->required();
  sec_check->add_option("--arg", sec_args, "graph argument NAME=VALUE (repeatable)");
  sec_check
      ->add_option("--warn-days", sec_warn, "warn of certificates expiring within this many days")
      ->check(CLI::Range(0, 3650));
  sec_check->callback([=, this] {
    auto a = parse_args(sec_args);
    status = a ? security_check(sec_graph, *a, sec_keys, sec_warn) : 2;
  });
}

}  // namespace hubot::cli
