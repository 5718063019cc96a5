// sim_operator: a simulated surgeon for the simulated rig — the adapter of study::Operator, the
// human-factors model (docs/study.md). It works through the task's script (scripts.hpp) on the
// two masters (sim/hands, read by the sim_touch driver), watching the tools as through the
// endoscope (robot/measured_cp) and the mode on the screen (arbiter/state): aimed movements,
// corrective sub-movements, pauses, clutching; it feels the rendered force through the springy
// hold of the simulated Touch (its hand yields), keeps the engage pedal down, presses
// collaborate at the start when Hubot is on, and rests its hands while the robot moves on its
// own; told to (takeover_at), it takes over mid-trial, works fully manually for a while and
// hands back to Hubot. Who it is comes from the study's population (population_seed, subject;
// subject 0 is the demonstrator, the practised surgeon who gave the demonstrations); trial is
// its practice. When its script is done it reports the trial — completion time, master and
// robot path lengths measured as the study defines them (study::PathMeter), efficiency,
// clutches, corrections, the mode timeline — and ends the launch.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <hubot/core/rig.hpp>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <random>

#include "hubot/core/files.hpp"
#include "hubot/execution/teleop.hpp"
#include "hubot/execution/teleop_parameters.hpp"
#include "hubot/study/measures.hpp"
#include "hubot/study/operator.hpp"
#include "hubot/study/population.hpp"
#include "hubot/study/scripts.hpp"

