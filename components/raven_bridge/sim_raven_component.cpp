// sim_raven: the Raven side of the ITP link over UDP — the SimulatedRaven behind a socket.
// Under the wall clock it listens on command_port at 1 kHz and sends its absolute state to
// state_host:state_port. (The in-process link for the simulated clock comes next.)
#include <spdlog/spdlog.h>

#include <hubot/component.hpp>

#include "hubot/raven/sim.hpp"
#include "hubot/raven/udp.hpp"

namespace hubot::components {

using namespace hubot::raven;

class SimRaven : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("sim_raven", "A simulated Raven II speaking the ITP link over UDP")
        .param_int("command_port", kCommandPort, "", {1, 65535}, "UDP port the masters' packets arrive on")
        .param_string("state_host", "127.0.0.1", "where the absolute state is sent")
        .param_int("state_port", kStatePort, "", {1, 65535}, "UDP port of the state packets")
        .param_double("state_rate", 1000.0, "Hz", {1.0, 1000.0}, "state packets per second")
        .param_double("lag", 0.005, "s", {1e-4, 1.0}, "time constant of the arms following their commands")
        .run_on_own_thread();
  }

  explicit SimRaven(Context& ctx) : ctx_(ctx) {
    if (ctx.simulated_clock())
      throw std::invalid_argument("sim_raven runs over UDP under the wall clock only, for now");
    SimOptions o;
    o.lag_s = ctx.param<double>("lag");
    raven_ = SimulatedRaven(o);
    socket_ = std::make_unique<UdpSocket>(static_cast<std::uint16_t>(ctx.param<std::int64_t>("command_port")));
    state_host_ = ctx.param<std::string>("state_host");
    state_port_ = static_cast<std::uint16_t>(ctx.param<std::int64_t>("state_port"));
    state_every_ = std::max(1, static_cast<int>(std::lround(1000.0 / ctx.param<double>("state_rate"))));
    buffer_.resize(2048);
    ctx.timer(std::chrono::milliseconds(1), [this] { cycle(); }, "control");
  }

  void on_stop() override {
    const auto& c = raven_.counters();
    std::string rejected;
    for (const auto& [why, n] : c.rejected) rejected += ", " + why + " " + std::to_string(n);
    ctx_.log().info("datagrams received {}, applied {}{}", c.received, c.applied, rejected);
  }

 private:
  void cycle() {
    const double now = static_cast<double>(ctx_.now().count()) * 1e-9;
    for (long n; (n = socket_->receive(buffer_)) >= 0;)
      raven_.receive(std::span(buffer_).first(std::min<std::size_t>(static_cast<std::size_t>(n), buffer_.size())), now);
    raven_.step(0.001, now);
    if (++cycles_ % state_every_ == 0) socket_->send_to(state_host_, state_port_, encode(raven_.state_packet()));
  }

  Context& ctx_;
  SimulatedRaven raven_;
  std::unique_ptr<UdpSocket> socket_;
  std::string state_host_;
  std::uint16_t state_port_ = kStatePort;
  int state_every_ = 1;
  std::uint64_t cycles_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::SimRaven)
