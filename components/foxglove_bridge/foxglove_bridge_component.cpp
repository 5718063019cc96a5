// foxglove_bridge: the graph's topics, live, to Foxglove and Lichtblick over the Foxglove
// WebSocket protocol (libhubot_live). Every topic with its self-contained OMG IDL schema and
// its CDR payload as it travelled; the graph's time; localhost unless told otherwise. A thin
// adapter: the protocol and the transport are the library's.
#include <spdlog/spdlog.h>

#include <hubot/idl/types.hpp>
#include <hubot/runtime/component.hpp>
#include <map>
#include <set>

#include "hubot/live/server.hpp"

namespace hubot::components {

class FoxgloveBridge : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("foxglove_bridge",
                         "Serves the graph's topics live over the Foxglove WebSocket protocol")
        .param_string("address", "127.0.0.1",
                      "the address to listen on (0.0.0.0: every interface, the network)")
        .param_int("port", 8765, "", {0, 65535}, "TCP port (0: any free one, logged)")
        .param_double("max_buffered_mb", 4.0, "MB", {0.001, 1024.0},
                      "a client with more than this waiting to be sent loses samples (counted) "
                      "rather than slow the graph")
        .param_int("max_clients", 16, "", {1, 256},
                   "more clients than this are turned away (HTTP 503)")
        .param_double("handshake_timeout", 5.0, "s", {0.1, 60.0},
                      "a connection not a client by then is closed")
        .param_double("time_rate", 20.0, "Hz", {0.1, 1000.0}, "how often the graph's time is sent")
        .param_double("discovery_period", 0.5, "s", {0.01, 60.0},
                      "how often to look for new topics (wall clock)")
        .run_on_own_thread();
  }

  explicit FoxgloveBridge(Context& ctx) : ctx_(ctx) {
    live::ServerOptions o;
    o.address = ctx.param<std::string>("address");
    o.port = static_cast<std::uint16_t>(ctx.param<std::int64_t>("port"));
    o.max_buffered_bytes = static_cast<std::uint64_t>(ctx.param<double>("max_buffered_mb") * 1e6);
    o.max_clients = static_cast<std::size_t>(ctx.param<std::int64_t>("max_clients"));
    o.handshake_timeout_ms = static_cast<int>(ctx.param<double>("handshake_timeout") * 1e3);
    o.name = "hubot " + ctx.name();
    o.metadata = {{"graph_file", ctx.graph_file()}};
    // The graph's parameters, read-only, typed as the graph resolved them.
    std::vector<live::Parameter> parameters;
    for (const auto& [name, value] : ctx.graph_parameters())
      parameters.push_back(
          {name, std::visit([](const auto& v) { return live::ParameterValue(v); }, value)});
    server_ =
        std::make_unique<live::Server>(o, std::vector<live::Channel>{}, std::move(parameters));
    ctx.log().info("Foxglove WebSocket server on ws://{}:{}", o.address, server_->port());
    advertise_new_topics();
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("time_rate"))),
        [this] { server_->publish_time(static_cast<std::uint64_t>(ctx_.now().count())); }, "time");
    if (!ctx.simulated_clock())
      ctx.timer(
          std::chrono::nanoseconds(
              static_cast<std::int64_t>(ctx.param<double>("discovery_period") * 1e9)),
          [this] { advertise_new_topics(); }, "discovery");
  }

  void on_stop() override {
    const auto n = server_->counts();
    ctx_.log().info(
        "served {} clients: {} samples sent, {} dropped for clients reading too slowly; {} turned "
        "away (max_clients {})",
        n.served, n.sent, n.dropped, n.refused, ctx_.param<std::int64_t>("max_clients"));
    ctx_.counter("samples dropped (slow clients)").add(n.dropped);
    ctx_.counter("clients turned away (max_clients)").add(n.refused);
  }

 private:
  void advertise_new_topics() {
    for (const auto& info : ctx_.topics()) {
      if (channels_.count(info.topic)) continue;
      const TypeInfo* type = find_type(info.type);
      if (!type) {
        if (unknown_.insert(info.topic).second)
          ctx_.log().warn("'{}' has type {}, not in the IDL registry: not served", info.topic,
                          info.type);
        continue;
      }
      const std::uint32_t id = static_cast<std::uint32_t>(channels_.size() + 1);
      TopicInfo mine = info;
      mine.qos.deadline = std::chrono::nanoseconds(0);
      mine.qos.single_writer = false;
      try {
        subscriptions_.push_back(ctx_.subscribe_raw(
            mine, [this, id](std::span<const std::uint8_t> p, const SampleInfo& i) {
              server_->publish(id, static_cast<std::uint64_t>(i.receive_time.count()), p.data(),
                               p.size());
            }));
      } catch (const std::runtime_error& e) {
        ctx_.log().warn("not serving '{}': {}", info.topic, e.what());
        unknown_.insert(info.topic);
        continue;
      }
      channels_[info.topic] = id;
      server_->add_channel({id, info.topic, "cdr", info.type, type->idl, "omgidl"});
    }
  }

  Context& ctx_;
  std::unique_ptr<live::Server> server_;
  std::map<std::string, std::uint32_t> channels_;
  std::set<std::string> unknown_;
  std::vector<std::shared_ptr<const RawSubscription>> subscriptions_;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::FoxgloveBridge)
