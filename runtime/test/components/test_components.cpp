// Components used only by the tests: a talker, a listener that echoes with its receive
// time, a commander (single-writer topic), and one that fails where it is told to.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <hubot/core/realtime.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/runtime/component.hpp>
#include <hubot/runtime/loop_log.hpp>
#include <stdexcept>
#include <thread>

namespace hubot::test_components {

#ifndef HUBOT_TEST_COMPONENT
#error "build with -DHUBOT_TEST_COMPONENT=<n>"
#endif

// The topics of the test components, each declared once.
namespace port {
constexpr Topic<msg::PoseStamped> chatter{"chatter"};
constexpr Topic<msg::PoseStamped> chatter2{"chatter2"};
constexpr Topic<msg::PoseStamped> echo{"echo"};
constexpr Topic<msg::RobotCommand> robot_command{"robot/command"};
constexpr Topic<msg::PoseStamped> nowhere{"nowhere"};  // declared by no spec: using it is an error
}  // namespace port

#if HUBOT_TEST_COMPONENT == 1 || HUBOT_TEST_COMPONENT == 5
// 5: the same talker declared real-time (its outputs ring-backed by default).
class Talker : public Component {
 public:
  static ComponentSpec spec() {
    ComponentSpec s = HUBOT_TEST_COMPONENT == 5
                          ? ComponentSpec("test_rt_talker", "A talker declared real-time")
                          : ComponentSpec("test_talker", "Publishes a numbered pose at a rate");
    if (HUBOT_TEST_COMPONENT == 5) s.run_on_own_thread(ThreadPriority::kRealtime);
    return s.output(port::chatter, "default", "numbered poses")
        .param_double("rate", 100.0, "Hz", {0.1, 100000.0}, "publication rate")
        .param_int("count", 0, "", {0, 1e9}, "stop publishing after this many (0 = never)")
        .param_bool("own_thread_hint", false, "unused; a bool parameter for tests")
        .param_bool("realtime", false, "publish through a ring (its depth: queue)")
        .param_int("queue", 16, "", {1, 100000}, "the ring's depth with realtime: true")
        .param_int("burst", 1, "", {1, 100000}, "samples published per tick")
        .param_int("log_every", 0, "", {0, 1000000},
                   "log every n-th sample from the loop (0: never)")
        .param_bool("log_directly", false, "log through the component's logger, not the loop log")
        .param_bool("tag_thread", false, "header.frame_id: tid=<the publishing thread>");
  }
  explicit Talker(Context& ctx)
      : ctx_(ctx),
        count_(ctx.param<std::int64_t>("count")),
        burst_(ctx.param<std::int64_t>("burst")),
        log_every_(ctx.param<std::int64_t>("log_every")),
        log_directly_(ctx.param<bool>("log_directly")),
        tag_thread_(ctx.param<bool>("tag_thread")),
        loop_log_(log_every_ > 0 ? &ctx.loop_log() : nullptr) {
    out_ = ctx.publisher(port::chatter,
                         ctx.param<bool>("realtime")
                             ? static_cast<std::size_t>(ctx.param<std::int64_t>("queue"))
                             : 0);
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))),
        [this] { tick(); }, "talk");
  }

 private:
  void tick() {
    if (tag_thread_ && thread_[0] == 0)
      std::snprintf(thread_, sizeof thread_, "tid=%ld", static_cast<long>(::gettid()));
    const RealtimeSection section("talker tick");
    for (std::int64_t i = 0; i < burst_; ++i) {
      if (count_ > 0 && seq_ >= count_) return;
      msg::PoseStamped p;
      p.header().seq(static_cast<std::uint32_t>(++seq_));
      set_stamp(p.header(), ctx_.now());
      p.value().position().x(static_cast<double>(seq_) * 0.001);
      if (tag_thread_) p.header().frame_id(thread_);  // short: no allocation
      out_.publish(p);
      if (log_every_ > 0 && seq_ % log_every_ == 0) {
        if (log_directly_)
          ctx_.log().info("sample {} of {} (directly){:>300}", seq_, count_,
                          "");  // longer than spdlog's stack buffer
        else
          loop_log_->info("sample {} of {}", seq_, count_);
      }
    }
  }
  Context& ctx_;
  Publisher<msg::PoseStamped> out_;
  std::int64_t count_, burst_, log_every_;
  bool log_directly_, tag_thread_;
  LoopLog* loop_log_;  // made only for a talker that logs
  std::int64_t seq_ = 0;
  char thread_[16] = {};
};
HUBOT_REGISTER_COMPONENT(Talker)

