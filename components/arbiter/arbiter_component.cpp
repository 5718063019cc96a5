// arbiter: the execution phase's 1 kHz loop — the three collaboration modes. Robot state,
// master state, pedals, the guiding path (from the learner's topic, or a model file anchored
// on the site landmarks) and the landmarks in; robot commands (increments in the manual modes,
// absolute targets in AUTOMATED) and the arbiter state (mode, path index and target per arm,
// why the mode last changed) out, each stamped with the robot state it was made from. The
// logic is hubot::execution::Arbiter.
//
// Real-time: the cycle and the handlers of the 1 kHz inputs are real-time sections
// (hubot/core/realtime.hpp): they neither allocate, free nor lock, whatever happens — a mode
// change, a request, an alarm — and say what happened through the loop log. What allocates —
// a path from the learner, landmarks that re-anchor the model — is handled on the component's
// slow side (Context::subscribe_slow), and the result handed to the cycle through mailboxes:
// the cycle swaps the new path in and gives the old one back to be freed there. The texts it
// publishes (the reason, the alarm) are copied into room made once, and cut to it.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <hubot/core/mailbox.hpp>
#include <hubot/core/pose.hpp>
#include <hubot/core/realtime.hpp>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <hubot/runtime/loop_log.hpp>
#include <memory>
#include <optional>

#include "hubot/arbiter/learned_path.hpp"
#include "hubot/execution/arbiter.hpp"
#include "hubot/execution/arrival.hpp"
#include "hubot/execution/process_alarms.hpp"
#include "hubot/execution/teleop_parameters.hpp"
#include "hubot/learning/task_model.hpp"

