// The `hubot` command line: one function per command; each returns the exit status
// (0 success, 1 failure, 2 bad usage or bad input).
#pragma once

#include <sys/types.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hubot/learning/demonstration.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/graph.hpp"

namespace CLI {
class App;
}
namespace YAML {
class Node;
}
namespace hubot {
struct TypeInfo;
}
namespace hubot::security {
struct Plan;
}

namespace hubot::cli {

int component_list();
int component_describe(const std::string& type);

int graph_check(const std::string& file, const GraphArgs& args,
                const std::map<std::string, std::string>& host_addresses = {});
int graph_show(const std::string& file, const GraphArgs& args, const std::string& out,
               bool overwrite);

struct LaunchOptions {
  std::string file;
  GraphArgs args;
  std::vector<std::string> raw_args;  // as given, for child processes
  std::string host;
  std::vector<std::string> raw_host_addresses;  // as given, for child processes
  std::map<std::string, std::string> host_addresses;
  std::vector<std::string> only;
  std::vector<std::string> except;
  std::optional<double> duration_s;
  std::string process;     // run only this process group, HOST/PROCESS (set for child processes)
  std::string security;    // the keys folder (DDS Security); empty: the graph's
  bool show_args = false;  // list the graph's arguments, run nothing
  std::string clock_origin = "now";  // the simulated clock's start (parse_clock_origin)
};
int launch(const LaunchOptions& options);
/// --clock-origin: "now" (this second), nanoseconds since the Unix epoch, or a UTC date
/// ("2026-12-20T09:30:00Z", a fraction of a second allowed); nullopt, and `why`, otherwise.
std::optional<std::int64_t> parse_clock_origin(const std::string& text, std::string* why);
/// NAME=ADDR pairs of --host-address; nullopt (and a message) when one is malformed.
std::optional<std::map<std::string, std::string>> parse_host_addresses(
    const std::vector<std::string>& raw);

struct DiscoveryServerOptions {
  std::string address;
  int port = 11811;
  int id = 0;
  int domain = 0;
  std::string security;  // the keys folder: joins as identity "discovery"
};
int discovery_server(const DiscoveryServerOptions& o);

/// A tool's DDS Security: `--security KEYS --identity NAME` (docs/security.md).
struct ToolSecurity {
  std::string keys;  ///< empty: $HUBOT_SECURITY_KEYS, else unsecured
  std::string identity = "monitor";
};

struct TopicOptions {
  int domain = 0;
  double wait_s = 2.0;
  ToolSecurity security;
};
/// The tool's participant: through $ROS_DISCOVERY_SERVER when set, secured as --identity
/// with --security; null (and a message) when its identity's files fail the check.
std::unique_ptr<DdsSession> tool_session(const TopicOptions& o);
int topic_list(const TopicOptions& o, bool show_types, bool verbose);
/// A topic's type, publishers and subscribers; `verbose`: each endpoint, its QoS, and which
/// writers each reader matches or why not.
int topic_info(const TopicOptions& o, const std::string& topic, bool verbose);
/// The bandwidth a topic takes, over the last `window` samples, printed each second.
int topic_bw(const TopicOptions& o, const std::string& topic, int window,
             std::optional<double> duration_s);
// A running graph, as its processes tell it (node_cmd.cpp, docs/introspection.md).
int node_list(const TopicOptions& o, bool verbose);
int node_info(const TopicOptions& o, const std::string& name);
int param_list(const TopicOptions& o, const std::string& node);
int param_get(const TopicOptions& o, const std::string& node, const std::string& name);
int param_set(const TopicOptions& o, const std::string& node, const std::string& name,
              const std::string& value, double timeout_s);
/// The running graphs as Graphviz dot, by host; the topics that cross between hosts in red.
int graph_show_live(const TopicOptions& o);
/// The topics discovery finds once it settles, within o.wait_s at most (for completion).
std::vector<std::string> live_topics(const TopicOptions& o);
int topic_echo(const TopicOptions& o, const std::string& topic, const std::string& type,
               std::optional<int> count, std::optional<double> timeout_s);
int topic_hz(const TopicOptions& o, const std::string& topic, int window,
             std::optional<double> duration_s);
/// How `topic pub` publishes: once, or at a rate, N times or until stopped.
struct PublishPlan {
  std::optional<double> rate_hz;
  std::optional<int> count;
  std::string qos = "auto";
  /// Publish only once this many subscribers match (`-w`, as ROS 2's
  /// --wait-matching-subscriptions), or fail after 10 s; unset: wait up to 2 s for the first.
  /// Matched as the writer sees it: a subscriber may match the writer a moment later, so a
  /// single volatile sample can still miss it; a short burst does not.
  std::optional<int> wait_matching;
};
int topic_pub(const TopicOptions& o, const std::string& topic, const std::string& type,
              const std::string& yaml, const PublishPlan& plan);
struct PedalsTestOptions {
  std::vector<std::string> devices;
  bool pipe = false;  ///< named pipes of input_event records (the pedals component's kind: pipe)
  std::array<int, 4> keys{
      30, 48, 46, 32};  ///< takeover, collaborate, step back, engage (the component's defaults)
  double debounce_s = 0.02;
  std::optional<double> duration_s;
};
/// Each pedal live (hubot pedals test): 0 at the end, 1 a device that cannot be opened or is lost.
int pedals_test(const PedalsTestOptions& o);

int type_list();
/// The registered type of a full name, or of a unique short one ("RobotState"); null, and a
/// message naming it (unknown, or the types it may be), otherwise.
const TypeInfo* named_type(const std::string& name);
int type_show(const std::string& type);

/// Outputs are refused when they are an input, or exist without `overwrite` (exit 2), and are
/// written under a temporary name and renamed into place (hubot/core/files.hpp).
/// `rig`: the rig the demonstrations and models are of (--rig FILE; hubot/core/rig.hpp).
int learn(const std::vector<std::string>& demos, const std::string& out, double safety_mm,
          double hysteresis_mm, const std::string& states, bool overwrite, const Rig& rig);
int path_export(const std::string& model_file, const std::string& landmarks_file,
                const std::string& out, bool overwrite, const Rig& rig);
/// `fixed_board`: every demonstration on the same board (no spread of the sites).
/// `duration_scale`: every phase stretched (1: a peg transfer of ~17 s).
int demo_generate(int count, std::uint64_t seed, const std::string& dir, bool overwrite,
                  bool fixed_board = false, const std::string& task = "peg_transfer",
                  double duration_scale = 1.0);
/// The measures of simulated trials side by side; 1 if one was not completed.
int trial_compare(const std::vector<std::string>& reports);
/// Both estimators of task progress on recorded fully manual trials (exit 2 for bad input).
int trial_progress(const std::string& model, const std::vector<std::string>& recordings,
                   const Rig& rig);

struct BagRecordOptions {
  std::vector<std::string> topics;
  bool all = false;
  std::string regex, exclude;
  std::string output;
  std::string compression = "zstd";
  std::optional<double> duration_s;
  double split_size_mb = 0, split_duration_s = 0;
  int domain = 0;
  bool overwrite = false;
  ToolSecurity security;
};
int bag_record(const BagRecordOptions& o);
int bag_info(const std::string& file);
int bag_recover(const std::string& in, const std::string& out, bool overwrite);
/// A recording of an older Hubot rewritten with this build's definitions (recorded_types.hpp).
int bag_migrate(const std::string& in, const std::string& out, bool overwrite);
int bag_export_csv(const std::string& file, const std::string& dir, bool overwrite);
struct BagPlayOptions {
  std::string file;
  double rate = 1.0, start_offset_s = 0;
  bool loop = false;
  std::vector<std::string> topics, remap;
  int domain = 0;
  ToolSecurity security;
};
int bag_play(const BagPlayOptions& o);

/// Where a recording's demonstration data is.
struct DemoTopics {
  std::string robot = "robot/measured_cp";
  std::string landmarks = "vision/landmarks";
  std::string arbiter = "arbiter/state";  ///< if recorded: samples only while fully manual
};
/// The demonstration in a recording, sampled at `rate` [Hz] by the learner's rule; throws
/// learning::DataError naming the file and the message.
learning::Demonstration demonstration_from_recording(const std::string& file,
                                                     const DemoTopics& topics, double rate,
                                                     const Rig& rig);
int bag_export_demo(const std::string& file, const DemoTopics& topics, double rate,
                    const std::string& out, bool overwrite, const Rig& rig);

/// Vision on files (exit 2 for bad input, naming the file and what is wrong).
int vision_detect(const std::string& stereo, const std::string& left, const std::string& right,
                  const std::string& hand_eye, bool json, const Rig& rig);
int vision_simulated_endoscope(const std::string& dir, bool overwrite);
int calibrate_stereo_cmd(const std::string& board, double square_mm, const std::string& left_dir,
                         const std::string& right_dir, const std::string& out, bool overwrite);
/// From a CSV of pairs (`pairs_csv`) or a recording (`recording`), one of them.
/// The tools' positions (task frame) go into each arm's frame through `rig`; it prints where the
/// two fits place the camera and the green base they measure; exit 1 when they disagree.
int calibrate_hand_eye_cmd(const std::string& pairs_csv, const std::string& recording,
                           const std::string& out, bool overwrite, const Rig& rig);

/// DDS Security (docs/security.md): the identity of a graph's process, the identities of a
/// graph and what each may do (`problems`: components whose topics cannot be named), the
/// files of one identity, and their check before a participant uses them (false and a message).
std::string identity_of(const std::string& host, const std::string& process);
security::Plan security_plan(const CheckedGraph& g, std::vector<std::string>& problems);
SecurityOptions security_options(const std::string& keys, const std::string& identity);
bool verify_security(const std::string& keys, const std::string& identity, int domain);
int security_init(const std::string& file, const GraphArgs& args, const std::string& keys,
                  const std::string& ca, int days);
/// A tool's identity `identity` in `keys` ($HUBOT_SECURITY_KEYS when empty): not enabled
/// without keys; nullopt (and a message) when its files fail the check.
std::optional<SecurityOptions> tool_security(const std::string& keys, const std::string& identity,
                                             int domain);
int security_check(const std::string& file, const GraphArgs& args, const std::string& keys,
                   int warn_days);

/// This executable's path, to start more of itself.
std::string self_path();
/// Starts `argv` as a child that dies with this process; its output to `log` if given. -1
/// (errno set) if it cannot.
/// `ready`: also a pipe whose read end it sets; the child writes to it once it has started
/// (signal_ready, through the environment variable kReadyFdVariable).
/// `notice`: also a pipe whose non-blocking write end it sets; the child's runtime reads the
/// launch's notices of the other processes from its read end (kLaunchNoticeFd, LaunchNotice).
pid_t spawn(std::vector<std::string> argv, const std::string& log = {}, int* ready = nullptr,
            int* notice = nullptr);
inline constexpr const char* kReadyFdVariable = "HUBOT_READY_FD";
/// A process spawned with a ready pipe says it has started (nothing otherwise).
void signal_ready();

/// `hubot study run` (docs/study.md).
struct StudyOptions {
  int subjects = 20;
  std::uint64_t seed = 1;
  int jobs = 0;  ///< 0: one per core
  std::string design = "within";
  double automated_speed =
      1.0;  ///< the arbiter's automated_speed in every Hubot trial (1: the paper's)
  std::string progress =
      "forward";  ///< the arbiter's estimator of task progress in every Hubot trial
  std::string
      graph;  ///< the trial graph (default: the source tree's launch_configs/sim_study.yaml)
  std::string out;
  bool overwrite = false;
  bool figures = true;
};
int study_run(const StudyOptions& o);

/// `hubot __complete WORD...`: the candidates for the last word, one a line; 1 when the shell
/// should complete a file name instead (scripts/hubot-completion.bash).
int complete(const CLI::App& app, const std::vector<std::string>& words, int domain);

/// Runs one component (`type`, with `params`) as a graph of its own on the wall clock, until
/// `duration`, a shutdown it asks for, or Ctrl-C: a tool on the domain (bag record, bag play,
/// view). Exit status: 0, 1 (a failure), 2 (it could not start: bad parameters or files).
int run_alone(const std::string& command, const std::string& type, const YAML::Node& params,
              int domain, std::optional<double> duration_s, const std::string& what,
              const ToolSecurity& security);

/// `hubot view`: the domain's topics, live, over the Foxglove WebSocket protocol (docs/live.md).
struct ViewOptions {
  std::string address = "127.0.0.1";
  int port = 8765;
  double max_buffered_mb = 4.0;  ///< per client, before it loses samples
  int domain = 0;
  std::optional<double> duration_s;
  ToolSecurity security;
};
int view(const ViewOptions& o);

/// Parses "k=v" strings; on a malformed one prints why and returns nullopt.
std::optional<GraphArgs> parse_args(const std::vector<std::string>& raw);

}  // namespace hubot::cli
