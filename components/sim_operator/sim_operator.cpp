// sim_operator: a simulated surgeon for the simulated rig. It intends a peg transfer (a
// generated, seeded motion with human-like variability: its own speeds and via points), watches
// the tools (robot/measured_cp, as through the endoscope) and moves its hands on the two
// masters (sim/hands, read by the sim_touch driver) so that the tools follow its intent a
// moment ahead of where they are. It feels the rendered force through the springy hold of the
// simulated Touch (it yields), clutches when a master runs out of workspace, keeps the engage
// pedal down, presses collaborate at the start when Hubot is on, and rests its hands while the
// robot moves on its own; told to (takeover_at), it takes over mid-trial, works fully manually
// for a while and hands back to Hubot. When the tools reach the end of the task it reports the trial —
// completion time, master and robot path lengths, efficiency, the mode timeline — and ends
// the launch.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <spdlog/spdlog.h>

#include <hubot/component.hpp>
#include <hubot/envelope.hpp>
#include <hubot/msg_eigen.hpp>
#include <hubot/msgs.hpp>
#include <hubot/topics.hpp>

#include "hubot/execution/guidance.hpp"
#include "hubot/execution/teleop.hpp"
#include "hubot/learning/generator.hpp"

namespace hubot::components {

using namespace hubot::execution;

class SimOperator : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("sim_operator", "A simulated surgeon doing a peg transfer on the masters")
        .input(topics::robot_measured_cp, "sensor", "the tools, as seen on the screen")
        .input(topics::masters_measured_cp, "sensor", "the masters in its hands")
        .optional_input(topics::arbiter_state, "sensor", "the collaboration mode")
        .output(topics::sim_hands, "sensor", "where its hands hold the styluses")
        .output(topics::console_pedals, "default", "engage, collaborate")
        .param_bool("hubot", true, "press collaborate at the start (Hubot on); off: fully manual throughout")
        .param_int("seed", 100, "", {0, 1000000}, "its way of doing the task this trial")
        .param_doubles("site2", {0.05, 0.06, -0.12}, "m", {-1.0, 1.0}, "where it picks the object (site landmark 2), robot frame", 3)
        .param_doubles("site3", {0.05, -0.04, -0.12}, "m", {-1.0, 1.0}, "where it places it (site landmark 3), robot frame", 3)
        .teleoperation_geometry()
        .param_double("gain", 6.0, "1/s", {0.1, 100.0}, "how quickly it corrects the tool toward its aim")
        .param_double("lookahead", 0.3, "s", {0.0, 5.0}, "how far ahead on its intended motion it aims")
        .param_double("hand_speed", 0.25, "m/s", {0.01, 2.0}, "fastest hand motion")
        .param_double("tremor", 0.0001, "m", {0.0, 0.01}, "hand tremor (standard deviation of a 50 ms random offset)")
        .param_double("catch_up", 0.01, "m", {0.001, 0.1}, "it waits while a tool is this far behind its intended motion")
        .param_doubles("workspace", {0.08, 0.06, 0.035}, "m", {0.01, 1.0}, "master workspace half-extents: it clutches near the edge", 3)
        .param_double("finish_tolerance", 0.004, "m", {0.0005, 0.05}, "the task is done with both tools this close to their end")
        .param_double("timeout", 180.0, "s", {1.0, 3600.0}, "the trial fails if not done by then")
        .param_string("report", "", "also write the trial's measures to this YAML file")
        .param_bool("stop_when_done", true, "end the launch when the task is done (false: rest, the graph runs on)")
        .param_double("takeover_at", 0.0, "s", {0.0, 3600.0}, "with Hubot on: press takeover this long into the trial (0: never)")
        .param_double("takeover_for", 3.0, "s", {0.1, 3600.0}, "then work fully manually this long and press collaborate")
        .param_double("step_back_at", 0.0, "s", {0.0, 3600.0}, "with Hubot on: press step back this long into the trial (0: never)");
  }

  explicit SimOperator(Context& ctx)
      : ctx_(ctx),
        hands_out_(ctx.publisher(topics::sim_hands)),
        pedals_out_(ctx.publisher(topics::console_pedals)),
        hubot_(ctx.param<bool>("hubot")),
        scale_(ctx.param<double>("scale")),
        gain_(ctx.param<double>("gain")),
        lookahead_(ctx.param<double>("lookahead")),
        hand_speed_(ctx.param<double>("hand_speed")),
        tremor_(ctx.param<double>("tremor")),
        catch_up_(ctx.param<double>("catch_up")),
        finish_(ctx.param<double>("finish_tolerance")),
        timeout_(ctx.param<double>("timeout")),
        report_(ctx.param<std::string>("report")),
        takeover_at_(ctx.param<double>("takeover_at")),
        takeover_for_(ctx.param<double>("takeover_for")),
        step_back_at_(ctx.param<double>("step_back_at")),
        rng_(static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed"))) {
    const char* names[2] = {"left_itp_to_robot", "right_itp_to_robot"};
    for (std::size_t a = 0; a < 2; ++a)
      frames_[a].itp_to_robot = rotation_from_row_major(ctx.param<std::vector<double>>(names[a]), names[a]);
    const auto w = ctx.param<std::vector<double>>("workspace");
    if (w.size() != 3) throw std::invalid_argument("workspace needs 3 half-extents [x, y, z]");
    half_ = Eigen::Vector3d(w[0], w[1], w[2]);
    // The intended motion: a generated peg transfer, its own speeds and via points, no noise.
    learning::PegTransferOptions o;
    o.seed = static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed"));
    o.landmark_spread = 0;
    const auto s2 = ctx.param<std::vector<double>>("site2"), s3 = ctx.param<std::vector<double>>("site3");
    o.site2 = Eigen::Vector3d(s2[0], s2[1], s2[2]);
    o.site3 = Eigen::Vector3d(s3[0], s3[1], s3[2]);
    const learning::Demonstration d = learning::generate_peg_transfer(o).noiseless;
    for (std::size_t a = 0; a < 2; ++a)
      for (Eigen::Index i = 0; i < d.size(); ++i) {
        PathPoint p;
        p.t = d.t(i);
        p.position = d.tool(i, static_cast<int>(a));
        p.grasp = learning::arm_pose(d.robot.row(i), static_cast<int>(a)).grasp;
        intent_[a].push_back(p);
      }
    end_t_ = intent_[0].back().t;
    for (auto& h : hands_.hands()) h.stylus().orientation().w(1);
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) { on_robot(s); });
    ctx.subscribe(topics::masters_measured_cp, [this](const msg::MasterState& m) { on_masters(m); });
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& s) { on_mode(s); });
    ctx.timer(std::chrono::milliseconds(1), [this] { cycle(); }, "hands");
  }

  void on_stop() override {
    const double t = (done_s_ >= 0 ? done_s_ : now_s()) - start_s_;
    std::string timeline;
    for (const auto& [when, mode] : modes_) timeline += (timeline.empty() ? "" : ", ") + fmt::format("{:.2f} s {}", when, mode);
    // The efficiency of an arm whose master did not move cannot be computed: it says so.
    auto eff = [&](std::size_t a) { return master_[a] > 0 ? robot_[a] / master_[a] : std::nan(""); };
    // A measure that cannot be computed is "not measured" (log) or null (report), never nan or inf.
    auto text = [](double v, const char* unit) { return std::isfinite(v) ? fmt::format("{:.3f}{}", v, unit) : std::string("not measured"); };
    auto yaml = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("null"); };
    ctx_.log().info("trial (Hubot {}): {} in {:.2f} s; master distance left {} right {}; robot distance left "
                    "{} right {}; efficiency left {} right {}; clutches {}; modes: {}",
                    hubot_ ? "on" : "off", done_s_ >= 0 ? "completed" : "NOT completed", t, text(master_[0], " m"),
                    text(master_[1], " m"), text(robot_[0], " m"), text(robot_[1], " m"), text(eff(0), ""), text(eff(1), ""),
                    clutches_, timeline.empty() ? "none seen" : timeline);
    if (!report_.empty()) {
      std::ofstream f(report_);
      f << "hubot: " << (hubot_ ? "true" : "false") << "\ncompleted: " << (done_s_ >= 0 ? "true" : "false")
        << "\ntime_s: " << t << "\nmaster_distance_m: [" << yaml(master_[0]) << ", " << yaml(master_[1])
        << "]\nrobot_distance_m: [" << yaml(robot_[0]) << ", " << yaml(robot_[1]) << "]\nefficiency: [" << yaml(eff(0))
        << ", " << yaml(eff(1)) << "]\nclutches: " << clutches_ << "\nmodes:\n";
      for (const auto& [when, mode] : modes_) f << "  - {t: " << when << ", mode: " << mode << "}\n";
      if (!f) ctx_.report_failure("cannot write the trial report " + report_);
    }
    if (done_s_ < 0) ctx_.report_failure("the simulated surgeon did not complete the task");
  }

 private:
  double now_s() const { return static_cast<double>(ctx_.now().count()) * 1e-9; }

  void on_robot(const msg::RobotState& s) {
    if (!s.valid()) return;
    for (std::size_t a = 0; a < 2; ++a) {
      const Eigen::Vector3d tool = from_msg(s.arms()[a].tip().position());
      if (!raven_ii_envelope().tool_inside(tool.x(), tool.y(), tool.z())) return;  // not finite, or nowhere a tool can be
      if (seen_robot_ && started_) robot_[a] += (tool - tool_[a]).norm();
      tool_[a] = tool;
      jaw_[a] = s.arms()[a].grasp();
    }
    seen_robot_ = true;
  }

  void on_masters(const msg::MasterState& m) {
    if (!m.valid()) return;
    std::array<Eigen::Vector3d, 2> styluses;
    for (std::size_t a = 0; a < 2; ++a) {
      styluses[a] = from_msg(m.masters()[a].stylus().position());
      // A stylus reading that is not finite, or nowhere a stylus can be, is not measured.
      if (!raven_ii_envelope().master.contains(styluses[a].x(), styluses[a].y(), styluses[a].z())) return;
    }
    for (std::size_t a = 0; a < 2; ++a) {
      if (seen_masters_ && started_) master_[a] += (styluses[a] - stylus_[a]).norm();
      stylus_[a] = styluses[a];
    }
    seen_masters_ = true;
  }

  void on_mode(const msg::ArbiterState& s) {
    automated_ = s.mode() == msg::MODE_AUTOMATED;
    fully_manual_ = s.mode() == msg::MODE_FULLY_MANUAL;
    const char* names[] = {"FULLY_MANUAL", "HAPTIC_GUIDANCE", "AUTOMATED"};
    const std::string name = names[std::min<int>(static_cast<int>(s.mode()), 2)];
    if (modes_.empty() || modes_.back().second != name) modes_.emplace_back(started_ ? now_s() - start_s_ : 0.0, name);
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
    // The task clock: it runs while both tools keep up with the intended motion (a surgeon
    // waits for a lagging tool); while the robot moves on its own it jumps to where the
    // tools have got to.
    if (automated_) {
      const std::size_t k = track_both(intent_, index_at(task_t_), tool_, jaw_, SearchOptions{50, 2.0});
      task_t_ = std::max(task_t_, intent_[0][k].t);
    } else {
      // A tool keeps up when it is no farther from its aim than the intended motion itself
      // (plus catch_up): it may be ahead of the task clock, never too far behind it.
      bool keeping_up = true;
      for (std::size_t a = 0; a < 2; ++a) {
        const Eigen::Vector3d aim = intended(a, task_t_ + lookahead_).position;
        keeping_up = keeping_up && (aim - tool_[a]).norm() < catch_up_ + (aim - intended(a, task_t_).position).norm();
      }
      if (keeping_up) task_t_ = std::min(task_t_ + dt, end_t_);
    }
    bool finished = task_t_ >= end_t_;
    for (std::size_t a = 0; a < 2; ++a) {
      const PathPoint aim = intended(a, task_t_ + lookahead_);
      finished = finished && (tool_[a] - intent_[a].back().position).norm() < finish_;
      auto& hand = hands_.hands()[a];
      Eigen::Vector3d h = hand_[a];
      if (clutching_[a]) {
        // Clutched: bring the hand back toward the middle of the workspace, then let go.
        const Eigen::Vector3d back = -h;
        h += back.norm() > hand_speed_ * dt ? back * (hand_speed_ * dt / back.norm()) : back;
        if (h.cwiseAbs().cwiseQuotient(half_).maxCoeff() < 0.2) clutching_[a] = false;
      } else if (!automated_) {
        // The tool's error seen on the screen, as a hand motion on the master.
        Eigen::Vector3d v = gain_ * frames_[a].robot_to_touch(aim.position - tool_[a]) / scale_;
        if (v.norm() > hand_speed_) v *= hand_speed_ / v.norm();
        h += v * dt;
        hand.grasp(hand.grasp() + std::clamp(gain_ * (aim.grasp - jaw_[a]) * dt, -0.01, 0.01));
        if (h.cwiseAbs().cwiseQuotient(half_).maxCoeff() > 0.8) {
          clutching_[a] = true;
          ++clutches_;
        }
      }
      hand_[a] = h;
      // Physiological tremor on top of the intended hand position (a slow random offset).
      for (int i = 0; i < 3; ++i) tremor_offset_[a][i] += -tremor_offset_[a][i] * dt / 0.05 + tremor_ * std::sqrt(2 * dt / 0.05) * normal_(rng_);
      const Eigen::Vector3d held = h + tremor_offset_[a];
      hand.button1(clutching_[a]);
      to_msg(held, hand.stylus().position());
    }
    if (finished) {
      done_s_ = now;
      ctx_.log().info("the simulated surgeon completed the task in {:.2f} s", now - start_s_);
      if (ctx_.param<bool>("stop_when_done")) ctx_.request_shutdown("the simulated surgeon completed the task");
    }
    publish(now);
  }

  /// Index of the intended motion at task time t (50 Hz samples from 0).
  std::size_t index_at(double t) const {
    const auto& p = intent_[0];
    const auto after = std::upper_bound(p.begin(), p.end(), t, [](double v, const PathPoint& q) { return v < q.t; });
    return after == p.begin() ? 0 : static_cast<std::size_t>(after - p.begin()) - 1;
  }
  /// The intended tool point of `arm` at task time t, interpolated.
  PathPoint intended(std::size_t arm, double t) const {
    const ArmPath& p = intent_[arm];
    const std::size_t i = index_at(t);
    if (i + 1 >= p.size()) return p.back();
    PathPoint out = p[i];
    const double f = std::clamp((t - p[i].t) / (p[i + 1].t - p[i].t), 0.0, 1.0);
    out.position += f * (p[i + 1].position - p[i].position);
    out.grasp += f * (p[i + 1].grasp - p[i].grasp);
    return out;
  }

  void publish(double now) {
    const auto stamp = static_cast<std::uint64_t>(ctx_.now().count());
    hands_.header().stamp_ns(stamp);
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
      p.header().stamp_ns(stamp);
      p.engage(true);
      const bool taking_over = takeover_at_ > 0 && t >= takeover_at_ && t < takeover_at_ + takeover_for_;
      const bool again = hubot_ && started_ && fully_manual_ && !taking_over && std::fmod(t, 0.5) < 0.05;
      p.collaborate(pressed(0.0) || again || (takeover_at_ > 0 && pressed(takeover_at_ + takeover_for_)));
      p.takeover(takeover_at_ > 0 && pressed(takeover_at_));
      p.step_back(step_back_at_ > 0 && pressed(step_back_at_));
      pedals_out_.publish(p);
    }
  }

  Context& ctx_;
  Publisher<msg::SimulatedHands> hands_out_;
  Publisher<msg::Pedals> pedals_out_;
  bool hubot_;
  double scale_, gain_, lookahead_, hand_speed_, tremor_, catch_up_, finish_, timeout_;
  std::string report_;
  double takeover_at_, takeover_for_, step_back_at_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool fully_manual_ = true;  // as the arbiter last said
  std::array<ArmFrames, 2> frames_;
  Eigen::Vector3d half_;
  std::array<ArmPath, 2> intent_;
  msg::SimulatedHands hands_;
  std::array<Eigen::Vector3d, 2> tool_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> stylus_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, 2> jaw_{0, 0};
  std::array<double, 2> master_{0, 0}, robot_{0, 0};
  std::array<bool, 2> clutching_{false, false};
  std::array<Eigen::Vector3d, 2> hand_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> tremor_offset_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double task_t_ = 0, end_t_ = 0;
  int clutches_ = 0;
  bool automated_ = false, seen_robot_ = false, seen_masters_ = false, started_ = false;
  double start_s_ = 0, done_s_ = -1;
  std::uint64_t ticks_ = 0;
  std::vector<std::pair<double, std::string>> modes_;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::SimOperator)
