// pedals: the console's foot pedals from Linux input devices (evdev, /dev/input/event*). USB
// foot pedals present themselves as keyboards: each pedal is a key, its code a parameter; the
// pedals may come from more than one device (a three-pedal unit and the Raven's engage pedal).
// Each device is grabbed (its presses type into no window) and the keys it holds as it opens
// count at once. Debounced, published on every change and repeated at `rate` (the arbiter's
// pedals_timeout hears a device or a process that is gone). A missing or unplugged device is
// reported, and the pedals read as the safe state until it is back: takeover down, engage up
// (the arbiter fully manual, the Raven held); the device is looked for again every second.
//
// A device is an evdev input device (a character device that answers EVIOCGVERSION); with
// `kind: pipe`, a named pipe of the same input_event records (a bridge from another input),
// which counts as present only once a record has come through it: a pipe no one writes into
// is no pedal. Anything else is refused by name and reads as takeover (evdev.hpp, board.hpp).
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>

#include "hubot/pedals/board.hpp"
#include "hubot/pedals/evdev.hpp"

namespace hubot::components {

using namespace std::chrono;
using pedals::PedalBoard;

class Pedals : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("pedals", "The console's foot pedals from Linux input devices (evdev)")
        .output(topics::console_pedals, "default", "takeover, collaborate, step back, engage")
        .rate(topics::console_pedals,
              [](const ParamMap& p) {
                return PortRate{std::get<double>(p.at("rate")), {}, 0};
              })
        .param_strings("devices", {},
                       "the input devices the pedals are on: /dev/input/by-id/...-event-kbd (see "
                       "'hubot pedals test')")
        .param_string("kind", "evdev",
                      "evdev: input devices; pipe: named pipes of input_event records",
                      {"evdev", "pipe"})
        // Key codes of linux/input-event-codes.h; a USB pedal's default keys are often a, b, c.
        .param_int("takeover_key", KEY_A, "", {0, KEY_MAX},
                   "key code of the takeover pedal (KEY_A = 30)")
        .param_int("collaborate_key", KEY_B, "", {0, KEY_MAX},
                   "key code of the collaborate pedal (KEY_B = 48)")
        .param_int("step_back_key", KEY_C, "", {0, KEY_MAX},
                   "key code of the step-back pedal (KEY_C = 46)")
        .param_int("engage_key", KEY_D, "", {0, KEY_MAX},
                   "key code of the engage pedal (the Raven follows while down; KEY_D = 32)")
        .param_double("debounce", 0.02, "s", {0.0, 1.0},
                      "a pedal's new state counts once it has held this long")
        .param_double("rate", 20.0, "Hz", {1.0, 1000.0},
                      "the state repeated at this rate (and sent at once on a change)")
        .run_on_own_thread();
  }

  explicit Pedals(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::console_pedals)),
        paths_(ctx.param<std::vector<std::string>>("devices")),
        pipe_(ctx.param<std::string>("kind") == "pipe"),
        board_(keys(ctx, paths_), paths_.size(),
               static_cast<std::int64_t>(ctx.param<double>("debounce") * 1e9)),
        devices_(paths_.size()) {
    if (ctx.simulated_clock())
      throw std::invalid_argument("pedals reads a device: it runs on the wall clock");
    // One descriptor watched for the component's life; the devices come and go inside it.
    epoll_ = epoll_create1(EPOLL_CLOEXEC);
    if (epoll_ < 0) throw std::runtime_error(std::string("epoll: ") + std::strerror(errno));
    ctx.on_readable(
        epoll_, [this] { read_events(); }, "device");
    ctx.timer(
        nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))),
        [this] { publish(); }, "repeat");
    ctx.timer(
        milliseconds(5),
        [this] {
          if (board_.settle(ctx_.steady_now().count())) publish();
        },
        "debounce");
    ctx.timer(
        seconds(1),
        [this] {
          for (std::size_t d = 0; d < devices_.size(); ++d)
            if (devices_[d].fd < 0) open_device(d);
        },
        "reconnect");
  }
  ~Pedals() override {
    for (const auto& d : devices_)
      if (d.fd >= 0) close(d.fd);
    if (epoll_ >= 0) close(epoll_);
  }

  /// The devices opened once everything runs (opening one publishes the state).
  void on_start() override {
    for (std::size_t d = 0; d < devices_.size(); ++d) open_device(d);
    publish();  // a device missing: the safe state at once
  }

 private:
  struct Device {
    int fd = -1;
    bool heard = false;  // a pipe: once a record came through
    bool reported = false;
  };

  static std::array<int, pedals::kPedalCount> keys(Context& ctx,
                                                   const std::vector<std::string>& paths) {
    if (paths.empty())
      throw std::invalid_argument(
          "parameter 'devices' is empty: give the pedals' /dev/input/by-id/... device(s)");
    for (std::size_t i = 0; i < paths.size(); ++i)
      for (std::size_t j = i + 1; j < paths.size(); ++j)
        if (paths[i] == paths[j])
          throw std::invalid_argument("parameter 'devices': " + paths[i] + " is given twice");
    return {static_cast<int>(ctx.param<std::int64_t>("takeover_key")),
            static_cast<int>(ctx.param<std::int64_t>("collaborate_key")),
            static_cast<int>(ctx.param<std::int64_t>("step_back_key")),
            static_cast<int>(ctx.param<std::int64_t>("engage_key"))};
  }

  void open_device(std::size_t d) {
    Device& dev = devices_[d];
    auto opened = pedals::open_device(paths_[d], pipe_);
    if (opened.fd < 0) {
      if (!dev.reported)
        ctx_.log().error(
            "pedals device '{}' {} (the arbiter stays fully manual; looking again every second)",
            paths_[d], opened.why);
      dev.reported = true;
      return;
    }
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.u64 = d;
    if (epoll_ctl(epoll_, EPOLL_CTL_ADD, opened.fd, &e) != 0) {
      ctx_.log().error("pedals device '{}': epoll: {}", paths_[d], std::strerror(errno));
      close(opened.fd);
      return;
    }
    dev.fd = opened.fd;
    dev.heard = !pipe_;
    if (dev.reported || lost_.value() > 0) ctx_.log().info("pedals device '{}' is back", paths_[d]);
    dev.reported = false;
    if (dev.heard) board_.opened(d, opened.held);
    if (!pipe_)
      ctx_.log().info("pedals device '{}' ({}) grabbed; down as it opened: {}", paths_[d],
                      opened.name, board_.describe());
    publish();
  }

  void device_gone(std::size_t d, const std::string& why) {
    ctx_.log().error("pedals device '{}' lost: {} (takeover until it is back)", paths_[d], why);
    lost_.add();
    epoll_ctl(epoll_, EPOLL_CTL_DEL, devices_[d].fd, nullptr);
    close(devices_[d].fd);
    devices_[d].fd = -1;
    board_.lost(d);
    publish();
  }

  void read_events() {
    epoll_event ready[8];
    const int n = epoll_wait(epoll_, ready, 8, 0);
    for (int i = 0; i < n; ++i) {
      const auto d = static_cast<std::size_t>(ready[i].data.u64);
      if (d >= devices_.size() || devices_[d].fd < 0) continue;
      auto r = pedals::read_records(devices_[d].fd);
      for (int k = 0; k < r.partial; ++k) partial_.add();
      const std::int64_t now = ctx_.steady_now().count();
      if (!r.events.empty() && !devices_[d].heard) {
        devices_[d].heard = true;
        board_.opened(d, {});
        publish();
      }
      for (const auto& ev : r.events)
        if (ev.type == EV_KEY) board_.key(d, ev.code, ev.value, now);
      if (r.gone) device_gone(d, r.why);
    }
  }

  void publish() {
    const auto s = board_.state();
    msg::Pedals m;
    set_stamp(m.header(), ctx_.now());
    m.header().seq(++seq_);
    m.takeover(s.takeover());
    m.collaborate(s.present && s.down[pedals::kCollaborate]);
    m.step_back(s.present && s.down[pedals::kStepBack]);
    m.engage(s.engaged());
    out_.publish(m);
  }

  Context& ctx_;
  Publisher<msg::Pedals> out_;
  std::vector<std::string> paths_;
  bool pipe_;
  PedalBoard board_;
  std::vector<Device> devices_;
  int epoll_ = -1;
  std::uint32_t seq_ = 0;
  Counter lost_ = ctx_.counter("device lost");
  Counter partial_ = ctx_.counter("partial records dropped");
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Pedals)
