// Components for the latency benchmark: a source stamping each sample with the time of
// publication, and a sink writing every sample's latency to a file at stop.
#include <chrono>
#include <fstream>

#include <hubot/component.hpp>
#include <hubot/msgs.hpp>

namespace hubot::bench {

inline std::uint64_t mono_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

#if HUBOT_BENCH_COMPONENT == 1
class Source : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("bench_source", "Publishes stamped poses for latency measurements")
        .output<msg::PoseStamped>("bench/ping", "sensor", "stamped with the monotonic clock")
        .param_double("rate", 1000.0, "Hz", {1.0, 100000.0}, "publication rate");
  }
  explicit Source(Context& ctx) : out_(ctx.publisher<msg::PoseStamped>("bench/ping")) {
    ctx.timer(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))),
              [this] {
                sample_.header().seq(sample_.header().seq() + 1);
                sample_.header().stamp_ns(mono_ns());
                out_.publish(sample_);
              }, "ping");
  }

 private:
  Publisher<msg::PoseStamped> out_;
  msg::PoseStamped sample_;
};
HUBOT_REGISTER_COMPONENT(Source)

#else
class Sink : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("bench_sink", "Records the latency of each sample")
        .input<msg::PoseStamped>("bench/ping", "sensor", "stamped samples")
        .param_string("report_file", "/tmp/hubot_bench_sink.txt", "one latency [ns] per line");
  }
  explicit Sink(Context& ctx) : file_(ctx.param<std::string>("report_file")) {
    latencies_.reserve(1 << 20);
    ctx.subscribe<msg::PoseStamped>("bench/ping", [this](const msg::PoseStamped& s) {
      latencies_.push_back(mono_ns() - s.header().stamp_ns());
    });
  }
  void on_stop() override {
    std::ofstream out(file_);
    for (auto l : latencies_) out << l << "\n";
  }

 private:
  std::string file_;
  std::vector<std::uint64_t> latencies_;
};
HUBOT_REGISTER_COMPONENT(Sink)
#endif

}  // namespace hubot::bench
