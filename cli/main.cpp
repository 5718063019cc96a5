// hubot: the command line of the Hubot framework.
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "hubot/rig_file.hpp"

using hubot::Rig;
using hubot::RigFileError;
using hubot::rig_of;

namespace {

/// A finite number in (min, max] (or [min, max] with `closed`): CLI11's PositiveNumber lets
/// NaN through, and prints the largest double in full as its bound.
CLI::Validator finite(double min, double max, const std::string& what, bool closed = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != 0 || !std::isfinite(v) || v < min || (!closed && v == min) || v > max) {
          std::ostringstream o;
          o << what << ": a number " << (closed ? "from " : "above ") << min << " to " << max << ", not '" << text << "'";
          return o.str();
        }
        return {};
      },
      what);
}

const CLI::Validator kSeconds = finite(0, 1e7, "seconds");            // up to about 116 days
const CLI::Validator kSecondsOrZero = finite(0, 1e7, "seconds", true);
const CLI::Validator kHertz = finite(0, 1e6, "Hz");

/// A whole number written as digits only (a seed of -1 must not wrap to 2^64 - 1).
const CLI::Validator kDigits(
    [](std::string& text) -> std::string {
      if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
        return "a whole number from 0 to 999999999999999999, not '" + text + "'";
      return {};
    },
    "N");

/// --security KEYS and --identity NAME, for a tool (docs/security.md).
void add_security(CLI::App* cmd, hubot::cli::ToolSecurity& s, const std::string& default_identity = "monitor") {
  s.identity = default_identity;
  if (const char* id = std::getenv("HUBOT_SECURITY_IDENTITY")) s.identity = id;
  cmd->add_option("--security", s.keys, "DDS Security: the keys folder of 'hubot security init' (default $HUBOT_SECURITY_KEYS)");
  cmd->add_option("--identity", s.identity, "the identity in the keys folder to join as (default $HUBOT_SECURITY_IDENTITY or " +
                                                default_identity + ")");
}

/// The deepest command given, and its name path ("hubot topic").
const CLI::App* given_command(const CLI::App& app, std::string& path) {
  const CLI::App* at = &app;
  path = "hubot";
  for (;;) {
    const auto given = at->get_subcommands();
    if (given.empty()) return at;
    at = given.front();
    path += " " + at->get_name();
  }
}

/// A command that needs a subcommand and was given none, or one it does not know: say which,
/// and list the valid ones (CLI11 says only "A subcommand is required").
bool explain_missing_subcommand(const CLI::App& app) {
  std::string path;
  const CLI::App* at = given_command(app, path);
  const auto subs = at->get_subcommands([](const CLI::App*) { return true; });
  if (subs.empty()) return false;
  std::string valid;
  for (const auto* s : subs) valid += (valid.empty() ? "" : ", ") + s->get_name();
  const auto rest = at->remaining();
  if (!rest.empty() && rest.front().rfind('-', 0) != 0)
    std::cerr << path << ": unknown command '" << rest.front() << "' (the commands: " << valid << ")\n";
  else
    std::cerr << path << ": give a command: " << valid << "\n";
  std::cerr << "Run '" << path << " --help' for more information.\n";
  return true;
}

