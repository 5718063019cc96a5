// haptic_renderer: owns the two haptic masters through a device driver (parameter `device`,
// a plugin: sim_touch here, OpenHaptics on the rig), publishes the master state at its 1 kHz
// servo rate and, in HAPTIC_GUIDANCE with fresh inputs, renders the forbidden-region force of
// each arm toward its path point (HapticGuide) as each arbiter state arrives; zero force
// otherwise, ramped so it never kicks. Its loop does not allocate after start-up: DDS writes
// go through real-time publishers, and the histogram "robot state to force" times the chain
// from the robot state to the force handed to the device.
#include <spdlog/spdlog.h>

#include <cmath>
#include <hubot/core/mailbox.hpp>
#include <hubot/core/realtime.hpp>
#include <hubot/core/rig.hpp>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>

#include "device_loader.hpp"
#include "hubot/execution/guidance.hpp"
#include "hubot/execution/teleop.hpp"
#include "hubot/execution/teleop_parameters.hpp"
#include "hubot/runtime/catalog.hpp"

namespace hubot::components {

using namespace hubot::execution;
using namespace hubot::haptics;

class HapticRenderer : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec(
               "haptic_renderer",
               "The two haptic masters: their state, and forbidden-region guidance forces")
        .input(topics::arbiter_state, "sensor", "mode and path target per arm")
        .input(topics::robot_measured_cp, "sensor", "where the tools are")
        .optional_input(topics::learner_guiding_path, "latched",
                        "path covariances (ellipsoid regions)")
        .optional_input(topics::sim_hands, "sensor",
                        "a simulated surgeon's hands (simulated devices)")
        .optional_input(topics::console_pedals, "default",
                        "the engage pedal: the surgeon is at the console")
        .output(topics::masters_measured_cp, "sensor",
                "both masters: stylus, handle, buttons, clutch")
        .output(topics::masters_servo_cf, "command", "the force rendered on each master")
        .sole_writer(topics::masters_servo_cf)
        // The Touch servo loop's rate, as the devices give it.
        .rate(topics::masters_measured_cp,
              [](const ParamMap&) {
                return PortRate{1000.0, {}, 0};
              })
        .rate(topics::masters_servo_cf,
              [](const ParamMap&) {
                return PortRate{1000.0, {}, 0};
              })
        .param_driver("device", "haptic", "sim_touch",
                      "the masters' driver: sim_touch (simulated), openhaptics (Geomagic Touch)")
        .param_int("clutch_button", 1, "", {1, 2},
                   "the stylus button that clutches (held: the master moves without the robot)")
        .param_string("jaw", "handle",
                      "what opens and closes the jaw: the device's handle, or a stylus button held "
                      "to close it "
                      "(button2 on a Geomagic Touch, which has no handle)",
                      {"handle", "button1", "button2"})
        .param_double("jaw_open", 0.8, "rad", {0.05, 3.0},
                      "a jaw button: the handle opening with the button released")
        .param_double("jaw_speed", 2.0, "rad/s", {0.1, 50.0},
                      "a jaw button: how fast the handle closes and opens")
        .declare(execution::teleoperation_parameters<ComponentSpec>)
        .rig()
        .param_double("radius", 0.005, "m", {1e-4, 0.1}, "S_rd: free motion this close to the path")
        .param_double("k", 60.0, "", {1.0, 1000.0}, "profile coefficient of the wall")
        .param_double("max_force", 2.0, "N", {0.0, 3.3}, "the force is never larger")
        .changeable("max_force")
        .param_double("max_force_rate", 40.0, "N/s", {1.0, 10000.0},
                      "how fast the force may change")
        .param_double(
            "fade_from", 0.02, "m", {0.0, 1.0},
            "a tool this far from its path point: the force fades (the point says little there)")
        .param_double("fade_to", 0.04, "m", {0.0, 1.0}, "... to zero at this distance and beyond")
        .param_bool("ellipsoid", false, "regions shaped by the path covariance instead of spheres")
        .param_double("sigmas", 2.0, "", {0.5, 10.0}, "ellipsoid half-axes in standard deviations")
        .param_double("stale", 0.02, "s", {0.002, 1.0}, "inputs older than this: no force")
        .param_string("presence", "engage",
                      "when the surgeon is there to feel a force: engage (the engage pedal held, "
                      "heard within presence_timeout), "
                      "or none (always: a bench without pedals)",
                      {"engage", "none"})
        .param_double("presence_timeout", 0.25, "s", {0.01, 5.0},
                      "the pedals not heard for this long: the surgeon is not there")
        .run_on_own_thread(ThreadPriority::kRealtime);
  }

  explicit HapticRenderer(Context& ctx)
      : ctx_(ctx),
        state_out_(ctx.publisher(topics::masters_measured_cp)),
        force_out_(ctx.publisher(topics::masters_servo_cf)),
        chain_(ctx.histogram("robot state to force")),
        device_(ctx.param<std::string>("device"),
                ctx.param<std::vector<std::string>>("device_params"),
                Catalog::default_search_path()),
        simulation_(device_->simulation()),
        clutch_button_(ctx.param<std::int64_t>("clutch_button")),
        jaw_button_(jaw_button(ctx)),
        guide_(options(ctx), frames(ctx)),
        stale_(ctx.param<double>("stale")),
        ellipsoid_(ctx.param<bool>("ellipsoid")) {
    ctx.log().info("haptic device {}", device_.path());
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& s) {
      const RealtimeSection section("renderer cycle");
      mode_ = s.mode();
      targets_ok_ = true;
      for (std::size_t a = 0; a < 2; ++a) {
        const auto& t = s.arms()[a].target();
        target_[a] = from_msg(t);
        index_[a] = s.arms()[a].path_index();
        // A guide point where no tool can be guides nothing (zero force), and is counted.
        if (mode_ == msg::MODE_HAPTIC_GUIDANCE &&
            !rig_.tool_inside(static_cast<int>(a), from_msg(t)))
          targets_ok_ = false;
      }
      if (!targets_ok_) refused_targets_.add();
      arbiter_time_ = now_s();
      render(stamp_ns(s.header()));
      // The arbiter state carries the stamp of the robot state it was computed from.
      chain_.add(ctx_.now() - std::chrono::nanoseconds(stamp_ns(s.header())));
    });
    ctx.on_parameter_change([this](const std::string& name, const ParamValue& v) -> std::string {
      if (name != "max_force") return "not changeable";
      guide_.set_max_force(std::get<double>(v));  // within the spec's range: checked already
      return {};
    });
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) {
      const RealtimeSection section("renderer cycle");
      const auto tools = tools_of(s);
      bool inside = true;
      for (std::size_t a = 0; a < 2; ++a) {
        tool_[a] = tools[a].position;
        inside = inside && rig_.tool_inside(static_cast<int>(a), tool_[a]);
      }
      if (!inside) refused_robot_.add();
      robot_valid_ = s.valid() && inside;  // an implausible robot state: no force
      robot_time_ = now_s();
    });
    presence_ = ctx.param<std::string>("presence") == "engage";
    presence_timeout_ = ctx.param<double>("presence_timeout");
    if (presence_)
      ctx.subscribe(topics::console_pedals, [this](const msg::Pedals& p) {
        const RealtimeSection section("renderer cycle");
        engaged_ = p.engage();
        pedals_time_ = now_s();
      });
    // A new path is read and its covariances made off the loop (the slow side), then handed
    // over without a lock: the loop never allocates for it.
    ctx.subscribe_slow(topics::learner_guiding_path, [this](const msg::GuidingPath& g) {
      auto c = std::make_unique<PathCovariances>();
      const auto paths = paths_of(g);
      for (std::size_t a = 0; a < 2; ++a)
        for (const auto& p : paths[a]) c->arms[a].push_back(p.covariance);
      covariance_box_.put(std::move(c));
    });
    // Simulated hands move a simulated device only.
    if (simulation_)
      ctx.subscribe(topics::sim_hands, [this](const msg::SimulatedHands& h) {
        const RealtimeSection section("renderer cycle");
        HandInput in;
        for (std::size_t a = 0; a < 2; ++a) {
          const auto& src = h.hands()[a];
          auto& d = in.hands[a];
          d.position = from_msg(src.stylus().position());
          d.orientation = from_msg(src.stylus().orientation());
          d.grasp = src.grasp();
          d.button1 = src.button1();
          d.button2 = src.button2();
        }
        simulation_->hands(in);
      });
    ctx.timer(
        std::chrono::milliseconds(1), [this] { cycle(); }, "servo");
  }

 private:
  /// The button that works the jaw (1 or 2), or 0 for the device's handle.
  static int jaw_button(Context& ctx) {
    const auto jaw = ctx.param<std::string>("jaw");
    const int b = jaw == "button1" ? 1 : jaw == "button2" ? 2 : 0;
    if (b != 0 && b == ctx.param<std::int64_t>("clutch_button"))
      throw std::invalid_argument(
          "jaw '" + jaw +
          "' is also the clutch_button: one button cannot clutch and close the jaw");
    return b;
  }

  static HapticGuide::Options options(Context& ctx) {
    HapticGuide::Options o;
    o.law.radius_m = ctx.param<double>("radius");
    o.law.k = ctx.param<double>("k");
    o.law.max_force_n = ctx.param<double>("max_force");
    o.law.ellipsoid = ctx.param<bool>("ellipsoid");
    o.law.sigmas = ctx.param<double>("sigmas");
    o.law.fade_from_m = ctx.param<double>("fade_from");
    o.law.fade_to_m = ctx.param<double>("fade_to");
    if (!(o.law.fade_to_m > o.law.fade_from_m))
      throw std::invalid_argument("fade_to (" + std::to_string(o.law.fade_to_m) +
                                  " m) must be beyond fade_from (" +
                                  std::to_string(o.law.fade_from_m) + " m)");
    o.scale = ctx.param<double>("scale");
    o.max_rate_n_per_s = ctx.param<double>("max_force_rate");
    return o;
  }

  static std::array<Eigen::Matrix3d, 2> frames(Context& ctx) {
    std::array<Eigen::Matrix3d, 2> out;
    const char* names[2] = {"left_itp_to_robot", "right_itp_to_robot"};
    for (std::size_t a = 0; a < 2; ++a)
      out[a] = rotation_from_row_major(ctx.param<std::vector<double>>(names[a]), names[a]);
    return out;
  }

  /// Freshness on the steady clock (a step of the system clock never makes a stale input fresh).
  double now_s() const { return static_cast<double>(ctx_.steady_now().count()) * 1e-9; }

  void cycle() noexcept {
    const RealtimeSection section("renderer cycle");
    const double now = now_s();
    const double dt = last_ < 0 ? 0.001 : std::clamp(now - last_, 0.0, 0.01);
    last_ = now;
    if (simulation_) simulation_->step(dt);
    DeviceReading r = device_->read();
    // A stylus reading where no stylus can be (or not finite) is not a reading: that master
    // goes out invalid (the arbiter holds the robot) and no force is rendered.
    for (auto& m : r.masters)
      if (m.valid && !rig_.master.contains(m.position.x(), m.position.y(), m.position.z())) {
        refused_readings_.add();
        m.valid = false;
        m.fault = MasterFault::kOutOfReach;
      }
    reading_valid_ = r.valid();
    // Each master's new fault counted (no log on the loop): the arbiter names it to the surgeon,
    // as its reason for holding the robot, and logs it.
    for (std::size_t a = 0; a < 2; ++a) {
      const MasterFault f = r.masters[a].valid ? MasterFault::kNone : r.masters[a].fault;
      if (f != fault_[a] && f != MasterFault::kNone) master_faults_[a].add();
      fault_[a] = f;
    }

    const auto stamp = static_cast<std::uint64_t>(ctx_.now().count());
    set_stamp(masters_.header(), stamp);
    masters_.header().seq(++seq_);
    masters_.valid(reading_valid_);
    for (std::size_t a = 0; a < 2; ++a) {
      auto& m = masters_.masters()[a];
      const MasterReading& d = r.masters[a];
      to_msg(d.position, d.orientation, m.stylus());
      m.grasp(jaw_button_ == 0 ? d.grasp
                               : jaws_[a].update(jaw_button_ == 1 ? d.button1 : d.button2, dt));
      m.button1(d.button1);
      m.button2(d.button2);
      m.clutch(clutch_button_ == 1 ? d.button1 : d.button2);
      m.valid(d.valid);
      m.fault(d.valid ? msg::MASTER_OK : static_cast<msg::MasterFault>(d.fault));
    }
    state_out_.publish(masters_);

    // The arbiter has gone quiet: the force ramps down at the servo rate.
    if (arbiter_time_ < 0 || now - arbiter_time_ > stale_) render(stamp);
  }

  /// The guidance force from the latest inputs, to the device and the topic, stamped with the
  /// time of the robot state it comes from. Runs on each arbiter state (no servo phase between
  /// the arbiter and the force) and from the servo tick when the arbiter is silent.
  void render(std::uint64_t stamp) noexcept {
    const double now = now_s();
    const double dt = force_time_ < 0 ? 0.001 : std::clamp(now - force_time_, 0.0, 0.01);
    force_time_ = now;
    const bool fresh = arbiter_time_ >= 0 && now - arbiter_time_ <= stale_ && robot_time_ >= 0 &&
                       now - robot_time_ <= stale_ && robot_valid_ && reading_valid_ && targets_ok_;
    // A force only for a surgeon at the console: a released stylus pushed by guidance would
    // otherwise wander, and with it the robot once the pedal is pressed again.
    const bool present =
        !presence_ || (engaged_ && pedals_time_ >= 0 && now - pedals_time_ <= presence_timeout_);
    const bool guide = fresh && present && mode_ == msg::MODE_HAPTIC_GUIDANCE;
    if (auto fresh_path = covariance_box_.take()) {
      if (covariances_) covariance_box_.retire(std::move(covariances_));  // freed off the loop
      covariances_ = std::move(fresh_path);
    }
    std::array<HapticGuide::ArmInput, 2> in;
    for (std::size_t a = 0; a < 2; ++a) {
      in[a].target = target_[a];
      in[a].tool = tool_[a];
      if (ellipsoid_ && covariances_ && index_[a] < covariances_->arms[a].size())
        in[a].covariance = covariances_->arms[a][index_[a]];
    }
    const auto& f = guide_.cycle(guide, in, dt);
    device_->write_forces(f);
    set_stamp(force_.header(), stamp);
    force_.header().seq(++force_seq_);
    for (std::size_t a = 0; a < 2; ++a) {
      to_msg(f[a], force_.force()[a]);
    }
    force_out_.publish(force_);
  }

  Context& ctx_;
  Publisher<msg::MasterState> state_out_;
  Publisher<msg::HapticForce> force_out_;
  Histogram& chain_;
  LoadedDevice device_;
  SimulatedDevice* simulation_;  // null for a real device
  std::int64_t clutch_button_;
  int jaw_button_;
  std::array<MasterFault, 2> fault_{MasterFault::kNone, MasterFault::kNone};
  std::array<Counter, 2> master_faults_{ctx_.counter("left master faults"),
                                        ctx_.counter("right master faults")};
  std::array<ButtonJaw, 2> jaws_{
      ButtonJaw(ctx_.param<double>("jaw_open"), ctx_.param<double>("jaw_speed")),
      ButtonJaw(ctx_.param<double>("jaw_open"), ctx_.param<double>("jaw_speed"))};
  HapticGuide guide_;
  double stale_;
  bool ellipsoid_;
  msg::CollaborationMode mode_ = msg::MODE_FULLY_MANUAL;
  std::array<Eigen::Vector3d, 2> target_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> tool_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<std::size_t, 2> index_{0, 0};
  struct PathCovariances {
    std::array<std::vector<Eigen::Matrix3d>, 2> arms;
  };
  Mailbox<PathCovariances> covariance_box_;       // slow side -> loop
  std::unique_ptr<PathCovariances> covariances_;  // the loop's
  bool robot_valid_ = false, reading_valid_ = false, targets_ok_ = false;
  const Rig rig_ = rig_of(ctx_.param<std::string>("rig"));
  // Inputs refused as implausible (outside the rig's envelope); counting allocates nothing.
  Counter refused_robot_ = ctx_.counter("robot states refused (outside the envelope)");
  Counter refused_targets_ = ctx_.counter("guide points refused (outside the workspace)");
  Counter refused_readings_ = ctx_.counter("device readings refused (outside the reach)");
  double arbiter_time_ = -1, robot_time_ = -1, last_ = -1, force_time_ = -1;
  bool presence_ = true, engaged_ = false;
  double presence_timeout_ = 0.25, pedals_time_ = -1;
  std::uint32_t force_seq_ = 0;
  msg::MasterState masters_;
  msg::HapticForce force_;
  std::uint32_t seq_ = 0;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::HapticRenderer)
