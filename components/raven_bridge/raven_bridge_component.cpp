// raven_bridge: Hubot's side of the Raven II ITP link. Robot commands in (absolute targets or
// teleoperation increments, robot/servo_cp), one 124-byte u_struct per millisecond out to the
// Raven, its absolute state in on state_port and out as the robot state (robot/measured_cp) at
// the rate it arrives. The link logic is RavenCommander; this is the adapter to topics and
// sockets (UDP under the wall clock, an in-process link under the simulated clock).
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <hubot/core/realtime.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <hubot/runtime/loop_log.hpp>

#include "hubot/core/rig_file.hpp"
#include "hubot/raven/bridge.hpp"
#include "hubot/raven/udp.hpp"

namespace hubot::components {

using namespace hubot::raven;

// A switch over every enumerator (no default): a run level added to one list and not the
// other does not compile.
constexpr msg::RunLevel msg_run_level(RunLevel l) {
  switch (l) {
    case RunLevel::kEStop:
      return msg::RUN_LEVEL_E_STOP;
    case RunLevel::kInit:
      return msg::RUN_LEVEL_INIT;
    case RunLevel::kPedalUp:
      return msg::RUN_LEVEL_PEDAL_UP;
    case RunLevel::kPedalDown:
      return msg::RUN_LEVEL_PEDAL_DOWN;
  }
  return msg::RUN_LEVEL_E_STOP;
}

class RavenBridge : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("raven_bridge",
                         "The Raven II ITP link: robot commands to UDP packets, the Raven's state "
                         "to the robot state")
        .optional_input(topics::robot_servo_cp, "command", "absolute targets or increments per arm")
        .optional_input(topics::console_pedals, "default", "the surgeon's engage pedal")
        .output(topics::robot_measured_cp, "sensor",
                "state of both arms as the Raven reports it, in the task frame")
        .sole_writer(topics::robot_measured_cp)
        .rate(topics::robot_measured_cp,
              [](const ParamMap&) {
                return PortRate{1000.0, {}, 0};
              })  // the Raven's ITP rate
        .param_string("raven_host", "127.0.0.1", "the Raven control computer (UDP)")
        .param_int("raven_port", kCommandPort, "", {1, 65535}, "its command port")
        .param_int("state_port", kStatePort, "", {1, 65535},
                   "port the Raven's state packets arrive on")
        .param_int("state_source_port", 0, "", {-1, 65535},
                   "port the Raven sends its state from (0: any port of raven_host, as a state "
                   "sender beside the Raven's control "
                   "software, which holds raven_port, must; -1: raven_port; else that port)")
        .param_double("max_step", 0.001, "m", {1e-6, 0.015},
                      "most one packet moves a tool tip (at most the rig's tool_speed × 1 ms)")
        .param_double("max_rotation", 5.0, "deg", {0.01, 30.0}, "most one packet turns a tool")
        .param_double("max_grasp_step", 0.05, "rad", {0.002, 0.5},
                      "most one packet opens or closes a jaw")
        .param_double("link_timeout", 0.05, "s", {0.002, 5.0},
                      "no state for longer: the link is lost")
        .param_double("follow_bound", 0.01, "m", {0.001, 0.1},
                      "engaged, a tool this far from where it was sent for...")
        .param_double("not_following", 0.2, "s", {0.01, 5.0},
                      "...this long does not follow: an alarm")
        .param_double("command_timeout", 0.1, "s", {0.002, 5.0}, "no command for longer: hold")
        .param_bool("use_pedal", true, "move only while the engage pedal (console/pedals) is down")
        .rig()
        .run_on_own_thread(ThreadPriority::kRealtime);
  }

  explicit RavenBridge(Context& ctx)
      : ctx_(ctx),
        loop_log_(ctx.loop_log()),
        out_(ctx.publisher(topics::robot_measured_cp)),
        link_(options(ctx)),
        raven_host_(ctx.param<std::string>("raven_host")),
        raven_port_(static_cast<std::uint16_t>(ctx.param<std::int64_t>("raven_port"))),
        sent_(ctx.counter("sent")),
        states_(ctx.counter("states")),
        losses_(ctx.counter("link losses")),
        missed_(ctx.counter("states missed")),
        distrusted_(ctx.counter("link distrusted (two senders, moved while held)")),
        not_following_counter_(ctx.counter("alarms: an arm did not follow")),
        rtt_p50_(ctx.counter("round trip p50 us")),
        rtt_p99_(ctx.counter("round trip p99 us")),
        rtt_max_(ctx.counter("round trip max us")),
        send_failures_counter_(ctx.counter("send failures")) {
    // Every reason the bridge may refuse a datagram for has its counter from the start: the
    // loop only sets them.
    for (const Refusal r : kBridgeRefusals)
      rejected_[static_cast<std::size_t>(r)] =
          ctx.counter("rejected " + std::string(refusal_name(r)));
    link_.set_pedal(!ctx.param<bool>("use_pedal"));
    state_.header().frame_id(std::string(kTaskFrame));

    const auto state_port = static_cast<std::uint16_t>(ctx.param<std::int64_t>("state_port"));
    // State datagrams are taken from the Raven alone: its address and port.
    raven_ = Sender{resolve_ipv4(raven_host_), 0};
    commands_to_ = Sender{raven_.address, raven_port_};  // resolved here: the loop never resolves
    const std::int64_t source_port = ctx.param<std::int64_t>("state_source_port");
    raven_.port = static_cast<std::uint16_t>(source_port < 0 ? raven_port_ : source_port);
    raven_text_ = to_string(raven_);
    socket_ = open_datagram_socket(
        state_port, ctx.simulated_clock(),
        [t = ctx.trigger([this] { on_states(); }, "states")] { t.notify(); },
        [&](int fd) {
          ctx.on_readable(
              fd, [this] { on_states(); }, "states");
        });
    buffer_.resize(2048);
    ctx.subscribe(topics::robot_servo_cp, [this](const msg::RobotCommand& c) { on_command(c); });
    if (ctx.param<bool>("use_pedal"))
      ctx.subscribe(topics::console_pedals, [this](const msg::Pedals& p) {
        const RealtimeSection section("raven bridge cycle");
        link_.set_pedal(p.engage());
      });
    ctx.timer(
        std::chrono::milliseconds(1), [this] { cycle(); }, "link");
  }

  void on_stop() override {
    update_counters();
    ctx_.log().info(
        "packets sent {}, states {}, link losses {}, round trip p50 {:.0f} us p99 {:.0f} us max "
        "{:.0f} us",
        link_.sent(), link_.states(), link_.link_losses(), link_.round_trips().quantile_us(0.5),
        link_.round_trips().quantile_us(0.99), link_.round_trips().max_us());
  }

 private:
  static BridgeOptions options(Context& ctx) {
    BridgeOptions o;
    o.rig = rig_of(ctx.param<std::string>("rig"));
    o.caps.position_m = ctx.param<double>("max_step");
    // A packet a millisecond: a step beyond the rig's tool speed would be obeyed at more than it.
    if (o.caps.position_m > o.rig.packet_step() * (1 + 1e-9))
      throw std::invalid_argument("max_step " + std::to_string(o.caps.position_m * 1e3) +
                                  " mm per packet is " + std::to_string(o.caps.position_m * 1e3) +
                                  " m/s at 1 kHz, beyond the rig's tool_speed of " +
                                  std::to_string(o.rig.tool_speed) + " m/s (rig '" + o.rig.name +
                                  "')");
    o.caps.rotation_rad = ctx.param<double>("max_rotation") * M_PI / 180.0;
    o.caps.grasp_rad = ctx.param<double>("max_grasp_step");
    o.link_timeout_s = ctx.param<double>("link_timeout");
    o.follow_bound_m = ctx.param<double>("follow_bound");
    o.not_following_s = ctx.param<double>("not_following");
    o.command_timeout_s = ctx.param<double>("command_timeout");
    return o;
  }

  /// Link and command timeouts on the steady clock (a step of the system clock never hides a lost
  /// link).
  double now_s() const { return static_cast<double>(ctx_.steady_now().count()) * 1e-9; }

  void on_command(const msg::RobotCommand& c) noexcept {
    const RealtimeSection section("raven bridge cycle");
    const double now = now_s();
    if (c.kind() == msg::COMMAND_ABSOLUTE) {
      std::array<std::optional<ArmPose>, 2> targets;
      for (std::size_t a = 0; a < 2; ++a) {
        const auto& arm = c.arms()[a];
        if (!arm.active()) continue;
        targets[a] = from_msg(arm.target(), arm.grasp());
      }
      link_.command_absolute(targets, now);
    } else {
      std::array<std::optional<ArmStep>, 2> steps;
      for (std::size_t a = 0; a < 2; ++a) {
        const auto& arm = c.arms()[a];
        if (!arm.active()) continue;
        ArmStep s;
        s.dp = from_msg(arm.target().position());
        s.dq = from_msg(arm.target().orientation());
        if (s.dq.coeffs().squaredNorm() == 0)
          s.dq = Eigen::Quaterniond::Identity();  // no rotation given
        s.dgrasp = arm.grasp();
        steps[a] = s;
      }
      link_.command_increment(steps, now);
    }
  }

  void on_states() noexcept {
    const RealtimeSection section("raven bridge cycle");
    const double now = now_s();
    Sender from;
    for (long n; (n = socket_->receive(buffer_, &from)) >= 0;) {
      if (from.address != raven_.address || (raven_.port != 0 && from.port != raven_.port)) {
        link_.refuse_sender();
        if (!stranger_logged_) {
          loop_log_.warn("a state datagram from {}.{}.{}.{}:{} refused: the Raven is {}{}",
                         from.address >> 24, (from.address >> 16) & 255, (from.address >> 8) & 255,
                         from.address & 255, from.port, raven_text_,
                         raven_.port == 0 ? " (any port)" : "");
          stranger_logged_ = true;
        }
        continue;
      }
      const auto datagram = std::span(buffer_).first(
          std::min<std::size_t>(static_cast<std::size_t>(n), buffer_.size()));
      if (link_.receive_state(datagram, now)) publish(true);
    }
  }

  void cycle() noexcept {
    const RealtimeSection section("raven bridge cycle");
    const double now = now_s();
    const bool up = link_.link_up(now);
    if (const Distrust d = link_.distrust(now); d != distrust_) {
      if (d != Distrust::kNone)
        loop_log_.error(
            "link to the Raven distrusted: {}, from {}; link down, holding, fully manual, until it "
            "stops",
            distrust_name(d), raven_text_);
      else
        loop_log_.info("link to the Raven trusted again");
      distrust_ = d;
    }
    if (const int arm = link_.not_following(); arm != not_following_) {
      if (arm >= 0)
        loop_log_.error(
            "alarm: the Raven's {} arm does not follow: reported over {} mm from where the packets "
            "sent it for {} ms",
            arm == 0 ? "gold (left)" : "green (right)", follow_bound_mm_, not_following_ms_);
      else
        loop_log_.info("the Raven's arms follow again");
      not_following_ = arm;
    }
    if (up != was_up_) {
      if (up)
        loop_log_.info("link to the Raven up");
      else if (link_.states() > 0 && distrust_ == Distrust::kNone)
        loop_log_.warn(
            "link to the Raven lost: no state for over {} ms; holding, surgeon disengaged",
            link_timeout_ms_);
      was_up_ = up;
    }
    if (!up) publish(false);
    if (!socket_->send_to(commands_to_, encode(link_.next_packet(now)))) ++send_failures_;
    if (++cycles_ % 1000 == 0) update_counters();
  }

  void publish(bool valid) noexcept {
    const Measured& m = link_.measured();
    set_stamp(state_.header(), ctx_.now());
    state_.header().seq(++seq_);
    for (std::size_t a = 0; a < 2; ++a) {
      auto& arm = state_.arms()[a];
      const ArmPose in_task = link_.measured_in_task(static_cast<int>(a));
      to_msg(in_task, arm.tip());
      arm.grasp(in_task.grasp);
    }
    state_.run_level(msg_run_level(m.level));
    state_.valid(valid);
    out_.publish(state_);
  }

  void update_counters() noexcept {
    sent_.set(link_.sent());
    states_.set(link_.states());
    losses_.set(link_.link_losses());
    missed_.set(link_.states_missed());
    distrusted_.set(link_.distrust_findings());
    not_following_counter_.set(link_.not_following_findings());
    const Histogram& r = link_.round_trips();
    rtt_p50_.set(static_cast<std::uint64_t>(r.quantile_us(0.5)));
    rtt_p99_.set(static_cast<std::uint64_t>(r.quantile_us(0.99)));
    rtt_max_.set(static_cast<std::uint64_t>(std::ceil(r.max_us())));
    for (const Refusal why : kBridgeRefusals)
      rejected_[static_cast<std::size_t>(why)].set(link_.rejected()[why]);
    send_failures_counter_.set(send_failures_);
  }

  Context& ctx_;
  LoopLog& loop_log_;
  Publisher<msg::RobotState> out_;
  RavenCommander link_;
  std::unique_ptr<DatagramSocket> socket_;
  std::string raven_host_;
  std::uint16_t raven_port_;
  Sender raven_;            // where states must come from (port 0: any)
  Sender commands_to_;      // where the command packets go
  std::string raven_text_;  // the Raven's address as the log says it (made once)
  // What the loop's log lines say, read once.
  const double follow_bound_mm_ = ctx_.param<double>("follow_bound") * 1e3;
  const double not_following_ms_ = ctx_.param<double>("not_following") * 1e3;
  const double link_timeout_ms_ = ctx_.param<double>("link_timeout") * 1e3;
  bool stranger_logged_ = false;
  std::vector<std::uint8_t> buffer_;
  msg::RobotState state_;
  std::uint32_t seq_ = 0;
  bool was_up_ = false;
  Distrust distrust_ = Distrust::kNone;
  int not_following_ = -1;
  std::uint64_t cycles_ = 0, send_failures_ = 0;
  Counter sent_, states_, losses_, missed_, distrusted_, not_following_counter_, rtt_p50_, rtt_p99_,
      rtt_max_, send_failures_counter_;
  std::array<Counter, kRefusals> rejected_;  // by Refusal
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::RavenBridge)