int default_domain() {
  if (const char* d = std::getenv("HUBOT_DOMAIN")) return std::atoi(d);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace hubot::cli;
  CLI::App app{"Hubot: human-robot collaboration for bimanual robotic surgery"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(HUBOT_VERSION));
  int status = 0;

  // component
  auto* component = app.add_subcommand("component", "Component types (plugins)");
  component->require_subcommand(1);
  component->add_subcommand("list", "List the component types on the search path")
      ->callback([&] { status = component_list(); });
  auto* describe = component->add_subcommand("describe", "Show a type's ports and parameters");
  std::string type_arg;
  describe->add_option("TYPE", type_arg, "component type")->required();
  describe->callback([&] { status = component_describe(type_arg); });

  // graph
  auto* graph = app.add_subcommand("graph", "Graph files");
  graph->require_subcommand(1);
  std::string graph_file;
  std::vector<std::string> graph_args;
  auto* check = graph->add_subcommand("check", "Validate a graph file; one line per problem");
  check->add_option("FILE", graph_file, "graph file")->required();
  check->add_option("--arg", graph_args, "graph argument NAME=VALUE (repeatable)");
  std::vector<std::string> check_hosts;
  check->add_option("--host-address", check_hosts, "a host's address NAME=ADDR, instead of the graph's (repeatable)");
  check->callback([&] {
    auto a = parse_args(graph_args);
    auto h = parse_host_addresses(check_hosts);
    status = a && h ? graph_check(graph_file, *a, *h) : 2;
  });
  auto* show = graph->add_subcommand("show", "Print a graph as Graphviz dot: a file's, or the running graphs' (--live)");
  std::string dot_out;
  show->add_option("FILE", graph_file, "graph file");
  show->add_option("--arg", graph_args, "graph argument NAME=VALUE (repeatable)");
  show->add_option("-o,--output", dot_out, "write the dot text to this file");
  bool show_overwrite = false, show_live = false;
  show->add_flag("--overwrite", show_overwrite, "replace the output file if it exists");
  show->add_flag("--live", show_live, "the graphs running on the domain, as their processes tell them, by host");
  TopicOptions live_options;
  live_options.domain = default_domain();
  live_options.wait_s = 5.0;
  show->add_option("--domain", live_options.domain, "with --live: DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  show->callback([&] {
    if (show_live) {
      if (!graph_file.empty() || !dot_out.empty()) {
        std::cerr << "hubot graph show: --live draws the running graphs: give no FILE and no --output\n";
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

  // launch
  auto* launch_cmd = app.add_subcommand("launch", "Check a graph, then run it (or this host's part)");
  LaunchOptions lo;
  double duration = 0;
  launch_cmd->add_option("FILE", lo.file, "graph file")->required();
  launch_cmd->add_option("--arg", lo.raw_args, "graph argument NAME=VALUE (repeatable)");
  launch_cmd->add_option("--host", lo.host, "launch only the components placed on this host");
  launch_cmd->add_option("--host-address", lo.raw_host_addresses,
                         "a host's address NAME=ADDR, instead of the graph's (repeatable)");
  launch_cmd->add_option("--only", lo.only, "launch only these components")->delimiter(',');
  launch_cmd->add_option("--except", lo.except, "launch all but these components")->delimiter(',');
  auto* dur = launch_cmd->add_option("--duration", duration, "stop after this many seconds (graph clock)")
                  ->check(kSeconds);
  launch_cmd->add_option("--process", lo.process, "run only this process group, HOST/PROCESS (used by launch itself)");
  launch_cmd->add_flag("--show-args", lo.show_args, "list the graph's arguments, their defaults and descriptions; run nothing");
  launch_cmd->add_option("--clock-origin", lo.clock_origin,
                         "where a simulated clock starts: now (the default), a UTC date such as 2026-12-20T09:30:00Z, "
                         "or nanoseconds since 1970 (0: 1970-01-01, every run alike)");
  launch_cmd->add_option("--security", lo.security, "DDS Security: the keys folder of 'hubot security init' (instead of the graph's security: keys)");
  launch_cmd->callback([&] {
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

  // discovery
  auto* discovery = app.add_subcommand("discovery", "Fast DDS discovery server, for networks without multicast");
  discovery->require_subcommand(1);
  auto* serve = discovery->add_subcommand("server", "Run a discovery server until SIGINT/SIGTERM (as 'fastdds discovery' does)");
  DiscoveryServerOptions dso;
  dso.domain = default_domain();
  serve->add_option("--address", dso.address, "IPv4 address to listen on")->required();
  serve->add_option("--port", dso.port, "UDP port")->check(CLI::Range(1, 65535));
  serve->add_option("--id", dso.id, "server id (its GUID prefix, as 'fastdds discovery -i')")->check(CLI::Range(0, 255));
  serve->add_option("--domain", dso.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")->check(CLI::Range(0, 232));
  serve->add_option("--security", dso.security, "DDS Security: the keys folder; the server joins as identity 'discovery'");
  serve->callback([&] { status = discovery_server(dso); });

  // security
  auto* security = app.add_subcommand("security", "DDS Security: keys, governance and permissions from the graph");
  security->require_subcommand(1);
  std::string sec_graph, sec_keys, sec_ca;
  std::vector<std::string> sec_args;
  int sec_days = 365, sec_warn = 30;
  auto* sec_init = security->add_subcommand("init", "Make or update the keys folder of a graph (idempotent)");
  sec_init->add_option("GRAPH", sec_graph, "graph file")->required();
  sec_init->add_option("-o,--output", sec_keys, "the keys folder")->required();
  sec_init->add_option("--arg", sec_args, "graph argument NAME=VALUE (repeatable)");
  sec_init->add_option("--ca", sec_ca, "an existing authority's folder (ca.cert.pem, ca.key.pem); default: the keys folder's own");
  sec_init->add_option("--days", sec_days, "validity of new identity certificates [days]")->check(CLI::Range(1, 3650));
  sec_init->callback([&] {
    auto a = parse_args(sec_args);
    status = a ? security_init(sec_graph, *a, sec_keys, sec_ca, sec_days) : 2;
  });
  auto* sec_check = security->add_subcommand("check", "Check a keys folder against a graph: expiry, permissions, file modes, governance");
  sec_check->add_option("GRAPH", sec_graph, "graph file")->required();
  sec_check->add_option("KEYS", sec_keys, "the keys folder")->required();
  sec_check->add_option("--arg", sec_args, "graph argument NAME=VALUE (repeatable)");
  sec_check->add_option("--warn-days", sec_warn, "warn of certificates expiring within this many days")->check(CLI::Range(0, 3650));
  sec_check->callback([&] {
    auto a = parse_args(sec_args);
    status = a ? security_check(sec_graph, *a, sec_keys, sec_warn) : 2;
  });

  // topic
  auto* topic = app.add_subcommand("topic", "Live topics on a DDS domain");
  topic->require_subcommand(1);
  TopicOptions to;
  to.domain = default_domain();
  auto add_domain = [&](CLI::App* cmd) {
    cmd->add_option("--domain", to.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
        ->check(CLI::Range(0, 232));
    add_security(cmd, to.security);
  };
  std::string topic_name, topic_type, yaml_text, qos_name = "auto";
  bool show_types = false, verbose = false;
  int count = 0, window = 10000;
  double timeout = 0, rate = 0, hz_duration = 0;

  auto* list = topic->add_subcommand("list", "List the topics seen by discovery");
  list->add_flag("-t,--show-types", show_types, "show each topic's type");
  list->add_flag("-v,--verbose", verbose, "show publisher and subscriber counts");
  list->add_option("--wait", to.wait_s,
                   "discovery time [s] before listing (then until nothing new appears for 1 s); the default, "
                   "3.5 s, outlasts a participant's 3 s announcement period")
      ->check(kSecondsOrZero);
  list->preparse_callback([&](std::size_t) { to.wait_s = 3.5; });
  add_domain(list);
  list->callback([&] { status = topic_list(to, show_types, verbose); });

  auto* echo = topic->add_subcommand("echo", "Print a topic's samples as YAML");
  echo->add_option("TOPIC", topic_name)->required();
  echo->add_option("--type", topic_type, "type, if discovery cannot tell");
  auto* echo_count = echo->add_option("--count", count, "stop after N samples")->check(CLI::PositiveNumber);
  auto* echo_timeout = echo->add_option("--timeout", timeout, "give up after S seconds")->check(kSeconds);
  add_domain(echo);
  echo->callback([&] {
    status = topic_echo(to, topic_name, topic_type,
                        echo_count->count() ? std::optional<int>(count) : std::nullopt,
                        echo_timeout->count() ? std::optional<double>(timeout) : std::nullopt);
  });

  auto* hz = topic->add_subcommand("hz", "Measure a topic's publication rate");
  hz->add_option("TOPIC", topic_name)->required();
  hz->add_option("--window", window, "samples in the statistics window")->check(CLI::PositiveNumber);
  auto* hz_dur = hz->add_option("--duration", hz_duration, "measure for S seconds once a writer is found (found within 10 s)")->check(kSeconds);
  add_domain(hz);
  hz->callback([&] {
    status = topic_hz(to, topic_name, window,
                      hz_dur->count() ? std::optional<double>(hz_duration) : std::nullopt);
  });

  auto* pub = topic->add_subcommand("pub", "Publish a sample given as YAML");
  pub->add_option("TOPIC", topic_name)->required();
  pub->add_option("TYPE", topic_type, "message type, e.g. hubot::msg::Pedals")->required();
  pub->add_option("VALUES", yaml_text, "the sample as YAML; missing fields are zero")->default_val("{}");
  auto* pub_rate = pub->add_option("--rate", rate, "publish repeatedly at this rate [Hz]")->check(kHertz);
  auto* pub_count = pub->add_option("--count", count, "publish N samples")->check(CLI::PositiveNumber);
  pub->add_option("--qos", qos_name, "QoS profile (default: adapt to the subscribers)");
  int wait_matching = 1;
  auto* pub_wait = pub->add_option("-w,--wait-matching-subscriptions", wait_matching,
                                   "publish once N subscribers match; fail if they do not within 10 s "
                                   "(default: up to 2 s for the first)")
                       ->check(CLI::NonNegativeNumber);
  add_domain(pub);
  pub->callback([&] {
    PublishPlan plan;
    if (pub_rate->count()) plan.rate_hz = rate;
    if (pub_count->count()) plan.count = count;
    if (pub_wait->count()) plan.wait_matching = wait_matching;
    plan.qos = qos_name;
    status = topic_pub(to, topic_name, topic_type, yaml_text, plan);
  });

  auto* info = topic->add_subcommand("info", "A topic's type, publishers and subscribers (-v: each endpoint, its QoS, what it matches)");
  info->add_option("TOPIC", topic_name)->required();
  info->add_flag("-v,--verbose", verbose, "each endpoint, its QoS, and which writers each reader matches or why not");
  add_domain(info);
  info->callback([&] { status = topic_info(to, topic_name, verbose); });

  auto* bw = topic->add_subcommand("bw", "Measure the bandwidth a topic takes");
  bw->add_option("TOPIC", topic_name)->required();
  int bw_window = 100;
  bw->add_option("--window", bw_window, "samples in the statistics window")->check(CLI::PositiveNumber);
  auto* bw_dur = bw->add_option("--duration", hz_duration, "measure for S seconds once a writer is found (found within 10 s)")->check(kSeconds);
  add_domain(bw);
  bw->callback([&] {
    status = topic_bw(to, topic_name, bw_window, bw_dur->count() ? std::optional<double>(hz_duration) : std::nullopt);
  });

  // node, param: a running graph, as its processes tell it
  TopicOptions no;
  no.domain = default_domain();
  no.wait_s = 5.0;
  auto add_node_domain = [&](CLI::App* cmd) {
    cmd->add_option("--domain", no.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")->check(CLI::Range(0, 232));
    cmd->add_option("--wait", no.wait_s, "how long to wait for the running graphs to answer [s]")->check(kSeconds);
  };
  std::string node_name, param_name, param_value;
  auto* node = app.add_subcommand("node", "The components of the running graphs (wall clock)");
  node->require_subcommand(1);
  bool node_verbose = false;
  auto* node_list_cmd = node->add_subcommand("list", "List the running components, as <graph>/<component>");
  node_list_cmd->add_flag("-v,--verbose", node_verbose, "with each one's type, process, pid and host");
  add_node_domain(node_list_cmd);
  node_list_cmd->callback([&] { status = node_list(no, node_verbose); });
  auto* node_info_cmd = node->add_subcommand("info", "A running component: its host, process, ports, parameters, state and counters");
  node_info_cmd->add_option("NAME", node_name, "component, or <graph>/<component>")->required();
  add_node_domain(node_info_cmd);
  node_info_cmd->callback([&] { status = node_info(no, node_name); });

  auto* param = app.add_subcommand("param", "Parameters of running components");
  param->require_subcommand(1);
  auto* param_list_cmd = param->add_subcommand("list", "A running component's parameters, and which may change while it runs");
  param_list_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  add_node_domain(param_list_cmd);
  param_list_cmd->callback([&] { status = param_list(no, node_name); });
  auto* param_get_cmd = param->add_subcommand("get", "A running component's parameter, as now in force");
  param_get_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  param_get_cmd->add_option("NAME", param_name, "parameter")->required();
  add_node_domain(param_get_cmd);
  param_get_cmd->callback([&] { status = param_get(no, node_name, param_name); });
  auto* param_set_cmd = param->add_subcommand("set", "Change a parameter the component declares changeable, checked as at launch");
  param_set_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  param_set_cmd->add_option("NAME", param_name, "parameter")->required();
  param_set_cmd->add_option("VALUE", param_value, "the new value, as in a graph file (YAML)")->required();
  double param_timeout = 5.0;
  param_set_cmd->add_option("--timeout", param_timeout, "give up after S seconds without an answer")->check(kSeconds);
  add_node_domain(param_set_cmd);
  param_set_cmd->callback([&] { status = param_set(no, node_name, param_name, param_value, param_timeout); });

  // type
  auto* type = app.add_subcommand("type", "Registered message types");
  type->require_subcommand(1);
  type->add_subcommand("list", "List the registered types")->callback([&] { status = type_list(); });
  auto* type_show_cmd = type->add_subcommand("show", "Print a type's self-contained IDL");
  type_show_cmd->add_option("TYPE", topic_type)->required();
  type_show_cmd->callback([&] { status = type_show(topic_type); });

  // The rig the files are of: its task frame and each arm's reach.
  std::string rig_file;
  auto rig_option = [&](CLI::App* c) {
    c->add_option("--rig", rig_file, "the rig file (launch_configs/rigs/*.yaml; default: the simulated Raven)");
  };
  auto with_rig = [&](auto run) {
    try {
      const Rig rig = rig_of(rig_file);
      status = run(rig);
    } catch (const RigFileError& e) {
      std::cerr << "hubot: " << e.what() << "\n";
      status = 2;
    }
  };

  // learn, path, demo
  auto* learn_cmd = app.add_subcommand("learn", "Learn a task model from demonstrations");
  std::vector<std::string> demo_files;
  std::string model_out, states_range = "2..8";
  double safety_mm = 20.0, hysteresis_mm = 5.0;
  learn_cmd->add_option("DEMO", demo_files, "demonstrations: CSV files or MCAP recordings")->required();
  learn_cmd->add_option("-o,--output", model_out, "the task model file to write (YAML)")->required();
  learn_cmd->add_option("--safety-mm", safety_mm, "safety distance [mm]")->check(finite(0, 1000, "mm"));
  learn_cmd->add_option("--hysteresis-mm", hysteresis_mm, "hysteresis [mm]")->check(finite(0, 1000, "mm", true));
  learn_cmd->add_option("--states", states_range, "range of CHMM state counts, MIN..MAX");
  bool overwrite = false;
  learn_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(learn_cmd);
  learn_cmd->callback([&] {
    with_rig([&](const Rig& rig) { return learn(demo_files, model_out, safety_mm, hysteresis_mm, states_range, overwrite, rig); });
  });

  auto* path = app.add_subcommand("path", "Guiding paths of a task model");
  path->require_subcommand(1);
  auto* path_export_cmd = path->add_subcommand("export", "Write the guiding path as CSV");
  std::string model_in, landmarks_in, path_out;
  path_export_cmd->add_option("TASK", model_in, "task model file")->required();
  path_export_cmd->add_option("--landmarks", landmarks_in, "YAML with lm2: [x, y, z] and lm3: [x, y, z] [m]");
  path_export_cmd->add_option("-o,--output", path_out, "CSV file to write")->required();
  path_export_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(path_export_cmd);
  path_export_cmd->callback([&] { with_rig([&](const Rig& rig) { return path_export(model_in, landmarks_in, path_out, overwrite, rig); }); });

  auto* demo = app.add_subcommand("demo", "Synthetic demonstrations");
  demo->require_subcommand(1);
  auto* demo_gen = demo->add_subcommand("generate", "Write generated demonstrations (peg transfer, myomectomy) as CSV");
  int demo_count = 6;
  std::uint64_t demo_seed = 1;
  std::string demo_dir;
  demo_gen->add_option("--count", demo_count, "how many")->check(CLI::Range(1, 1000));
  demo_gen->add_option("--seed", demo_seed, "seed of the first; the others follow")->check(kDigits);
  demo_gen->add_option("-o,--output", demo_dir, "folder to write into")->required();
  demo_gen->add_flag("--overwrite", overwrite, "replace demonstration files that exist");
  bool fixed_board = false;
  demo_gen->add_flag("--fixed-board", fixed_board, "every demonstration on the same board: the sites where they nominally are");
  std::string demo_task = "peg_transfer";
  demo_gen->add_option("--task", demo_task, "peg_transfer, or myomectomy (the paper's second task)")
      ->check(CLI::IsMember({"peg_transfer", "myomectomy"}));
  double demo_slower = 1.0;
  demo_gen->add_option("--slower", demo_slower, "every phase this many times as long (1: a peg transfer of ~17 s)")
      ->check(finite(0.2, 50, ""));
  demo_gen->callback([&] { status = demo_generate(demo_count, demo_seed, demo_dir, overwrite, fixed_board, demo_task, demo_slower); });

  // study
  auto* study = app.add_subcommand("study", "The paper's user study, simulated (docs/study.md)");
  study->require_subcommand(1);
  auto* study_run_cmd = study->add_subcommand("run", "Run the simulated user study and write its tables, figures and report");
  StudyOptions study_o;
  study_run_cmd->add_option("-o,--output", study_o.out, "the study's folder (trials.csv, summary.json, report.md, figures/)")->required();
  study_run_cmd->add_option("--subjects", study_o.subjects, "subjects (the paper: 20)")->check(CLI::Range(1, 1000));
  study_run_cmd->add_option("--seed", study_o.seed, "the study's seed: the same seed gives the same numbers")->check(kDigits);
  study_run_cmd->add_option("--jobs", study_o.jobs, "trials run at once (default: one per core)")->check(CLI::Range(1, 64));
  study_run_cmd->add_option("--design", study_o.design, "within: the paper's protocol; between: half manual, half Hubot")
      ->check(CLI::IsMember({"within", "between"}));
  study_run_cmd->add_option("--automated-speed", study_o.automated_speed,
                            "automated surgemes this many times faster than demonstrated (1: the paper's; the envelope caps it)")
      ->check(CLI::Range(1.0, 10.0));
  study_run_cmd->add_option("--progress", study_o.progress,
                            "where the task is: windowed (the paper's search per arm) or forward (the forward algorithm over the CHMM states)")
      ->check(CLI::IsMember({"windowed", "forward"}));
  study_run_cmd->add_option("--graph", study_o.graph, "the trial graph (default: launch_configs/sim_study.yaml)");
  study_run_cmd->add_flag("--overwrite", study_o.overwrite, "replace an existing study folder");
  study_run_cmd->add_flag("!--no-figures", study_o.figures, "do not draw the figures");
  study_run_cmd->callback([&] { status = study_run(study_o); });

  // trial
  auto* trial = app.add_subcommand("trial", "Simulated trials");
  trial->require_subcommand(1);
  auto* trial_cmp = trial->add_subcommand("compare", "The measures of trial reports side by side (sim_operator's report)");
  std::vector<std::string> trial_reports;
  trial_cmp->add_option("REPORTS", trial_reports, "trial report files (YAML)")->required();
  trial_cmp->callback([&] { status = trial_compare(trial_reports); });
  auto* trial_prog = trial->add_subcommand(
      "progress", "Both estimators of task progress on recorded fully manual trials, against their offline alignment");
  std::string progress_model;
  std::vector<std::string> progress_recordings;
  trial_prog->add_option("--model", progress_model, "the task model file")->required();
  trial_prog->add_option("RECORDINGS", progress_recordings, "recorded fully manual trials (MCAP, with the robot and landmarks)")->required();
  rig_option(trial_prog);
  trial_prog->callback([&] { with_rig([&](const Rig& rig) { return trial_progress(progress_model, progress_recordings, rig); }); });

  // bag
  auto* bag = app.add_subcommand("bag", "MCAP recordings");
  bag->require_subcommand(1);
  BagRecordOptions bo;
  bo.domain = default_domain();
  auto* bag_rec = bag->add_subcommand("record", "Record topics of a DDS domain into MCAP");
  bag_rec->add_option("TOPICS", bo.topics, "topics to record");
  bag_rec->add_flag("-a,--all", bo.all, "record every topic");
  bag_rec->add_option("-e,--regex", bo.regex, "record the topics whose name matches");
  bag_rec->add_option("-x,--exclude", bo.exclude, "never record the topics whose name matches");
  bag_rec->add_option("-o,--output", bo.output, "MCAP file to write")->required();
  bag_rec->add_option("--compression", bo.compression, "zstd, lz4 or none")->default_val("zstd");
  bag_rec->add_flag("--overwrite", bo.overwrite, "replace the output file if it exists (the old one stays until the new one is complete)");
  double rec_duration = 0;
  auto* rec_dur = bag_rec->add_option("--duration", rec_duration, "stop after S seconds")->check(kSeconds);
  bag_rec->add_option("--split-size", bo.split_size_mb, "new file every N MB")->check(finite(0, 1e9, "MB", true));
  bag_rec->add_option("--split-duration", bo.split_duration_s, "new file every S seconds")->check(kSecondsOrZero);
  bag_rec->add_option("--domain", bo.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")->check(CLI::Range(0, 232));
  add_security(bag_rec, bo.security);
  bag_rec->callback([&] {
    if (rec_dur->count()) bo.duration_s = rec_duration;
    status = bag_record(bo);
  });
  std::string bag_file, bag_out;
  auto* bag_info_cmd = bag->add_subcommand("info", "Topics, counts, rates, times and losses of a recording");
  bag_info_cmd->add_option("FILE", bag_file)->required();
  bag_info_cmd->callback([&] { status = bag_info(bag_file); });
  auto* bag_recover_cmd = bag->add_subcommand("recover", "Rebuild a complete file from a damaged recording");
  bag_recover_cmd->add_option("IN", bag_file)->required();
  bag_recover_cmd->add_option("-o,--output", bag_out, "the complete MCAP file to write")->required();
  bag_recover_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  bag_recover_cmd->callback([&] { status = bag_recover(bag_file, bag_out, overwrite); });
  auto* bag_migrate_cmd = bag->add_subcommand("migrate", "Rewrite a recording of an older Hubot with this build's message definitions");
  bag_migrate_cmd->add_option("IN", bag_file)->required();
  bag_migrate_cmd->add_option("-o,--output", bag_out, "the MCAP file to write")->required();
  bag_migrate_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  bag_migrate_cmd->callback([&] { status = bag_migrate(bag_file, bag_out, overwrite); });

  BagPlayOptions po;
  po.domain = default_domain();
  auto* bag_play_cmd = bag->add_subcommand("play", "Replay a recording onto a DDS domain");
  bag_play_cmd->add_option("FILE", po.file)->required();
  bag_play_cmd->add_option("-r,--rate", po.rate, "playback speed")->check(CLI::Range(0.001, 1000.0));
  bag_play_cmd->add_option("--start-offset", po.start_offset_s, "skip the first S seconds")->check(kSecondsOrZero);
  bag_play_cmd->add_flag("-l,--loop", po.loop, "start again at the end (Ctrl-C to stop)");
  bag_play_cmd->add_option("--topics", po.topics, "replay only these topics");
  bag_play_cmd->add_option("--remap", po.remap, "publish a topic under another name: recorded:=new");
  bag_play_cmd->add_option("--domain", po.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")->check(CLI::Range(0, 232));
  add_security(bag_play_cmd, po.security);
  bag_play_cmd->callback([&] { status = bag_play(po); });

  auto* bag_export_cmd = bag->add_subcommand("export", "Write a recording as CSV: one file per topic, or a demonstration");
  std::string csv_dir, demo_out;
  DemoTopics demo_topics;
  double demo_rate = 50.0;
  bag_export_cmd->add_option("FILE", bag_file)->required();
  auto* csv_opt = bag_export_cmd->add_option("--csv", csv_dir, "folder: one CSV per topic, flattened field names");
  auto* demo_opt = bag_export_cmd->add_option("--demo", demo_out, "the demonstration CSV of the learning phase");
  csv_opt->excludes(demo_opt);
  bag_export_cmd->add_option("--rate", demo_rate, "demonstration sampling rate [Hz]")->check(CLI::Range(1.0, 1000.0));
  bag_export_cmd->add_option("--robot-topic", demo_topics.robot, "RobotState topic")->default_val(demo_topics.robot);
  bag_export_cmd->add_option("--landmarks-topic", demo_topics.landmarks, "Landmarks topic")->default_val(demo_topics.landmarks);
  bag_export_cmd->add_flag("--overwrite", overwrite, "replace output files that exist");
  rig_option(bag_export_cmd);
  bag_export_cmd->callback([&] {
    if (csv_opt->count()) status = bag_export_csv(bag_file, csv_dir, overwrite);
    else if (demo_opt->count())
      with_rig([&](const Rig& rig) { return bag_export_demo(bag_file, demo_topics, demo_rate, demo_out, overwrite, rig); });
    else {
      std::cerr << "hubot bag export: give --csv DIR or --demo FILE.csv\n";
      status = 2;
    }
  });

  // view
  // pedals
  auto* pedals_cmd = app.add_subcommand("pedals", "The console's foot pedals");
  pedals_cmd->require_subcommand(1);
  auto* pedals_test_cmd = pedals_cmd->add_subcommand("test", "Show each pedal live: key codes, and the pedals down (as the pedals component reads them)");
  PedalsTestOptions pedal_opts;
  double pedals_duration = 0;
  std::string pedals_kind = "evdev";
  pedals_test_cmd->add_option("DEVICE", pedal_opts.devices, "the input device(s): /dev/input/by-id/...-event-kbd")->required();
  pedals_test_cmd->add_option("--kind", pedals_kind, "evdev, or pipe: named pipes of input_event records")->check(CLI::IsMember({"evdev", "pipe"}));
  pedals_test_cmd->add_option("--takeover-key", pedal_opts.keys[0], "key code of the takeover pedal")->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd->add_option("--collaborate-key", pedal_opts.keys[1], "key code of the collaborate pedal")->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd->add_option("--step-back-key", pedal_opts.keys[2], "key code of the step-back pedal")->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd->add_option("--engage-key", pedal_opts.keys[3], "key code of the engage pedal")->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd->add_option("--debounce", pedal_opts.debounce_s, "seconds a pedal's new state must hold")->check(finite(0, 1, "seconds", true));
  auto* pedals_dur = pedals_test_cmd->add_option("--duration", pedals_duration, "stop after this many seconds")->check(kSeconds);
  pedals_test_cmd->callback([&] {
    pedal_opts.pipe = pedals_kind == "pipe";
    if (pedals_dur->count()) pedal_opts.duration_s = pedals_duration;
    status = pedals_test(pedal_opts);
  });

  auto* view_cmd = app.add_subcommand("view", "Serve the domain's topics live to Foxglove or Lichtblick (Foxglove WebSocket)");
  ViewOptions vo;
  vo.domain = default_domain();
  view_cmd->add_option("--address", vo.address, "address to listen on (default 127.0.0.1; 0.0.0.0: the network)");
  view_cmd->add_option("--port", vo.port, "TCP port (default 8765)")->check(CLI::Range(0, 65535));
  view_cmd->add_option("--max-buffered-mb", vo.max_buffered_mb,
                       "a client with more than this waiting loses samples, counted (default 4)")
      ->check(CLI::Range(0.001, 1024.0));
  view_cmd->add_option("--domain", vo.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")->check(CLI::Range(0, 232));
  double view_duration = 0;
  auto* view_dur = view_cmd->add_option("--duration", view_duration, "stop after S seconds")->check(kSeconds);
  add_security(view_cmd, vo.security);
  view_cmd->callback([&] {
    if (view_dur->count()) vo.duration_s = view_duration;
    status = view(vo);
  });

  // vision, calibrate
  auto* vision = app.add_subcommand("vision", "The stereo endoscope's markers, on files");
  vision->require_subcommand(1);
  auto* detect = vision->add_subcommand("detect", "Print the landmarks found in a stereo pair");
  std::string stereo_file, hand_eye_file, left_img, right_img;
  bool json = false;
  detect->add_option("--stereo", stereo_file, "the stereo calibration (OpenCV FileStorage YAML)")->required();
  detect->add_option("LEFT", left_img, "left image")->required();
  detect->add_option("RIGHT", right_img, "right image")->required();
  detect->add_option("--hand-eye", hand_eye_file, "hand-eye file: landmarks in the task frame (else the left camera frame)");
  detect->add_flag("--json", json, "one JSON array of {id, position, confidence}");
  rig_option(detect);
  detect->callback([&] { with_rig([&](const Rig& rig) { return vision_detect(stereo_file, left_img, right_img, hand_eye_file, json, rig); }); });
  auto* sim_endo = vision->add_subcommand("simulated-endoscope", "Write the simulated endoscope's true calibration files");
  std::string sim_dir;
  sim_endo->add_option("-o,--output", sim_dir, "folder for stereo.yaml and hand_eye.yaml")->required();
  sim_endo->add_flag("--overwrite", overwrite, "replace files that exist");
  sim_endo->callback([&] { status = vision_simulated_endoscope(sim_dir, overwrite); });

  auto* calibrate = app.add_subcommand("calibrate", "Stereo and hand-eye calibration");
  calibrate->require_subcommand(1);
  auto* cal_stereo = calibrate->add_subcommand("stereo", "Calibrate the stereo endoscope from chessboard views");
  std::string board, left_dir, right_dir, cal_out;
  double square_mm = 0;
  cal_stereo->add_option("--board", board, "inner corners, COLSxROWS (e.g. 9x6)")->required();
  cal_stereo->add_option("--square-mm", square_mm, "square side [mm]")->required();
  cal_stereo->add_option("LEFT_DIR", left_dir, "left images")->required();
  cal_stereo->add_option("RIGHT_DIR", right_dir, "right images (the same file names)")->required();
  cal_stereo->add_option("-o,--output", cal_out, "calibration file to write")->required();
  cal_stereo->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  cal_stereo->callback([&] { status = calibrate_stereo_cmd(board, square_mm, left_dir, right_dir, cal_out, overwrite); });
  auto* cal_he = calibrate->add_subcommand("hand-eye", "The camera to each arm's base frame, from tool positions and tool markers");
  std::string pairs_csv, he_recording;
  auto* pairs_opt = cal_he->add_option("--pairs", pairs_csv, "CSV: arm,robot_x,robot_y,robot_z (task frame),camera_x,camera_y,camera_z (left camera) [m]");
  auto* rec_opt = cal_he->add_option("--recording", he_recording, "MCAP with robot/measured_cp and vision/landmarks (left camera frame)");
  pairs_opt->excludes(rec_opt);
  cal_he->add_option("-o,--output", cal_out, "hand-eye file to write")->required();
  cal_he->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(cal_he);
  cal_he->callback([&] {
    if (!pairs_opt->count() && !rec_opt->count()) {
      std::cerr << "hubot calibrate hand-eye: give --pairs FILE.csv or --recording FILE.mcap\n";
      status = 2;
      return;
    }
    with_rig([&](const Rig& rig) { return calibrate_hand_eye_cmd(pairs_csv, he_recording, cal_out, overwrite, rig); });
  });

  // The shell's completion (scripts/hubot-completion.bash): not a command of its own.
  if (argc > 1 && std::string(argv[1]) == "__complete") return complete(app, {argv + 2, argv + argc}, default_domain());
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RequiredError& e) {
    if (!explain_missing_subcommand(app)) app.exit(e);
    return 2;
  } catch (const CLI::ExtrasError& e) {
    if (!explain_missing_subcommand(app)) app.exit(e);
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 1;
  }
  return status;
}
