// pedals: the console's foot pedals from a Linux input device (evdev, /dev/input/event*). USB
// foot pedals present themselves as keyboards: each pedal is a key, its code a parameter.
// Debounced, published on every change and repeated at `rate` (the arbiter's pedals_timeout
// hears a device or a process that is gone). A missing or unplugged device is reported, and the
// pedals read as the safe state until it is back: takeover down, engage up (the arbiter fully
// manual, the Raven held); the device is looked for again every second.
//
// The device is an evdev input device (a character device that answers EVIOCGVERSION); with
// `kind: pipe`, a named pipe of the same input_event records (a bridge from another input),
// which counts as present only once a record has come through it: a pipe no one writes into
// is no pedal. Anything else is refused by name and reads as takeover.
#include <fcntl.h>
#include <linux/input.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

#include <hubot/component.hpp>
#include <hubot/msgs.hpp>
#include <hubot/topics.hpp>

namespace hubot::components {

using namespace std::chrono;

class Pedals : public Component {
 public:
  enum Pedal : std::size_t { kTakeover, kCollaborate, kStepBack, kEngage, kCount };

  static ComponentSpec spec() {
    return ComponentSpec("pedals", "The console's foot pedals from a Linux input device (evdev)")
        .output(topics::console_pedals, "default", "takeover, collaborate, step back, engage")
        .rate(topics::console_pedals, [](const ParamMap& p) { return PortRate{std::get<double>(p.at("rate")), {}, 0}; })
        .param_string("device", "", "the input device: /dev/input/event* (better /dev/input/by-id/...-event-kbd)")
        .param_string("kind", "evdev", "evdev: an input device; pipe: a named pipe of input_event records",
                      {"evdev", "pipe"})
        // Key codes of linux/input-event-codes.h; a USB pedal's default keys are often a, b, c.
        .param_int("takeover_key", KEY_A, "", {0, KEY_MAX}, "key code of the takeover pedal (KEY_A = 30)")
        .param_int("collaborate_key", KEY_B, "", {0, KEY_MAX}, "key code of the collaborate pedal (KEY_B = 48)")
        .param_int("step_back_key", KEY_C, "", {0, KEY_MAX}, "key code of the step-back pedal (KEY_C = 46)")
        .param_int("engage_key", KEY_D, "", {0, KEY_MAX}, "key code of the engage pedal (the Raven follows while down; KEY_D = 32)")
        .param_double("debounce", 0.02, "s", {0.0, 1.0}, "a pedal's new state counts once it has held this long")
        .param_double("rate", 20.0, "Hz", {1.0, 1000.0}, "the state repeated at this rate (and sent at once on a change)")
        .run_on_own_thread();
  }

