// motion_monitor: watches the robot state and measures what a surgeon's study measures
// of the slave side: the path length of each tool tip. Rejects invalid and non-finite
// samples (counted, never used) and tracks the longest gap between samples.
#include <spdlog/spdlog.h>

#include <cmath>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>

namespace hubot::components {

class MotionMonitor : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("motion_monitor", "Measures the path length of both tool tips")
        .input(topics::robot_measured_cp, "sensor", "state of both arms")
        .output(topics::monitor_motion_stats, "sensor", "path lengths and sample counts")
        .param_double("report_rate", 10.0, "Hz", {0.1, 1000.0}, "rate of the statistics topic")
        .rate(topics::monitor_motion_stats,
              [](const ParamMap& p) {
                return PortRate{std::get<double>(p.at("report_rate")), {}, 0};
              })
        .param_double("max_step", 0.05, "m", {1e-6, 1.0},
                      "a tip step longer than this is treated as a glitch and not added");
  }

  explicit MotionMonitor(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::monitor_motion_stats)),
        max_step_(ctx.param<double>("max_step")) {
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) { on_state(s); });
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("report_rate")));
    ctx.timer(
        period, [this] { report(); }, "report");
  }

  void on_stop() override {
    ctx_.log().info(
        "travelled left {:.4f} m, right {:.4f} m; {} samples, {} rejected, max gap {:.4f} s",
        stats_.travelled()[0], stats_.travelled()[1], stats_.samples(), stats_.rejected(),
        stats_.max_gap_s());
  }

 private:
  static bool finite(const msg::ArmState& a) {
    const auto& p = a.tip().position();
    const auto& q = a.tip().orientation();
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) &&
           std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z()) &&
           std::isfinite(q.w()) && std::isfinite(a.grasp());
  }

  void on_state(const msg::RobotState& s) {
    const auto now = ctx_.now();
    if (!s.valid() || !finite(s.arms()[0]) || !finite(s.arms()[1])) {
      stats_.rejected(stats_.rejected() + 1);
      return;
    }
    if (have_last_) {
      stats_.max_gap_s(
          std::max(stats_.max_gap_s(), std::chrono::duration<double>(now - last_time_).count()));
      for (std::size_t arm = 0; arm < 2; ++arm) {
        const auto& a = s.arms()[arm].tip().position();
        const auto& b = last_.arms()[arm].tip().position();
        const double step = std::hypot(a.x() - b.x(), a.y() - b.y(), a.z() - b.z());
        if (step <= max_step_) stats_.travelled()[arm] += step;
      }
    }
    last_ = s;
    last_time_ = now;
    have_last_ = true;
    stats_.samples(stats_.samples() + 1);
  }

  void report() {
    set_stamp(stats_.header(), ctx_.now());
    stats_.header().seq(stats_.header().seq() + 1);
    out_.publish(stats_);
  }

  Context& ctx_;
  Publisher<msg::MotionStats> out_;
  double max_step_;
  msg::MotionStats stats_;
  msg::RobotState last_;
  std::chrono::nanoseconds last_time_{0};
  bool have_last_ = false;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::MotionMonitor)
