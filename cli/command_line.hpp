// The hubot command line's wiring: each command, its options and the function it calls
// (commands.hpp). The options live in this object, bound to CLI11 while it parses, and the
// callbacks set `status`. Built by main(); one function per command group.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hubot/core/rig_file.hpp"
#include "options.hpp"

namespace hubot::cli {

class CommandLine {
 public:
  explicit CommandLine(CLI::App& app);
  /// The exit status the command given left (0 until one ran).
  int status = 0;

 private:
  void add_component_commands();
  void add_graph_commands();
  void add_launch_commands();
  void add_discovery_commands();
  void add_security_commands();
  void add_topic_commands();
  void add_node_param_commands();
  void add_type_commands();
  void add_learning_commands();
  void add_study_commands();
  void add_trial_commands();
  void add_bag_commands();
  void add_view_commands();
  void add_vision_commands();

  // Options several commands share.
  /// --domain and the tool's DDS Security, for the topic commands.
  void add_domain(CLI::App* cmd) {
    cmd->add_option("--domain", to.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
        ->check(CLI::Range(0, 232));
    add_security(cmd, to.security);
  }
  /// --domain and --wait, for the node and param commands.
  void add_node_domain(CLI::App* cmd) {
    cmd->add_option("--domain", no.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
        ->check(CLI::Range(0, 232));
    cmd->add_option("--wait", no.wait_s, "how long to wait for the running graphs to answer [s]")
        ->check(kSeconds);
  }
  /// --rig: the rig the files are of (its task frame and each arm's reach).
  void rig_option(CLI::App* c) {
    c->add_option("--rig", rig_file,
                  "the rig file (launch_configs/rigs/*.yaml; default: the simulated Raven)");
  }
  /// Runs `run(rig)` on the --rig given, or says why the rig file is refused.
  template <class F>
  void with_rig(F run) {
    try {
      const Rig rig = rig_of(rig_file);
      status = run(rig);
    } catch (const RigFileError& e) {
      std::cerr << "hubot: " << e.what() << "\n";
      status = 2;
    }
  }

  CLI::App& app;
  std::string type_arg;
  std::string graph_file;
  std::vector<std::string> graph_args;
  std::vector<std::string> check_hosts;
  std::string dot_out;
  bool show_overwrite = false;
  bool show_live = false;
  TopicOptions live_options;
  LaunchOptions lo;
  double duration = 0;
  DiscoveryServerOptions dso;
  std::string sec_graph;
  std::string sec_keys;
  std::string sec_ca;
  std::vector<std::string> sec_args;
  int sec_days = 365;
  int sec_warn = 30;
  TopicOptions to;
  std::string topic_name;
  std::string topic_type;
  std::string yaml_text;
  std::string qos_name = "auto";
  bool show_types = false;
  bool verbose = false;
  int count = 0;
  int window = 10000;
  double timeout = 0;
  double rate = 0;
  double hz_duration = 0;
  int wait_matching = 1;
  int bw_window = 100;
  TopicOptions no;
  std::string node_name;
  std::string param_name;
  std::string param_value;
  bool node_verbose = false;
  double param_timeout = 5.0;
  std::string rig_file;
  std::vector<std::string> demo_files;
  std::string model_out;
  std::string states_range = "2..8";
  double safety_mm = 20.0;
  double hysteresis_mm = 5.0;
  bool overwrite = false;
  std::string model_in;
  std::string landmarks_in;
  std::string path_out;
  int demo_count = 6;
  std::uint64_t demo_seed = 1;
  std::string demo_dir;
  bool fixed_board = false;
  std::string demo_task = "peg_transfer";
  double demo_slower = 1.0;
  StudyOptions study_o;
  std::vector<std::string> trial_reports;
  std::string progress_model;
  std::vector<std::string> progress_recordings;
  BagRecordOptions bo;
  double rec_duration = 0;
  std::string bag_file;
  std::string bag_out;
  BagPlayOptions po;
  std::string csv_dir;
  std::string demo_out;
  DemoTopics demo_topics;
  double demo_rate = 50.0;
  PedalsTestOptions pedal_opts;
  double pedals_duration = 0;
  std::string pedals_kind = "evdev";
  ViewOptions vo;
  double view_duration = 0;
  std::string stereo_file;
  std::string hand_eye_file;
  std::string left_img;
  std::string right_img;
  bool json = false;
  std::string sim_dir;
  std::string board;
  std::string left_dir;
  std::string right_dir;
  std::string cal_out;
  double square_mm = 0;
  std::string pairs_csv;
  std::string he_recording;
};

}  // namespace hubot::cli