#elif HUBOT_TEST_COMPONENT == 2
// Echoes each sample on `echo` with header.frame_id = "t=<receive time ns> ...", and checks
// that its callbacks never overlap (two inputs, a timer, possibly its own thread).
class Listener : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("test_listener", "Echoes what it hears, with the receive time")
        .input(port::chatter, "default", "poses to echo")
        .optional_input(port::chatter2, "default", "a second input")
        .output(port::echo, "default", "the same poses")
        .param_double("work", 0.0, "ms", {0.0, 100.0}, "time spent in each callback");
  }
  explicit Listener(Context& ctx)
      : ctx_(ctx), out_(ctx.publisher(port::echo)), work_ms_(ctx.param<double>("work")) {
    ctx.subscribe(port::chatter, [this](const msg::PoseStamped& p) { on(p); });
    ctx.subscribe(port::chatter2, [this](const msg::PoseStamped& p) { on(p); });
    ctx.timer(
        std::chrono::milliseconds(1),
        [this] {
          enter();
          leave();
        },
        "check");
  }

 private:
  void enter() {
    if (busy_.exchange(true)) throw std::logic_error("two callbacks of one component overlapped");
    if (work_ms_ > 0)
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int>(work_ms_ * 1000)));
  }
  void leave() { busy_.store(false); }
  void on(const msg::PoseStamped& p) {
    enter();
    msg::PoseStamped e = p;
    // "t=<receive time> tid=<this thread> from=<the sample's frame>"
    e.header().frame_id("t=" + std::to_string(ctx_.now().count()) +
                        " tid=" + std::to_string(::gettid()) + " from=" + p.header().frame_id());
    out_.publish(e);
    leave();
  }
  Context& ctx_;
  Publisher<msg::PoseStamped> out_;
  double work_ms_;
  std::atomic<bool> busy_{false};
};
HUBOT_REGISTER_COMPONENT(Listener)

#elif HUBOT_TEST_COMPONENT == 3
class Commander : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("test_commander", "Sends robot commands")
        .output(port::robot_command, "command", "absolute targets")
        // A graph-level section, as the components that map masters to the robot share theirs.
        .param_double("gain", 0.3, "", {0.01, 10.0}, "a gain every commander shares")
        .param_doubles("frame", {1, 0, 0, 0, 1, 0, 0, 0, 1}, "", {-1.0, 1.0},
                       "a rotation every commander shares", 9)
        .graph_section("geometry", 2)
        .rig();
  }
  explicit Commander(Context& ctx) : out_(ctx.publisher(port::robot_command)) {
    ctx.timer(
        std::chrono::milliseconds(10), [this] { out_.publish(msg::RobotCommand()); }, "send");
  }

 private:
  Publisher<msg::RobotCommand> out_;
};
HUBOT_REGISTER_COMPONENT(Commander)

#elif HUBOT_TEST_COMPONENT == 4
class Faulty : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("test_faulty", "Fails where it is told to")
        .optional_input(port::chatter, "default", "a callback that may throw")
        .param_string("fail_in", "none", "where to throw",
                      {"none", "constructor", "start", "timer", "callback", "undeclared_port"});
  }
  explicit Faulty(Context& ctx) : where_(ctx.param<std::string>("fail_in")) {
    if (where_ == "constructor") throw std::runtime_error("the constructor was told to fail");
    if (where_ == "undeclared_port") ctx.publisher(port::nowhere);
    ctx.subscribe(port::chatter, [this](const msg::PoseStamped&) {
      if (where_ == "callback") throw std::runtime_error("the callback was told to fail");
    });
    ctx.timer(
        std::chrono::milliseconds(5),
        [this] {
          if (where_ == "timer") throw std::runtime_error("the timer was told to fail");
        },
        "tick");
  }
  void on_start() override {
    if (where_ == "start") throw std::runtime_error("on_start was told to fail");
  }

 private:
  std::string where_;
};
HUBOT_REGISTER_COMPONENT(Faulty)
#endif

}  // namespace hubot::test_components