  explicit Pedals(Context& ctx) : ctx_(ctx), out_(ctx.publisher(topics::console_pedals)) {
    if (ctx.simulated_clock()) throw std::invalid_argument("pedals reads a device: it runs on the wall clock");
    device_ = ctx.param<std::string>("device");
    if (device_.empty()) throw std::invalid_argument("parameter 'device' is empty: give the pedals' /dev/input/event* device");
    pipe_ = ctx.param<std::string>("kind") == "pipe";
    keys_ = {static_cast<int>(ctx.param<std::int64_t>("takeover_key")), static_cast<int>(ctx.param<std::int64_t>("collaborate_key")),
             static_cast<int>(ctx.param<std::int64_t>("step_back_key")), static_cast<int>(ctx.param<std::int64_t>("engage_key"))};
    for (std::size_t i = 0; i < kCount; ++i)
      for (std::size_t j = i + 1; j < kCount; ++j)
        if (keys_[i] == keys_[j])
          throw std::invalid_argument("two pedals on key " + std::to_string(keys_[i]) + ": " + kNames[i] + " and " + kNames[j]);
    debounce_ns_ = static_cast<std::int64_t>(ctx.param<double>("debounce") * 1e9);
    // One descriptor watched for the component's life; the device comes and goes inside it.
    epoll_ = epoll_create1(EPOLL_CLOEXEC);
    if (epoll_ < 0) throw std::runtime_error(std::string("epoll: ") + std::strerror(errno));
    ctx.on_readable(epoll_, [this] { read_events(); }, "device");
    ctx.timer(nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))), [this] { publish(); }, "repeat");
    ctx.timer(milliseconds(5), [this] { settle(); }, "debounce");
    ctx.timer(seconds(1), [this] {
      if (fd_ < 0) open_device();
    }, "reconnect");
  }
  ~Pedals() override {
    if (fd_ >= 0) close(fd_);
    if (epoll_ >= 0) close(epoll_);
  }

  /// The device opened once everything runs (opening it publishes its state).
  void on_start() override {
    open_device();
    if (fd_ < 0) publish();  // missing: the safe state at once
  }

 private:
  static constexpr const char* kNames[kCount] = {"takeover", "collaborate", "step_back", "engage"};

  void open_device() {
    const int fd = open(device_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      if (!reported_missing_)
        ctx_.log().error("pedals device '{}' cannot be opened: {} (the arbiter stays fully manual; looking again every second)",
                         device_, std::strerror(errno));
      reported_missing_ = true;
      return;
    }
    if (const std::string why = refuse_device(fd); !why.empty()) {
      if (!reported_missing_)
        ctx_.log().error("pedals device '{}' {} (the arbiter stays fully manual; looking again every second)", device_, why);
      reported_missing_ = true;
      close(fd);
      return;
    }
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.fd = fd;
    if (epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &e) != 0) {
      ctx_.log().error("pedals device '{}': epoll: {}", device_, std::strerror(errno));
      close(fd);
      return;
    }
    fd_ = fd;
    heard_ = !pipe_;  // a pipe: once a record comes through
    if (reported_missing_ || lost_.value() > 0) ctx_.log().info("pedals device '{}' is back", device_);
    reported_missing_ = false;
    // A pedal's state is what the device says from now on: all up until a key event.
    raw_ = {};
    stable_ = {};
    publish();
  }

  /// Why the opened `fd` is not the pedals' device (empty if it is).
  std::string refuse_device(int fd) const {
    struct stat st {};
    if (fstat(fd, &st) != 0) return std::string("cannot be examined: ") + std::strerror(errno);
    const char* is = S_ISREG(st.st_mode) ? "a regular file" : S_ISFIFO(st.st_mode) ? "a named pipe" : S_ISDIR(st.st_mode) ? "a folder"
                   : S_ISCHR(st.st_mode) ? "a character device" : "a socket or block device";
    if (pipe_)
      return S_ISFIFO(st.st_mode) ? "" : std::string("is ") + is + ", not the named pipe 'kind: pipe' reads";
    int version = 0;
    if (!S_ISCHR(st.st_mode) || ioctl(fd, EVIOCGVERSION, &version) != 0)
      return std::string("is ") + is + " that is not an evdev input device: give /dev/input/event* (or kind: pipe for a named pipe of input_event records)";
    return {};
  }

  void device_gone(const char* why) {
    ctx_.log().error("pedals device '{}' lost: {} (takeover until it is back)", device_, why);
    lost_.add();
    epoll_ctl(epoll_, EPOLL_CTL_DEL, fd_, nullptr);
    close(fd_);
    fd_ = -1;
    publish();
  }

  void read_events() {
    if (fd_ < 0) return;
    input_event ev[64];
    for (;;) {
      const ssize_t n = read(fd_, ev, sizeof ev);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      if (n < 0) return device_gone(std::strerror(errno));  // ENODEV: unplugged
      if (n == 0) return device_gone("end of input");
      if (n % static_cast<ssize_t>(sizeof(input_event)) != 0) {
        partial_.add();  // never from a device; a pipe may split a record: it is dropped
        continue;
      }
      const std::int64_t now = ctx_.now().count();
      if (!heard_) {
        heard_ = true;
        publish();
      }
      for (std::size_t i = 0; i < static_cast<std::size_t>(n) / sizeof(input_event); ++i) {
        if (ev[i].type != EV_KEY || ev[i].value == 2) continue;  // autorepeat: no change
        for (std::size_t p = 0; p < kCount; ++p)
          if (ev[i].code == keys_[p] && raw_[p] != (ev[i].value != 0)) {
            raw_[p] = ev[i].value != 0;
            changed_ns_[p] = now;
          }
      }
    }
  }

  /// A pedal's raw state that has held for the debounce time becomes its state.
  void settle() {
    const std::int64_t now = ctx_.now().count();
    bool changed = false;
    for (std::size_t p = 0; p < kCount; ++p)
      if (raw_[p] != stable_[p] && now - changed_ns_[p] >= debounce_ns_) {
        stable_[p] = raw_[p];
        changed = true;
      }
    if (changed) publish();
  }

  void publish() {
    msg::Pedals m;
    set_stamp(m.header(), ctx_.now());
    m.header().seq(++seq_);
    if (fd_ < 0 || !heard_) {  // no device (or a pipe nothing came through): the safe state
      m.takeover(true);
    } else {
      m.takeover(stable_[kTakeover]);
      m.collaborate(stable_[kCollaborate]);
      m.step_back(stable_[kStepBack]);
      m.engage(stable_[kEngage]);
    }
    out_.publish(m);
  }

  Context& ctx_;
  Publisher<msg::Pedals> out_;
  std::string device_;
  std::array<int, kCount> keys_{};
  std::int64_t debounce_ns_ = 0;
  int epoll_ = -1, fd_ = -1;
  bool pipe_ = false, heard_ = false;
  bool reported_missing_ = false;
  std::array<bool, kCount> raw_{}, stable_{};
  std::array<std::int64_t, kCount> changed_ns_{};
  std::uint32_t seq_ = 0;
  Counter lost_ = ctx_.counter("device lost");
  Counter partial_ = ctx_.counter("partial records dropped");
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Pedals)