namespace hubot::components {

using namespace hubot::execution;

// The library's enums and the messages' enums: each conversion is a switch over every
// enumerator (no default), so a value added to one list and not the other does not compile.
/// The request and its name; nullopt for a value no enumerator has (a malformed sample).
constexpr std::optional<std::pair<Request, const char*>> request_of(msg::ArbiterAction a) {
  switch (a) {
    case msg::ARBITER_RECORD_START:
      return std::pair{Request::kRecordStart, "record start"};
    case msg::ARBITER_RECORD_STOP:
      return std::pair{Request::kRecordStop, "record stop"};
    case msg::ARBITER_REPLAY:
      return std::pair{Request::kReplay, "replay"};
    case msg::ARBITER_REPLAY_STOP:
      return std::pair{Request::kReplayStop, "replay stop"};
  }
  return std::nullopt;
}

class ArbiterComponent : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("arbiter",
                         "The three collaboration modes: fully manual, haptic guidance, automated")
        .input(topics::robot_measured_cp, "sensor", "state of both arms")
        .input(topics::masters_measured_cp, "sensor", "both haptic masters")
        .input(topics::console_pedals, "default", "takeover, collaborate, step back")
        .optional_input(topics::learner_guiding_path, "latched", "the learned path, anchored")
        .optional_input(topics::vision_landmarks, "sensor", "site landmarks (ids 2 and 3)")
        .optional_input(topics::arbiter_request, "default",
                        "record the motion in situ, replay it (fully manual)")
        .output(topics::robot_servo_cp, "command",
                "increments (manual) or absolute targets (automated)")
        .output(topics::arbiter_state, "sensor", "mode, path index and target per arm")
        .sole_writer(topics::arbiter_state)
        .rate(topics::robot_servo_cp,
              [](const ParamMap&) {
                return PortRate{0, std::string(topics::robot_measured_cp.name), 0};
              })
        .rate(topics::arbiter_state,
              [](const ParamMap&) {
                return PortRate{0, std::string(topics::robot_measured_cp.name), 0};
              })
        .param_string("model", "",
                      "task model file to anchor on the site landmarks (else the learner's path)")
        .param_string("progress", "forward",
                      "where the task is: the forward algorithm over the path's CHMM states (a "
                      "path without them: windowed), or the paper's windowed search per arm",
                      {"windowed", "forward"})
        .param_int(
            "window", 30, "", {1, 10000},
            "points searched ahead on each arm's path (w; a pause of the path counts as one)")
        .changeable("window")
        .param_double("grasp_weight", 2.0, "", {0.0, 100.0},
                      "weight of the grasp in the search distance")
        .declare(execution::teleoperation_parameters<ComponentSpec>)
        .rig()
        .param_double("stale", 0.02, "s", {0.002, 1.0},
                      "robot or master state older than this: fully manual")
        .param_double("safety_distance", 0.02, "m", {0.0, 0.2},
                      "no automated start with a tool this close")
        .param_double(
            "approach_speed", 0.02, "m/s", {0.001, 0.2},
            "entering automated: a tool off the path joins it at this speed while it moves on")
        .param_double("automated_speed", 1.0, "", {1.0, 10.0},
                      "automated surgemes this many times faster than demonstrated (never beyond "
                      "the envelope's tool speed)")
        .param_double("site_timeout", 3.0, "s", {0.0, 60.0},
                      "a site landmark seen, then not for this long: fully manual (0: never)")
        .param_double("landmarks_timeout", 0.5, "s", {0.0, 60.0},
                      "landmarks heard, then none at all for this long (vision gone): fully manual "
                      "(0: never)")
        .param_double("pedals_timeout", 0.0, "s", {0.0, 60.0},
                      "the pedals heard, then not for this long: fully manual (0: never; the "
                      "pedals component repeats at 20 Hz)")
        .param_double("landmark_lateness", 0.5, "s", {0.0, 60.0},
                      "landmarks that took this much longer to arrive than the fastest are stale: "
                      "refused (0: all taken)")
        .run_on_own_thread(ThreadPriority::kRealtime);
  }

  explicit ArbiterComponent(Context& ctx)
      : ctx_(ctx),
        loop_log_(ctx.loop_log()),
        commands_(ctx.publisher(topics::robot_servo_cp)),
        states_(ctx.publisher(topics::arbiter_state)),
        arbiter_(options(ctx)) {
    make_room(state_);
    states_.reserve_slots(make_room);
    last_reason_.reserve(kTextBytes);
    if (const std::string file = ctx.param<std::string>("model"); !file.empty())
      model_ = learning::load_task_model(file, rig_of(ctx.param<std::string>("rig")));
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) { on_robot(s); });
    ctx.subscribe(topics::masters_measured_cp,
                  [this](const msg::MasterState& s) { on_masters(s); });
    ctx.subscribe(topics::console_pedals, [this](const msg::Pedals& p) {
      const RealtimeSection section("arbiter cycle");
      arbiter_.pedals(p.takeover(), p.collaborate(), p.step_back(), now_s());
    });
    ctx.subscribe_slow(topics::learner_guiding_path,
                       [this](const msg::GuidingPath& p) { on_path(p); });
    ctx.subscribe_slow(topics::vision_landmarks,
                       [this](const msg::Landmarks& l) { on_landmarks(l); });
    ctx.subscribe(topics::arbiter_request, [this](const msg::ArbiterRequest& r) { on_request(r); });
    ctx.on_parameter_change([this](const std::string& name, const ParamValue& v) -> std::string {
      if (name != "window") return "not changeable";
      arbiter_.set_search_window(static_cast<std::size_t>(std::get<std::int64_t>(v)));
      return {};
    });
    // Only this arbiter commands the robot: another writer of robot/servo_cp (refused by the
    // robot's side) is an alarm, and the arbiter stays fully manual while it is there.
    ctx.on_writer_alarm([this](const WriterAlarm& a) {
      if (!a.alarm()) {
        arbiter_.alarm({});
        return;
      }
      std::string others;
      for (const auto& o : a.others) others += (others.empty() ? "'" : ", '") + o + "'";
      arbiter_.alarm("second writer of " + a.topic + ": " + others + " (its commands are refused)");
    });
    // What the launch says of the other processes (a recorder restarted, a helper down): shown
    // to the surgeon in the state (the overlay and the scene draw it); the robot goes on.
    ctx.on_launch_notice([this](const LaunchNotice& n) {
      alarms_.note(n.kind == LaunchNotice::Kind::kDied   ? execution::ProcessAlarms::Kind::kDied
                   : n.kind == LaunchNotice::Kind::kBack ? execution::ProcessAlarms::Kind::kBack
                                                         : execution::ProcessAlarms::Kind::kDown,
                   n.process, n.text, now_s());
      if (alarms_.update(now_s()))
        loop_log_.warn("{}", alarms_.text().empty() ? "no process alarm" : alarms_.text());
    });
    ctx.timer(
        std::chrono::seconds(1), [this] { alarms_.update(now_s()); }, "process alarms");
    if (model_) {  // before anything runs: in place at once
      anchor();
      take_handovers();
    }
    // The cycle runs on each robot state (the robot's own rate, 1 kHz on the rig: no timer phase
    // between a state and the command made from it); a 1 kHz watchdog runs it when no state
    // comes, so a lost robot is noticed and the robot held.
    ctx.timer(
        std::chrono::milliseconds(1),
        [this] {
          if (now_s() - last_cycle_s_ > 0.0015)
            cycle(static_cast<std::uint64_t>(ctx_.now().count()));
        },
        "watchdog");
  }

 private:
  static ArbiterOptions options(Context& ctx) {
    ArbiterOptions o;
    o.rig = rig_of(ctx.param<std::string>("rig"));
    o.estimate = ctx.param<std::string>("progress") == "forward" ? ProgressEstimate::kForward
                                                                 : ProgressEstimate::kWindowed;
    o.progress.window = static_cast<std::size_t>(ctx.param<std::int64_t>("window"));
    o.progress.grasp_weight = ctx.param<double>("grasp_weight");
    o.scale = ctx.param<double>("scale");
    const char* names[2] = {"left_itp_to_robot", "right_itp_to_robot"};
    for (std::size_t a = 0; a < 2; ++a)
      o.frames[a].itp_to_robot =
          rotation_from_row_major(ctx.param<std::vector<double>>(names[a]), names[a]);
    o.stale_s = ctx.param<double>("stale");
    o.safety_m = ctx.param<double>("safety_distance");
    o.approach_speed = ctx.param<double>("approach_speed");
    o.automated_speed = ctx.param<double>("automated_speed");
    o.pedals_timeout_s = ctx.param<double>("pedals_timeout");
    o.site_timeout_s = ctx.param<double>("site_timeout");
    o.landmarks_timeout_s = ctx.param<double>("landmarks_timeout");
    return o;
  }

  /// When something arrived, how long ago: the steady clock (a step of the system clock never
  /// makes a stale input fresh). Stamps set on another host are aged on wall_s().
  double now_s() const { return static_cast<double>(ctx_.steady_now().count()) * 1e-9; }
  double wall_s() const { return static_cast<double>(ctx_.now().count()) * 1e-9; }

  void on_robot(const msg::RobotState& s) noexcept {
    const RealtimeSection section("arbiter cycle");
    arbiter_.robot(tools_of(s), s.valid(), now_s());
    cycle(stamp_ns(s.header()));
  }

  void on_masters(const msg::MasterState& s) noexcept {
    const RealtimeSection section("arbiter cycle");
    std::array<MasterReading, 2> m;
    for (std::size_t a = 0; a < 2; ++a) {
      const auto& in = s.masters()[a];
      m[a].position = from_msg(in.stylus().position());
      m[a].orientation = from_msg(in.stylus().orientation());
      m[a].grasp = in.grasp();
      m[a].clutch = in.clutch();
    }
    // What the surgeon is told: the first master that says what is wrong with it.
    std::string_view why;
    for (std::size_t a = 0; a < 2 && why.empty(); ++a) {
      const auto f = static_cast<std::size_t>(s.masters()[a].fault());
      if (!s.masters()[a].valid() && f > 0 && f < master_faults_[a].size())
        why = master_faults_[a][f];
    }
    arbiter_.masters(m, s.valid(), now_s(), why);
  }

  // Slow side. A path for the cycle: both arms, checked, and what it is (for the log).
  struct PathUpdate {
    std::array<ArmPath, 2> paths;
    std::array<Eigen::Vector3d, 2> sites{Eigen::Vector3d::Zero(),
                                         Eigen::Vector3d::Zero()};  ///< it is anchored on
    ProgressModel states;  ///< the CHMM states on it (none: the windowed search)
  };

  /// One CHMM state for both arms' chains.
  static void add_state(ProgressModel& m, std::size_t first, std::size_t last, double stay,
                        const std::array<Eigen::Vector4d, 2>& mean,
                        const std::array<Eigen::Matrix4d, 2>& covariance) {
    for (std::size_t a = 0; a < 2; ++a) {
      ProgressState s;
      s.first = first;
      s.last = last;
      s.stay = stay;
      s.mean = mean[a];
      s.covariance = covariance[a];
      m.arms[a].push_back(s);
    }
  }

  void on_path(const msg::GuidingPath& g) {
    if (model_) return;  // a model file was given: it wins
    auto u = std::make_unique<PathUpdate>();
    u->paths = paths_of(g);
    for (std::size_t k = 0; k < 2; ++k) u->sites[k] = from_msg(g.sites()[k]);
    u->states.step_s = g.state_step();
    for (const auto& q : g.states()) {
      std::array<Eigen::Vector4d, 2> mean;
      std::array<Eigen::Matrix4d, 2> covariance;
      for (std::size_t a = 0; a < 2; ++a)
        for (int r = 0; r < 4; ++r) {
          mean[a](r) = q.arms()[a].mean()[static_cast<std::size_t>(r)];
          for (int c = 0; c < 4; ++c)
            covariance[a](r, c) = q.arms()[a].covariance()[static_cast<std::size_t>(4 * r + c)];
        }
      add_state(u->states, q.first(), q.last(), q.stay(), mean, covariance);
    }
    hand_over(std::move(u), "the learner's path");
  }

  /// Slow side: a checked path goes to the cycle; a refused one is logged and dropped.
  void hand_over(std::unique_ptr<PathUpdate> u, const std::string& what) {
    try {
      arbiter_.check_path(u->paths);
    } catch (const std::invalid_argument& e) {
      ctx_.log().error("{} refused: {}", what, e.what());
      return;
    }
    // States that do not fit the path are refused alone: the windowed search still finds the task.
    if (!u->states.empty()) try {
        arbiter_.prepare_progress(u->states, u->paths[0].size());
      } catch (const std::invalid_argument& e) {
        ctx_.log().error(
            "{}: its CHMM states refused ({}); the windowed search finds where the task is", what,
            e.what());
        u->states = ProgressModel{};
      }
    ctx_.log().info("guiding path: {} ({} points, {} CHMM states)", what, u->paths[0].size(),
                    u->states.arms[0].size());
    paths_.put(std::move(u));
  }

  void on_request(const msg::ArbiterRequest& r) noexcept {
    const RealtimeSection section("arbiter cycle");
    const auto request = request_of(r.action());
    if (!request) {
      loop_log_.warn("arbiter request {} is not known; ignored", static_cast<int>(r.action()));
      return;
    }
    const auto [what, name] = *request;
    std::string_view why;
    if (arbiter_.request(what, now_s(), why))
      loop_log_.info("{} ({} samples recorded)", name, arbiter_.recorded());
    else
      loop_log_.warn("{} refused: {}", name, why);
  }

  /// Slow side: the task sites for the safety distance, and the model re-anchored on them.
  void on_landmarks(const msg::Landmarks& l) {
    // Landmarks in another frame (a camera's, before hand-eye calibration) are not robot positions.
    if (!in_task_frame(l.header().frame_id())) {
      if (refused_frame_.value() == 0)
        ctx_.log().error("landmarks in frame '{}' refused: the path is anchored in '{}'",
                         l.header().frame_id(), kTaskFrame);
      refused_frame_.add();
      return;
    }
    // Stale landmarks (a backlog after a stall, a link holding packets) are never taken as fresh.
    if (!arrival_.fresh(static_cast<double>(stamp_ns(l.header())) * 1e-9, wall_s())) {
      if (refused_late_.value() == 0)
        ctx_.log().warn("landmarks refused: they arrived {:.3f} s later than the fastest (stale)",
                        arrival_.lateness_s());
      refused_late_.add();
      return;
    }
    bool changed = false;
    sites_.heard_s = now_s();  // vision is there, whatever it sees
    for (const auto& item : l.items()) {
      if (item.confidence() <= 0.0f || (item.id() != 2 && item.id() != 3)) continue;
      const Eigen::Vector3d p = from_msg(item.position());
      if (!arbiter_.plausible_site(
              p)) {  // not finite, or where no tool can reach (reads options only)
        refused_sites_.add();
        continue;
      }
      auto& slot = sites_.place[item.id() - 2];
      if (!slot || (*slot - p).norm() > 1e-3) changed = true;
      slot = p;
      sites_.seen_s[item.id() - 2] =
          now_s();  // when it arrived: the vision host's clock may differ
    }
    sites_box_.put(std::make_unique<Arbiter::Sites>(sites_));
    // A model is anchored once both sites are seen, and again only while fully manual.
    const bool both = sites_.place[0] && sites_.place[1];
    if (changed && model_ && both &&
        (!anchored_ || mode_.load(std::memory_order_acquire) == Mode::kFullyManual))
      anchor();
  }

  /// The model's path on the sites seen so far (the demonstrated ones for those not seen),
  /// handed over.
  void anchor() {
    learning::SiteLandmarks s = model_->demonstrated;
    if (sites_.place[0]) s.lm2 = *sites_.place[0];
    if (sites_.place[1]) s.lm3 = *sites_.place[1];
    auto u = std::make_unique<PathUpdate>();
    try {
      LearnedPath learned = learned_path(*model_, s);
      u->paths = std::move(learned.paths);
      u->states = std::move(learned.states);
    } catch (const learning::DataError& e) {
      ctx_.log().error("the model on the sites: {}", e.what());
      return;
    }
    u->sites = {s.lm2, s.lm3};
    anchored_ = sites_.place[0] && sites_.place[1];
    hand_over(std::move(u), anchored_ ? "the model anchored on the site landmarks"
                                      : "the model on its demonstrated sites");
  }

  /// Control side: what the slow side has handed over, swapped in (the old path goes back).
  void take_handovers() noexcept {
    if (auto s = sites_box_.take()) {
      arbiter_.set_sites(*s);
      sites_box_.retire(std::move(s));
    }
    if (auto u = paths_.take()) {
      arbiter_.set_path_sites(u->sites);
      arbiter_.adopt_path(u->paths);             // u now holds the old path
      arbiter_.adopt_progress_model(u->states);  // and the old states
      if (arbiter_.estimate() == ProgressEstimate::kForward) forward_paths_.add();
      paths_.retire(std::move(u));
      paths_taken_.add();
    }
  }

  /// One cycle; the command and state carry `stamp`, the time of the robot state they come from.
  void cycle(std::uint64_t stamp) noexcept {
    const RealtimeSection section("arbiter cycle");
    take_handovers();
    last_cycle_s_ = now_s();
    const ArbiterCommand c = arbiter_.cycle(last_cycle_s_);
    set_stamp(command_.header(), stamp);
    command_.header().seq(++command_seq_);
    command_.kind(c.kind == ArbiterCommand::Kind::kAbsolute ? msg::COMMAND_ABSOLUTE
                                                            : msg::COMMAND_INCREMENT);
    for (std::size_t a = 0; a < 2; ++a) {
      auto& arm = command_.arms()[a];
      arm.active(false);
      if (c.kind == ArbiterCommand::Kind::kAbsolute && c.targets[a]) {
        to_msg(*c.targets[a], arm.target());
        arm.grasp(c.targets[a]->grasp);
        arm.active(true);
      } else if (c.kind == ArbiterCommand::Kind::kIncrement && c.steps[a]) {
        to_msg(c.steps[a]->dp, c.steps[a]->dq, arm.target());
        arm.grasp(c.steps[a]->dgrasp);
        arm.active(true);
      }
    }
    commands_.publish(command_);

    mode_.store(arbiter_.mode(), std::memory_order_release);
    if (arbiter_.mode() != last_mode_ || arbiter_.reason() != last_reason_) {
      loop_log_.info("{}: {}", mode_name(arbiter_.mode()), arbiter_.reason());
      last_mode_ = arbiter_.mode();
      copy_cut(arbiter_.reason(), last_reason_);
    }
    set_stamp(state_.header(), stamp);
    state_.header().seq(++state_seq_);
    state_.mode(to_msg(arbiter_.mode()));
    copy_cut(arbiter_.reason(), state_.reason());
    copy_cut(alarms_.text(), state_.alarm());
    for (int a = 0; a < 2; ++a) {
      auto& arm = state_.arms()[static_cast<std::size_t>(a)];
      arm.path_index(static_cast<std::uint32_t>(arbiter_.index(a)));
      if (const PathPoint* p = arbiter_.guide_point(a)) {
        to_msg(p->position, arm.target());
        arm.target_grasp(p->grasp);
      }
    }
    states_.publish(state_);
    if (++cycles_ % 1000 == 0) count_refusals();
  }

  void on_stop() override { count_refusals(); }

  /// The room of a published text (the reason, the alarm): made once, never outgrown.
  static constexpr std::size_t kTextBytes = 512;
  static void make_room(msg::ArbiterState& s) {
    s.reason().reserve(kTextBytes);
    s.alarm().reserve(kTextBytes);
  }
  /// `from` into `to`'s room, cut to it.
  static void copy_cut(std::string_view from, std::string& to) noexcept {
    from = from.substr(0, kTextBytes);
    if (to != from) to.assign(from);
  }

  void count_refusals() {
    const Refusals& r = arbiter_.refusals();
    refused_robot_.set(r.robot);
    refused_masters_.set(r.masters);
    refused_targets_.set(r.targets);
  }

  Context& ctx_;
  LoopLog& loop_log_;
  Publisher<msg::RobotCommand> commands_;
  Publisher<msg::ArbiterState> states_;
  Arbiter arbiter_;
  execution::ProcessAlarms alarms_;
  // "left master: not calibrated ...: robot held", per master and fault, made once (the
  // cycle does not allocate).
  const std::array<std::array<std::string, 6>, 2> master_faults_ = [] {
    std::array<std::array<std::string, 6>, 2> t;
    for (std::size_t a = 0; a < 2; ++a)
      for (std::size_t f = 1; f < 6; ++f)
        t[a][f] = std::string(a == 0 ? "left" : "right") +
                  " master: " + std::string(haptics::master_fault_text(static_cast<int>(f))) +
                  ": robot held";
    return t;
  }();
  std::optional<learning::TaskModel> model_;
  // Slow side: the sites seen, and whether the model is anchored on both.
  Arbiter::Sites sites_;
  bool anchored_ = false;
  // Slow side → control side.
  Mailbox<PathUpdate> paths_;
  Mailbox<Arbiter::Sites> sites_box_;
  std::atomic<Mode> mode_{Mode::kFullyManual};  // control side → slow side
  msg::RobotCommand command_;
  msg::ArbiterState state_;
  std::uint32_t command_seq_ = 0, state_seq_ = 0;
  std::uint64_t cycles_ = 0;
  // Finite but implausible inputs, refused (outside the rig's envelope).
  Counter refused_robot_ = ctx_.counter("robot states refused (outside the envelope)");
  Counter refused_masters_ = ctx_.counter("master states refused (outside their reach)");
  Counter refused_sites_ = ctx_.counter("landmarks refused (outside the workspace)");
  Counter refused_frame_ = ctx_.counter("landmarks refused (not in the task frame)");
  Counter refused_late_ = ctx_.counter("landmarks refused (stale: arrived late)");
  execution::ArrivalCheck arrival_{ctx_.param<double>("landmark_lateness")};  // slow side
  Counter refused_targets_ = ctx_.counter("targets refused (outside the workspace)");
  Counter paths_taken_ = ctx_.counter("guiding paths taken");
  Counter forward_paths_ = ctx_.counter("of them followed by the forward algorithm");
  Mode last_mode_ = Mode::kFullyManual;
  double last_cycle_s_ = -1;
  std::string last_reason_;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::ArbiterComponent)
