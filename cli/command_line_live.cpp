// The hubot command line's wiring (command_line.hpp): the live domain — topics, nodes, parameters,
// types, the pedals' test, the live view.
#include "command_line.hpp"

namespace hubot::cli {

void CommandLine::add_topic_commands() {
  // topic
  auto* topic = app.add_subcommand("topic", "Live topics on a DDS domain");
  topic->require_subcommand(1);
  to.domain = default_domain();

  auto* list = topic->add_subcommand("list", "List the topics seen by discovery");
  list->add_flag("-t,--show-types", show_types, "show each topic's type");
  list->add_flag("-v,--verbose", verbose, "show publisher and subscriber counts");
  list->add_option("--wait", to.wait_s,
                   "discovery time [s] before listing (then until nothing new appears for 1 s); "
                   "the default, "
                   "3.5 s, outlasts a participant's 3 s announcement period")
      ->check(kSecondsOrZero);
  list->preparse_callback([=, this](std::size_t) { to.wait_s = 3.5; });
  add_domain(list);
  list->callback([=, this] { status = topic_list(to, show_types, verbose); });

  auto* echo = topic->add_subcommand("echo", "Print a topic's samples as YAML");
  echo->add_option("TOPIC", topic_name)->required();
  echo->add_option("--type", topic_type, "type, if discovery cannot tell");
  auto* echo_count =
      echo->add_option("--count", count, "stop after N samples")->check(CLI::PositiveNumber);
  auto* echo_timeout =
      echo->add_option("--timeout", timeout, "give up after S seconds")->check(kSeconds);
  add_domain(echo);
  echo->callback([=, this] {
    status = topic_echo(to, topic_name, topic_type,
                        echo_count->count() ? std::optional<int>(count) : std::nullopt,
                        echo_timeout->count() ? std::optional<double>(timeout) : std::nullopt);
  });

  auto* hz = topic->add_subcommand("hz", "Measure a topic's publication rate");
  hz->add_option("TOPIC", topic_name)->required();
  hz->add_option("--window", window, "samples in the statistics window")
      ->check(CLI::PositiveNumber);
  auto* hz_dur = hz->add_option("--duration", hz_duration,
                                "measure for S seconds once a writer is found (found within 10 s)")
                     ->check(kSeconds);
  add_domain(hz);
  hz->callback([=, this] {
    status = topic_hz(to, topic_name, window,
                      hz_dur->count() ? std::optional<double>(hz_duration) : std::nullopt);
  });

  auto* pub = topic->add_subcommand("pub", "Publish a sample given as YAML");
  pub->add_option("TOPIC", topic_name)->required();
  pub->add_option("TYPE", topic_type, "message type, e.g. hubot::msg::Pedals")->required();
  pub->add_option("VALUES", yaml_text, "the sample as YAML; missing fields are zero")
      ->default_val("{}");
  auto* pub_rate =
      pub->add_option("--rate", rate, "publish repeatedly at this rate [Hz]")->check(kHertz);
  auto* pub_count =
      pub->add_option("--count", count, "publish N samples")->check(CLI::PositiveNumber);
  pub->add_option("--qos", qos_name, "QoS profile (default: adapt to the subscribers)");
  auto* pub_wait =
      pub->add_option("-w,--wait-matching-subscriptions", wait_matching,
                      "publish once N subscribers match; fail if they do not within 10 s "
                      "(default: up to 2 s for the first)")
          ->check(CLI::NonNegativeNumber);
  add_domain(pub);
  pub->callback([=, this] {
    PublishPlan plan;
    if (pub_rate->count()) plan.rate_hz = rate;
    if (pub_count->count()) plan.count = count;
    if (pub_wait->count()) plan.wait_matching = wait_matching;
    plan.qos = qos_name;
    status = topic_pub(to, topic_name, topic_type, yaml_text, plan);
  });

  auto* info = topic->add_subcommand(
      "info",
      "A topic's type, publishers and subscribers (-v: each endpoint, its QoS, what it matches)");
  info->add_option("TOPIC", topic_name)->required();
  info->add_flag("-v,--verbose", verbose,
                 "each endpoint, its QoS, and which writers each reader matches or why not");
  add_domain(info);
  info->callback([=, this] { status = topic_info(to, topic_name, verbose); });

  auto* bw = topic->add_subcommand("bw", "Measure the bandwidth a topic takes");
  bw->add_option("TOPIC", topic_name)->required();
  bw->add_option("--window", bw_window, "samples in the statistics window")
      ->check(CLI::PositiveNumber);
  auto* bw_dur = bw->add_option("--duration", hz_duration,
                                "measure for S seconds once a writer is found (found within 10 s)")
                     ->check(kSeconds);
  add_domain(bw);
  bw->callback([=, this] {
    status = topic_bw(to, topic_name, bw_window,
                      bw_dur->count() ? std::optional<double>(hz_duration) : std::nullopt);
  });
}

void CommandLine::add_node_param_commands() {
  // node, param: a running graph, as its processes tell it
  no.domain = default_domain();
  no.wait_s = 5.0;
  auto* node = app.add_subcommand("node", "The components of the running graphs (wall clock)");
  node->require_subcommand(1);
  auto* node_list_cmd =
      node->add_subcommand("list", "List the running components, as <graph>/<component>");
  node_list_cmd->add_flag("-v,--verbose", node_verbose,
                          "with each one's type, process, pid and host");
  add_node_domain(node_list_cmd);
  node_list_cmd->callback([=, this] { status = node_list(no, node_verbose); });
  auto* node_info_cmd = node->add_subcommand(
      "info", "A running component: its host, process, ports, parameters, state and counters");
  node_info_cmd->add_option("NAME", node_name, "component, or <graph>/<component>")->required();
  add_node_domain(node_info_cmd);
  node_info_cmd->callback([=, this] { status = node_info(no, node_name); });

  auto* param = app.add_subcommand("param", "Parameters of running components");
  param->require_subcommand(1);
  auto* param_list_cmd = param->add_subcommand(
      "list", "A running component's parameters, and which may change while it runs");
  param_list_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  add_node_domain(param_list_cmd);
  param_list_cmd->callback([=, this] { status = param_list(no, node_name); });
  auto* param_get_cmd =
      param->add_subcommand("get", "A running component's parameter, as now in force");
  param_get_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  param_get_cmd->add_option("NAME", param_name, "parameter")->required();
  add_node_domain(param_get_cmd);
  param_get_cmd->callback([=, this] { status = param_get(no, node_name, param_name); });
  auto* param_set_cmd = param->add_subcommand(
      "set", "Change a parameter the component declares changeable, checked as at launch");
  param_set_cmd->add_option("NODE", node_name, "component, or <graph>/<component>")->required();
  param_set_cmd->add_option("NAME", param_name, "parameter")->required();
  param_set_cmd->add_option("VALUE", param_value, "the new value, as in a graph file (YAML)")
      ->required();
  param_set_cmd->add_option("--timeout", param_timeout, "give up after S seconds without an answer")
      ->check(kSeconds);
  add_node_domain(param_set_cmd);
  param_set_cmd->callback(
      [=, this] { status = param_set(no, node_name, param_name, param_value, param_timeout); });
}

void CommandLine::add_type_commands() {
  // type
  auto* type = app.add_subcommand("type", "Registered message types");
  type->require_subcommand(1);
  type->add_subcommand("list", "List the registered types")->callback([=, this] {
    status = type_list();
  });
  auto* type_show_cmd = type->add_subcommand("show", "Print a type's self-contained IDL");
  type_show_cmd->add_option("TYPE", topic_type)->required();
  type_show_cmd->callback([=, this] { status = type_show(topic_type); });
}

void CommandLine::add_view_commands() {
  // view
  // pedals
  auto* pedals_cmd = app.add_subcommand("pedals", "The console's foot pedals");
  pedals_cmd->require_subcommand(1);
  auto* pedals_test_cmd = pedals_cmd->add_subcommand(
      "test",
      "Show each pedal live: key codes, and the pedals down (as the pedals component reads them)");
  pedals_test_cmd
      ->add_option("DEVICE", pedal_opts.devices,
                   "the input device(s): /dev/input/by-id/...-event-kbd")
      ->required();
  pedals_test_cmd
      ->add_option("--kind", pedals_kind, "evdev, or pipe: named pipes of input_event records")
      ->check(CLI::IsMember({"evdev", "pipe"}));
  pedals_test_cmd
      ->add_option("--takeover-key", pedal_opts.keys[0], "key code of the takeover pedal")
      ->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd
      ->add_option("--collaborate-key", pedal_opts.keys[1], "key code of the collaborate pedal")
      ->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd
      ->add_option("--step-back-key", pedal_opts.keys[2], "key code of the step-back pedal")
      ->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd->add_option("--engage-key", pedal_opts.keys[3], "key code of the engage pedal")
      ->check(CLI::Range(0, 0x2ff));
  pedals_test_cmd
      ->add_option("--debounce", pedal_opts.debounce_s, "seconds a pedal's new state must hold")
      ->check(finite(0, 1, "seconds", true));
  auto* pedals_dur =
      pedals_test_cmd->add_option("--duration", pedals_duration, "stop after this many seconds")
          ->check(kSeconds);
  pedals_test_cmd->callback([=, this] {
    pedal_opts.pipe = pedals_kind == "pipe";
    if (pedals_dur->count()) pedal_opts.duration_s = pedals_duration;
    status = pedals_test(pedal_opts);
  });

  auto* view_cmd = app.add_subcommand(
      "view", "Serve the domain's topics live to Foxglove or Lichtblick (Foxglove WebSocket)");
  vo.domain = default_domain();
  view_cmd->add_option("--address", vo.address,
                       "address to listen on (default 127.0.0.1; 0.0.0.0: the network)");
  view_cmd->add_option("--port", vo.port, "TCP port (default 8765)")->check(CLI::Range(0, 65535));
  view_cmd
      ->add_option("--max-buffered-mb", vo.max_buffered_mb,
                   "a client with more than this waiting loses samples, counted (default 4)")
      ->check(CLI::Range(0.001, 1024.0));
  view_cmd->add_option("--domain", vo.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  auto* view_dur =
      view_cmd->add_option("--duration", view_duration, "stop after S seconds")->check(kSeconds);
  add_security(view_cmd, vo.security);
  view_cmd->callback([=, this] {
    if (view_dur->count()) vo.duration_s = view_duration;
    status = view(vo);
  });
}

}  // namespace hubot::cli
