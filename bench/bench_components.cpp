// Components for the latency benchmark: a source stamping each sample with the time of
// publication, and a sink writing every sample's latency to a file at stop.
#include <chrono>
#include <fstream>
#include <hubot/idl/msgs.hpp>
#include <hubot/runtime/component.hpp>

namespace hubot::bench {

inline std::uint64_t mono_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

// The topic, declared once: spec() and the Context use the same descriptor, so its
// name and type cannot disagree.
namespace port {
constexpr Topic<msg::PoseStamped> ping{"bench/ping"};
}  // namespace port

#if HUBOT_BENCH_COMPONENT == 1
class Source : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("bench_source", "Publishes stamped poses for latency measurements")
        .output(port::ping, "sensor", "stamped with the monotonic clock")
        .param_double("rate", 1000.0, "Hz", {1.0, 100000.0}, "publication rate")
        .param_int("count", 0, "", {0, 1e9}, "publish this many, then end the launch (0 = never)")
        .param_double("settle", 0.3, "s", {0.0, 10.0}, "wait after the first subscriber matches");
  }
  explicit Source(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(port::ping)),
        count_(static_cast<std::uint32_t>(ctx.param<std::int64_t>("count"))),
        settle_(std::chrono::nanoseconds(
            static_cast<std::int64_t>(ctx.param<double>("settle") * 1e9))) {
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))),
        [this] { tick(); }, "ping");
  }

 private:
  // Like the raw reference: wait until a subscriber has matched, let discovery settle, then
  // publish exactly `count`.
  void tick() {
    if (matched_at_.count() == 0) {
      if (out_.subscribers() > 0) matched_at_ = ctx_.now();
      return;
    }
    if (ctx_.now() - matched_at_ < settle_) return;
    if (count_ > 0 && sample_.header().seq() >= count_) {
      ctx_.request_shutdown("all samples published");
      return;
    }
    sample_.header().seq(sample_.header().seq() + 1);
    set_stamp(sample_.header(), mono_ns());
    out_.publish(sample_);
  }

  Context& ctx_;
  Publisher<msg::PoseStamped> out_;
  std::uint32_t count_;
  std::chrono::nanoseconds settle_;
  std::chrono::nanoseconds matched_at_{0};
  msg::PoseStamped sample_;
};
HUBOT_REGISTER_COMPONENT(Source)

#else
class Sink : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("bench_sink", "Records the latency of each sample")
        .input(port::ping, "sensor", "stamped samples")
        .param_string("report_file", "/tmp/hubot_bench_sink.txt", "one latency [ns] per line")
        .param_int("expect", 0, "", {0, 1e9}, "end the launch after this many samples (0 = never)");
  }
  explicit Sink(Context& ctx)
      : ctx_(ctx),
        file_(ctx.param<std::string>("report_file")),
        expect_(static_cast<std::size_t>(ctx.param<std::int64_t>("expect"))) {
    latencies_.reserve(1 << 20);
    ctx.subscribe(port::ping, [this](const msg::PoseStamped& s) {
      latencies_.push_back(mono_ns() - stamp_ns(s.header()));
      if (expect_ > 0 && latencies_.size() == expect_) ctx_.request_shutdown("all samples seen");
    });
  }
  void on_stop() override {
    std::ofstream out(file_);
    for (auto l : latencies_) out << l << "\n";
  }

 private:
  Context& ctx_;
  std::string file_;
  std::size_t expect_;
  std::vector<std::uint64_t> latencies_;
};
HUBOT_REGISTER_COMPONENT(Sink)
#endif

}  // namespace hubot::bench