namespace hubot::components {

using namespace hubot::execution;

class SimOperator : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("sim_operator",
                         "A simulated surgeon doing a peg transfer or a myomectomy on the masters")
        .input(topics::robot_measured_cp, "sensor", "the tools, as seen on the screen")
        .input(topics::masters_measured_cp, "sensor", "the masters in its hands")
        .optional_input(topics::arbiter_state, "sensor", "the collaboration mode")
        .output(topics::sim_hands, "sensor", "where its hands hold the styluses")
        .output(topics::console_pedals, "default", "engage, collaborate")
        .output(topics::arbiter_request, "default",
                "in-situ recording and replay (the fully manual myomectomy's laser passes)")
        .param_bool("hubot", true,
                    "press collaborate at the start (Hubot on); off: fully manual throughout")
        .param_int("seed", 100, "", {0, 1000000}, "its motor noise and pauses this trial")
        .param_int("subject", 0, "", {0, 1000},
                   "who it is: subject N of the study's population (0: the demonstrator)")
        .param_int("subjects", 20, "", {1, 1000},
                   "the population's size (who is a surgeon depends on it)")
        .param_int("population_seed", 1, "", {0, 1000000},
                   "the population the subject is drawn from")
        .param_int("trial", 1, "", {1, 100}, "its trial of this task: the practice it has had")
        .param_string("task", "peg_transfer",
                      "its task: peg_transfer, or myomectomy (site2: the organ, site3: the uterus)")
        .param_doubles("site2", {0.05, 0.06, -0.12}, "m", {-1.0, 1.0},
                       "where it picks the object (site landmark 2), task frame", 3)
        .param_doubles("site3", {0.05, -0.04, -0.12}, "m", {-1.0, 1.0},
                       "where it places it (site landmark 3), task frame", 3)
        .param_doubles("view_axis", {0, 0, -1}, "", {-1.0, 1.0},
                       "the endoscope's viewing direction, task frame (depth is judged along it)",
                       3)
        .declare(execution::teleoperation_parameters<ComponentSpec>)
        .rig()
        .param_double("tremor", 0.0001, "m", {0.0, 0.01},
                      "hand tremor (standard deviation of a 50 ms random offset)")
        .param_doubles("workspace", {0.08, 0.06, 0.035}, "m", {0.01, 1.0},
                       "master workspace half-extents: it clutches near the edge", 3)
        .param_double("timeout", 900.0, "s", {1.0, 3600.0}, "the trial fails if not done by then")
        .param_string("report", "", "also write the trial's measures to this YAML file")
        .param_string("tool_path", "",
                      "also write the tools' path (20 Hz, task frame) to this CSV file")
        .param_bool("stop_when_done", true,
                    "end the launch when the task is done (false: rest, the graph runs on)")
        .param_double("takeover_at", 0.0, "s", {0.0, 3600.0},
                      "with Hubot on: press takeover this long into the trial (0: never)")
        .param_double("takeover_for", 3.0, "s", {0.1, 3600.0},
                      "then work fully manually this long and press collaborate")
        .param_double("step_back_at", 0.0, "s", {0.0, 3600.0},
                      "with Hubot on: press step back this long into the trial (0: never)");
  }

  explicit SimOperator(Context& ctx)
      : ctx_(ctx),
        hands_out_(ctx.publisher(topics::sim_hands)),
        pedals_out_(ctx.publisher(topics::console_pedals)),
        request_out_(ctx.publisher(topics::arbiter_request)),
        hubot_(ctx.param<bool>("hubot")),
        tremor_(ctx.param<double>("tremor")),
        timeout_(ctx.param<double>("timeout")),
        report_(ctx.param<std::string>("report")),
        tool_path_(ctx.param<std::string>("tool_path")),
        takeover_at_(ctx.param<double>("takeover_at")),
        takeover_for_(ctx.param<double>("takeover_for")),
        step_back_at_(ctx.param<double>("step_back_at")),
        subject_(static_cast<int>(ctx.param<std::int64_t>("subject"))),
        trial_(static_cast<int>(ctx.param<std::int64_t>("trial"))),
        rng_(static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed"))) {
    const char* names[2] = {"left_itp_to_robot", "right_itp_to_robot"};
    const double scale = ctx.param<double>("scale");
    std::array<Eigen::Matrix3d, 2> to_hand;
    for (std::size_t a = 0; a < 2; ++a) {
      ArmFrames f;
      f.itp_to_robot = rotation_from_row_major(ctx.param<std::vector<double>>(names[a]), names[a]);
      for (int i = 0; i < 3; ++i)
        to_hand[a].col(i) = f.robot_to_touch(Eigen::Vector3d::Unit(i)) / scale;
    }
    auto vec = [&](const char* name) {
      const auto v = ctx.param<std::vector<double>>(name);
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    const Eigen::Vector3d view = vec("view_axis");
    if (!(view.norm() > 0.1))
      throw std::invalid_argument("view_axis must be a direction, not [0, 0, 0]");
    study::OperatorParams who = study::Population::demonstrator();
    if (subject_ > 0) {
      const int count = static_cast<int>(ctx.param<std::int64_t>("subjects"));
      if (subject_ > count)
        throw std::invalid_argument("subject " + std::to_string(subject_) + " is not among the " +
                                    std::to_string(count) + " subjects");
      const auto drawn = study::draw_subjects(
          study::Population::calibrated(),
          static_cast<std::uint64_t>(ctx.param<std::int64_t>("population_seed")), count,
          study::experienced_of(count), study::myomectomy_of(count));
      who = drawn[static_cast<std::size_t>(subject_ - 1)].params;
    }
    const std::string task = ctx.param<std::string>("task");
    if (task != "peg_transfer" && task != "myomectomy")
      throw std::invalid_argument("task: peg_transfer or myomectomy, not '" + task + "'");
    // Fully manual, it records the first laser pass in situ and has the arbiter replay it.
    auto script = task == "myomectomy"
                      ? study::myomectomy_script(vec("site2"), vec("site3"), !hubot_)
                      : study::peg_transfer_script(vec("site2"), vec("site3"));
    operator_ = std::make_unique<study::Operator>(
        std::move(script), who, to_hand, vec("workspace"), view, trial_,
        static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed")));
    for (auto& h : hands_.hands()) {
      h.stylus().orientation().w(1);
      h.grasp(0.8);
    }
    if (!tool_path_.empty()) {
      path_file_.open(tool_path_);
      if (!path_file_) throw std::runtime_error("cannot write the tool path " + tool_path_);
      path_file_ << "t_s,left_x_m,left_y_m,left_z_m,right_x_m,right_y_m,right_z_m\n";
    }
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) { on_robot(s); });
    ctx.subscribe(topics::masters_measured_cp,
                  [this](const msg::MasterState& m) { on_masters(m); });
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& s) { on_mode(s); });
    ctx.timer(
        std::chrono::milliseconds(1), [this] { cycle(); }, "hands");
  }

  void on_stop() override {
    const double t = (done_s_ >= 0 ? done_s_ : now_s()) - start_s_;
    std::string timeline;
    for (const auto& [when, mode] : modes_)
      timeline += (timeline.empty() ? "" : ", ") + fmt::format("{:.2f} s {}", when, mode);
    const double master[2] = {master_[0].length(), master_[1].length()},
                 robot[2] = {robot_[0].length(), robot_[1].length()};
    // The efficiency of an arm whose master did not move cannot be computed: it says so.
    auto eff = [&](std::size_t a) { return master[a] > 0 ? robot[a] / master[a] : std::nan(""); };
    // A measure that cannot be computed is "not measured" (log) or null (report), never nan or inf.
    auto text = [](double v, const char* unit) {
      return std::isfinite(v) ? fmt::format("{:.3f}{}", v, unit) : std::string("not measured");
    };
    auto yaml = [](double v) {
      return std::isfinite(v) ? fmt::format("{}", v) : std::string("null");
    };
    const study::OperatorCounts& c = operator_->counts();
    ctx_.log().info(
        "trial (Hubot {}): {} in {:.2f} s; master distance left {} right {}; robot distance left "
        "{} right {}; efficiency left {} right {}; clutches {}; corrections {}; missed grasps {}; "
        "modes: {}",
        hubot_ ? "on" : "off", done_s_ >= 0 ? "completed" : "NOT completed", t,
        text(master[0], " m"), text(master[1], " m"), text(robot[0], " m"), text(robot[1], " m"),
        text(eff(0), ""), text(eff(1), ""), c.clutches, c.corrections, c.missed_grasps,
        timeline.empty() ? "none seen" : timeline);
    if (path_file_.is_open()) {
      path_file_.flush();
      if (!path_file_) ctx_.report_failure("cannot write the tool path " + tool_path_);
    }
    if (!report_.empty()) {
      files::AtomicFile out(report_);
      auto& f = out.stream();
      f << "hubot: " << (hubot_ ? "true" : "false") << "\nsubject: " << subject_
        << "\ntrial: " << trial_ << "\ncompleted: " << (done_s_ >= 0 ? "true" : "false")
        << "\ntime_s: " << t << "\nmaster_distance_m: [" << yaml(master[0]) << ", "
        << yaml(master[1]) << "]\nrobot_distance_m: [" << yaml(robot[0]) << ", " << yaml(robot[1])
        << "]\nefficiency: [" << yaml(eff(0)) << ", " << yaml(eff(1))
        << "]\nclutches: " << c.clutches << "\nsubmovements: " << c.submovements
        << "\ncorrections: " << c.corrections << "\nmissed_grasps: " << c.missed_grasps
        << "\ntakeovers: " << takeovers_ << "\narbiter_requests: " << requests_
        << "\nsteps_done: " << operator_->step_index() << "\nmodes:\n";
      for (const auto& [when, mode] : modes_)
        f << "  - {t: " << when << ", mode: " << mode << "}\n";
      std::string why;
      if (!out.commit(&why))
        ctx_.report_failure("cannot write the trial report " + report_ +
                            (why.empty() ? "" : ": " + why));
    }
    if (done_s_ < 0) ctx_.report_failure("the simulated surgeon did not complete the task");
  }

 private:
  double now_s() const { return static_cast<double>(ctx_.now().count()) * 1e-9; }

  void on_robot(const msg::RobotState& s) {
    if (!s.valid()) return;
    const auto tools = tools_of(s);
    for (std::size_t a = 0; a < 2; ++a)  // not finite, or nowhere a tool can be
      if (!rig_.tool_inside(static_cast<int>(a), tools[a].position)) return;
    for (std::size_t a = 0; a < 2; ++a) {
      seen_.tool[a] = tools[a].position;
      seen_.jaw[a] = tools[a].grasp;
      if (started_) robot_[a].add(now_s(), tools[a].position);
    }
    seen_robot_ = true;
  }

  void on_masters(const msg::MasterState& m) {
    if (!m.valid()) return;
    const auto styluses = stylus_tips_of(m);
    // A stylus reading that is not finite, or nowhere a stylus can be, is not measured.
    for (const auto& s : styluses)
      if (!rig_.master.contains(s.x(), s.y(), s.z())) return;
    if (started_)
      for (std::size_t a = 0; a < 2; ++a) master_[a].add(now_s(), styluses[a]);
    seen_masters_ = true;
  }

  void on_mode(const msg::ArbiterState& s) {
    seen_.robot_moves_itself = s.mode() == msg::MODE_AUTOMATED;
    fully_manual_ = s.mode() == msg::MODE_FULLY_MANUAL;
    const char* names[] = {"FULLY_MANUAL", "HAPTIC_GUIDANCE", "AUTOMATED"};
    const std::string name = names[std::min<int>(static_cast<int>(s.mode()), 2)];
    if (modes_.empty() || modes_.back().second != name)
      modes_.emplace_back(started_ ? now_s() - start_s_ : 0.0, name);
  }

  void cycle() {
    const double now = now_s();
    const double dt = 0.001;
    if (!seen_robot_ || !seen_masters_) {
      publish(now);
      return;
    }
    if (!started_) {
      started_ = true;
      start_s_ = now;
    }
    if (done_s_ >= 0) return;
    if (now - start_s_ > timeout_) {
      ctx_.request_shutdown("trial timed out");
      done_s_ = -1;
      return;
    }
    const study::Action& act = operator_->step(dt, seen_);
    if (act.request != study::Action::Request::kNone) {
      msg::ArbiterRequest r;
      set_stamp(r.header(), ctx_.now());
      r.action(act.request == study::Action::Request::kRecordStart  ? msg::ARBITER_RECORD_START
               : act.request == study::Action::Request::kRecordStop ? msg::ARBITER_RECORD_STOP
                                                                    : msg::ARBITER_REPLAY);
      request_out_.publish(r);
      ++requests_;
    }
    if (operator_->step_index() != logged_step_) {
      logged_step_ = operator_->step_index();
      if (!operator_->done())
        ctx_.log().debug("{:.3f} s: step {}, {}", now - start_s_, logged_step_ + 1,
                         operator_->current().name);
    }
    for (std::size_t a = 0; a < 2; ++a) {
      auto& hand = hands_.hands()[a];
      // The handle follows the jaw angle it wants, watching the jaws on the screen.
      hand.grasp(hand.grasp() +
                 std::clamp(kJawGain * (act.jaw[a] - seen_.jaw[a]) * dt, -0.01, 0.01));
      // Physiological tremor on top of the intended hand position (a slow random offset).
      for (int i = 0; i < 3; ++i)
        tremor_offset_[a][i] +=
            -tremor_offset_[a][i] * dt / 0.05 + tremor_ * std::sqrt(2 * dt / 0.05) * normal_(rng_);
      hand.button1(act.clutch[a]);
      to_msg(Eigen::Vector3d(act.hand[a] + tremor_offset_[a]), hand.stylus().position());
    }
    if (path_file_.is_open() && ++path_ticks_ % 50 == 1)
      path_file_ << fmt::format("{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}\n",
                                now - start_s_, seen_.tool[0].x(), seen_.tool[0].y(),
                                seen_.tool[0].z(), seen_.tool[1].x(), seen_.tool[1].y(),
                                seen_.tool[1].z());
    if (operator_->done()) {
      done_s_ = now;
      ctx_.log().info("the simulated surgeon completed the task in {:.2f} s", now - start_s_);
      if (ctx_.param<bool>("stop_when_done"))
        ctx_.request_shutdown("the simulated surgeon completed the task");
    }
    publish(now);
  }

  void publish(double now) {
    const auto stamp = static_cast<std::uint64_t>(ctx_.now().count());
    set_stamp(hands_.header(), stamp);
    hands_out_.publish(hands_);
    // The pedals every 10 ms: engage held; collaborate pressed for the first 50 ms with Hubot
    // on, and again for 50 ms every 0.5 s while Hubot leaves it fully manual (no path yet, a
    // site lost: it collaborates once it can); if told to, takeover pressed for 50 ms at
    // takeover_at and collaborate again after takeover_for of fully manual work, and step back
    // pressed for 50 ms at step_back_at.
    if (++ticks_ % 10 == 1) {
      const double t = now - start_s_;
      auto pressed = [&](double at) { return hubot_ && started_ && t >= at && t < at + 0.05; };
      msg::Pedals p;
      set_stamp(p.header(), stamp);
      p.engage(true);
      const bool taking_over =
          takeover_at_ > 0 && t >= takeover_at_ && t < takeover_at_ + takeover_for_;
      const bool again =
          hubot_ && started_ && fully_manual_ && !taking_over && std::fmod(t, 0.5) < 0.05;
      p.collaborate(pressed(0.0) || again ||
                    (takeover_at_ > 0 && pressed(takeover_at_ + takeover_for_)));
      p.takeover(takeover_at_ > 0 && pressed(takeover_at_));
      if (p.takeover() && !pressing_takeover_) ++takeovers_;
      pressing_takeover_ = p.takeover();
      p.step_back(step_back_at_ > 0 && pressed(step_back_at_));
      pedals_out_.publish(p);
    }
  }

  static constexpr double kJawGain = 6.0;  // [1/s] how quickly the handle corrects the jaws
  Context& ctx_;
  const Rig rig_ = rig_of(ctx_.param<std::string>("rig"));  // where each arm's tool can be
  Publisher<msg::SimulatedHands> hands_out_;
  Publisher<msg::Pedals> pedals_out_;
  Publisher<msg::ArbiterRequest> request_out_;
  bool hubot_;
  double tremor_, timeout_;
  std::string report_, tool_path_;
  double takeover_at_, takeover_for_, step_back_at_;
  int subject_, trial_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::unique_ptr<study::Operator> operator_;
  study::Perception seen_;
  bool fully_manual_ = true;  // as the arbiter last said
  msg::SimulatedHands hands_;
  std::array<study::PathMeter, 2> master_, robot_;
  std::array<Eigen::Vector3d, 2> tremor_offset_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::ofstream path_file_;
  std::uint64_t path_ticks_ = 0;
  std::size_t logged_step_ = static_cast<std::size_t>(-1);
  int takeovers_ = 0, requests_ = 0;
  bool pressing_takeover_ = false;
  bool seen_robot_ = false, seen_masters_ = false, started_ = false;
  double start_s_ = 0, done_s_ = -1;
  std::uint64_t ticks_ = 0;
  std::vector<std::pair<double, std::string>> modes_;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::SimOperator)
