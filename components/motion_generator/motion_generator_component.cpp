// motion_generator: publishes a robot state in which both tool tips trace a smooth
// figure-eight (a Lissajous 1:2 curve) around their home points, with a slow grasp cycle.
// Stands in for a robot when exercising a graph; every sample is valid and pedal-down.
#include <chrono>
#include <cmath>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <numbers>

namespace hubot::components {

class MotionGenerator : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("motion_generator",
                         "Both tool tips trace a figure-eight; publishes the robot state")
        .output(topics::robot_measured_cp, "sensor", "state of both arms")
        .sole_writer(topics::robot_measured_cp)
        .param_double("rate", 1000.0, "Hz", {1.0, 10000.0}, "publication rate")
        .rate(topics::robot_measured_cp,
              [](const ParamMap& p) {
                return PortRate{std::get<double>(p.at("rate")), {}, 0};
              })
        .param_double("amplitude", 0.02, "m", {0.0, 0.1}, "half-width of the figure-eight")
        .param_double("cycle", 4.0, "s", {0.1, 600.0}, "time for one figure-eight")
        .param_doubles("left_home", {0.05, 0.02, -0.10}, "m", {-1.0, 1.0},
                       "left tip centre [x, y, z]", 3)
        .param_doubles("right_home", {0.05, -0.02, -0.10}, "m", {-1.0, 1.0},
                       "right tip centre [x, y, z]", 3)
        .param_string("frame", "task", "frame id of the published poses");
  }

  explicit MotionGenerator(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::robot_measured_cp)),
        amplitude_(ctx.param<double>("amplitude")),
        cycle_(ctx.param<double>("cycle")) {
    homes_[0] = ctx.param<std::vector<double>>("left_home");
    homes_[1] = ctx.param<std::vector<double>>("right_home");
    for (const auto& h : homes_)
      if (h.size() != 3) throw std::invalid_argument("home points need 3 coordinates [x, y, z]");
    state_.header().frame_id(ctx.param<std::string>("frame"));
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate")));
    ctx.timer(
        period, [this] { tick(); }, "publish");
  }

 private:
  // The figure-eight starts at its home when the graph starts, whatever the clock's origin.
  void on_start() override { start_ = ctx_.now(); }

  void tick() {
    const double t = std::chrono::duration<double>(ctx_.now() - start_).count();
    const double phase = 2.0 * std::numbers::pi * t / cycle_;
    set_stamp(state_.header(), ctx_.now());
    state_.header().seq(++seq_);
    for (int arm = 0; arm < 2; ++arm) {
      auto& a = state_.arms()[static_cast<std::size_t>(arm)];
      const double mirror = arm == 0 ? 1.0 : -1.0;
      const auto& h = homes_[static_cast<std::size_t>(arm)];
      a.tip().position().x(h[0] + amplitude_ * std::sin(phase));
      a.tip().position().y(h[1] + mirror * amplitude_ * std::sin(2.0 * phase) / 2.0);
      a.tip().position().z(h[2]);
      a.tip().orientation().w(1.0);
      a.grasp(0.4 + 0.3 * std::sin(phase));
    }
    state_.run_level(msg::RUN_LEVEL_PEDAL_DOWN);
    state_.valid(true);
    out_.publish(state_);
  }

  Context& ctx_;
  Publisher<msg::RobotState> out_;
  double amplitude_;
  double cycle_;
  std::vector<double> homes_[2];
  msg::RobotState state_;
  std::uint32_t seq_ = 0;
  std::chrono::nanoseconds start_{0};
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::MotionGenerator)
