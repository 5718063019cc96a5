// sim_raven: the Raven side of the ITP link — the SimulatedRaven behind a datagram socket.
// Under the wall clock the socket is UDP (command_port in, state to state_host:state_port)
// and each command is handled the moment it arrives; under the simulated clock it is an
// in-process link on the same port numbers, so a simulated trial is deterministic.
// Control cycle 1 kHz. The state goes back after every command datagram (a reply, so the
// master sees the effect of its packet at once) and, while no command comes, at state_rate.
#include <spdlog/spdlog.h>

#include <array>
#include <hubot/runtime/component.hpp>

#include "hubot/core/rig_file.hpp"
#include "hubot/raven/sim.hpp"
#include "hubot/raven/udp.hpp"

namespace hubot::components {

using namespace hubot::raven;

class SimRaven : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("sim_raven",
                         "A simulated Raven II speaking the ITP link (UDP, or in-process on the "
                         "simulated clock)")
        .param_int("command_port", kCommandPort, "", {1, 65535},
                   "port the masters' packets arrive on")
        .param_string("state_host", "127.0.0.1", "where the absolute state is sent (UDP)")
        .param_int("state_port", kStatePort, "", {1, 65535}, "port of the state packets")
        .param_double("state_rate", 1000.0, "Hz", {1.0, 1000.0},
                      "state packets per second while no command arrives")
        .param_double("lag", 0.005, "s", {1e-4, 1.0},
                      "time constant of the arms following their commands")
        .param_bool("estop", false, "start with the emergency stop pressed")
        .param_doubles("left_home", {0.05, 0.0, -0.10}, "m", {-1.0, 1.0},
                       "where the gold arm's tool starts [x, y, z], task frame", 3)
        .param_doubles("right_home", {0.05, 0.05, -0.10}, "m", {-1.0, 1.0},
                       "where the green arm's tool starts [x, y, z], task frame", 3)
        .param_doubles("home_orientation", {0, 0, 0, 1}, "", {-1.0, 1.0},
                       "both tools' starting orientation [qx, qy, qz, qw], task frame", 4)
        .rig()
        .run_on_own_thread(ThreadPriority::kRealtime);
  }

  explicit SimRaven(Context& ctx)
      : ctx_(ctx),
        // Resolved here (the in-process link has no addresses): the loop never resolves.
        state_to_{
            ctx.simulated_clock() ? kLoopback : resolve_ipv4(ctx.param<std::string>("state_host")),
            static_cast<std::uint16_t>(ctx.param<std::int64_t>("state_port"))},
        received_(ctx.counter("received")),
        applied_(ctx.counter("applied")),
        states_sent_(ctx.counter("states sent")) {
    for (const Refusal r : kRavenRefusals)
      rejected_[static_cast<std::size_t>(r)] =
          ctx.counter("rejected " + std::string(refusal_name(r)));
    SimOptions o;
    o.lag_s = ctx.param<double>("lag");
    // The robot's own arm frames and reach: each arm speaks in its own base frame.
    o.rig = rig_of(ctx.param<std::string>("rig"));
    const char* homes[2] = {"left_home", "right_home"};
    for (std::size_t a = 0; a < 2; ++a) {
      const auto h = ctx.param<std::vector<double>>(homes[a]);
      if (h.size() != 3)
        throw std::invalid_argument(std::string(homes[a]) + " needs 3 coordinates [x, y, z]");
      o.home[a].position = Eigen::Vector3d(h[0], h[1], h[2]);
      if (!o.rig.tool_inside(static_cast<int>(a), o.home[a].position))
        throw std::invalid_argument(std::string(homes[a]) +
                                    " is outside that arm's workspace (rig '" + o.rig.name + "')");
    }
    const auto q = ctx.param<std::vector<double>>("home_orientation");
    if (q.size() != 4 || Eigen::Vector4d(q[0], q[1], q[2], q[3]).norm() < 0.5)
      throw std::invalid_argument("home_orientation needs a quaternion [qx, qy, qz, qw]");
    for (auto& h : o.home) h.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
    raven_ = SimulatedRaven(o);
    raven_.set_estop(ctx.param<bool>("estop"));
    const auto port = static_cast<std::uint16_t>(ctx.param<std::int64_t>("command_port"));
    socket_ = open_datagram_socket(
        port, ctx.simulated_clock(),
        [t = ctx.trigger([this] { on_commands(); }, "commands")] { t.notify(); },
        [&](int fd) {
          ctx.on_readable(
              fd, [this] { on_commands(); }, "commands");
        });
    state_every_ =
        std::max(1, static_cast<int>(std::lround(1000.0 / ctx.param<double>("state_rate"))));
    buffer_.resize(2048);
    ctx.timer(
        std::chrono::milliseconds(1), [this] { cycle(); }, "control");
  }

  void on_stop() override {
    const auto& c = raven_.counters();
    std::string rejected;
    for (const Refusal r : kRavenRefusals)
      if (c.rejected[r] > 0)
        rejected += ", " + std::string(refusal_name(r)) + " " + std::to_string(c.rejected[r]);
    ctx_.log().info("datagrams received {}, applied {}{}", c.received, c.applied, rejected);
  }

 private:
  double now_s() const { return static_cast<double>(ctx_.now().count()) * 1e-9; }

  void on_commands() noexcept {
    const double now = now_s();
    bool any = false;
    for (long n; (n = socket_->receive(buffer_)) >= 0; any = true)
      raven_.receive(std::span(buffer_).first(
                         std::min<std::size_t>(static_cast<std::size_t>(n), buffer_.size())),
                     now);
    if (!any) return;
    const auto& c = raven_.counters();
    received_.set(c.received);
    applied_.set(c.applied);
    for (const Refusal r : kRavenRefusals)
      rejected_[static_cast<std::size_t>(r)].set(c.rejected[r]);
    send_state();
    replied_ = true;
  }

  void cycle() noexcept {
    raven_.step(0.001, now_s());
    if (!replied_ && ++quiet_cycles_ % state_every_ == 0) send_state();
    replied_ = false;
  }

  void send_state() noexcept {
    socket_->send_to(state_to_, encode(raven_.state_packet()));
    states_sent_.add();
  }

  Context& ctx_;
  SimulatedRaven raven_;
  std::unique_ptr<DatagramSocket> socket_;
  Sender state_to_;
  int state_every_ = 1;
  std::uint64_t quiet_cycles_ = 0;
  bool replied_ = false;
  std::vector<std::uint8_t> buffer_;
  Counter received_, applied_, states_sent_;
  std::array<Counter, kRefusals> rejected_;  // by Refusal
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::SimRaven)
