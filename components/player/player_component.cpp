// player: replays an MCAP recording into a graph, at the recorded pace times `rate`, from a
// start offset, optionally looping, with a topic filter and remapping. Under the simulated
// clock a replay is deterministic, so a component re-run on a recording gives the same outputs
// every time. Reads one chunk at a time (a recording of any size).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdint>
#include <hubot/runtime/component.hpp>
#include <map>
#include <optional>
#include <set>

#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/recorded_types.hpp"
#include "hubot/idl/types.hpp"

namespace hubot::components {

class Player : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("player", "Replays an MCAP recording into the graph")
        .param_string("input", "", "the MCAP file to replay")
        .param_double("rate", 1.0, "", {0.001, 1000.0}, "playback speed: 2 replays twice as fast")
        .param_double("start_offset", 0.0, "s", {0.0, 1e9},
                      "skip this much of the recording's start")
        .param_bool("loop", false, "start again at the end")
        .param_strings("topics", {}, "replay only these topics (empty: all)")
        .param_strings("remap", {}, "publish a topic under another name: 'recorded:=new'")
        .param_double("tick", 0.001, "s", {1e-5, 1.0}, "how often due messages are published")
        .param_double("max_gap", bag::kMaxLogTimeJumpS, "s", {0.001, 1e7},
                      "refuse a recording whose log time jumps (forward or back) by more than this "
                      "between messages")
        .param_bool("stop_at_end", true, "end the launch when the replay is over")
        // For the permissions of a secured graph: the topics it publishes, when listed.
        .writes_chosen_topics([](const ParamMap& p) -> std::optional<std::vector<std::string>> {
          const auto& topics = std::get<std::vector<std::string>>(p.at("topics"));
          if (topics.empty()) return std::nullopt;  // the whole recording: known only at run time
          std::vector<std::string> out;
          for (const auto& t : topics) {
            std::string name = t;
            for (const auto& r : std::get<std::vector<std::string>>(p.at("remap")))
              if (const auto at = r.find(":="); at != std::string::npos && r.substr(0, at) == t)
                name = r.substr(at + 2);
            out.push_back(name);
          }
          return out;
        });
  }

  explicit Player(Context& ctx) : ctx_(ctx) {
    input_ = ctx.param<std::string>("input");
    if (input_.empty())
      throw std::invalid_argument("parameter 'input' is empty: give the MCAP file to replay");
    rate_ = ctx.param<double>("rate");
    offset_ns_ = static_cast<std::uint64_t>(ctx.param<double>("start_offset") * 1e9);
    loop_ = ctx.param<bool>("loop");
    stop_at_end_ = ctx.param<bool>("stop_at_end");
    for (const auto& t : ctx.param<std::vector<std::string>>("topics")) only_[t] = true;
    for (const auto& r : ctx.param<std::vector<std::string>>("remap")) {
      const auto at = r.find(":=");
      if (at == std::string::npos || at == 0 || at + 2 == r.size())
        throw std::invalid_argument("parameter 'remap': '" + r + "' is not 'recorded:=new'");
      remap_[r.substr(0, at)] = r.substr(at + 2);
    }
    check(ctx.param<double>("max_gap"));  // a missing, damaged or implausible file stops the launch
                                          // here, with its place
    open();
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(ctx.param<double>("tick") * 1e9)),
        [this] { tick(); }, "replay");
  }

  void on_stop() override {
    ctx_.log().info(
        "replayed {} messages from {} ({} pass(es)); {} not replayed, for they do not decode",
        published_, input_, passes_, undecodable_.value());
  }

 private:
  struct Output {
    std::shared_ptr<RawPublisher> publisher;  // null: filtered out
  };

  /// Before anything is published: every chunk of the file is read and checked (a damaged file
  /// replays nothing), the topics asked for are in it, and its log times are plausible (no
  /// jump beyond `max_gap_s`: a replay must never wait for years).
  void check(double max_gap_s) {
    std::map<std::uint16_t, std::string> topics;
    std::map<std::uint16_t, std::uint16_t> schema_of;
    std::map<std::string, std::uint64_t> bad_per_topic;
    std::uint64_t index = 0;
    cdr::Fields fields;
    cdr::DecodeOptions shallow;
    shallow.longest_sequence =
        16;  // an image's bytes are counted against the payload, not spelled out
    bag::ScanHandlers h;
    h.schema = [&](const bag::Schema& sc) {
      if (types_.name(sc.id).empty()) types_.add(sc.id, sc.name, sc.encoding, sc.data);
    };
    h.channel = [&](const bag::Channel& c) {
      topics[c.id] = c.topic;
      schema_of[c.id] = c.schema_id;
    };
    // Every payload that will be published decodes by its own schema: a truncated one, a
    // boolean byte 7, a string length of 2^32 reach no reader.
    h.message = [&](const bag::Message& m) {
      const std::uint64_t i = index++;
      const std::string& topic = topics[m.channel_id];
      if (!only_.empty() && !only_.count(topic)) return;
      const std::uint16_t schema = schema_of[m.channel_id];
      const idl::Library* lib = types_.library(schema);
      if (!lib) return;  // no schema: refused by name when its topic is opened
      try {
        cdr::decode_fields(*lib, types_.name(schema), m.data.data(), m.data.size(), fields,
                           shallow);
      } catch (const cdr::CodecError& e) {
        bad_.insert(i);
        if (bad_per_topic[topic]++ == 0)
          ctx_.log().warn(
              "{}: message {} on '{}' (log time {} ns) does not decode as {} ({}): not replayed "
              "(the first of its topic; all are counted)",
              input_, i + 1, topic, m.log_time, types_.name(schema), e.what());
      }
    };
    h.max_log_time_jump_s = max_gap_s;
    try {
      bag::scan(input_, h);
    } catch (const bag::McapError& e) {
      throw std::invalid_argument(std::string(e.what()) +
                                  " (nothing replayed; `hubot bag recover` keeps what is intact)");
    }
    for (const auto& [t, on] : only_) {
      bool found = false;
      for (const auto& [id, name] : topics) found = found || name == t;
      if (!found) {
        std::string all;
        for (const auto& [id, name] : topics) all += (all.empty() ? "" : ", ") + name;
        throw std::invalid_argument("topic '" + t + "' is not in " + input_ +
                                    " (topics: " + (all.empty() ? "none" : all) + ")");
      }
    }
  }

  void open() {
    reader_ = std::make_unique<bag::McapReader>(input_);
    pending_ = reader_->next();
    index_ = 0;
    // Skip to the start offset (times relative to the first message).
    if (pending_) first_log_ = pending_->log_time;
    const std::uint64_t from =
        first_log_ + std::min(offset_ns_, UINT64_MAX - first_log_);  // no wrap
    while (pending_ && pending_->log_time < from) {
      pending_ = reader_->next();
      ++index_;
    }
    ++passes_;
    started_ = false;
  }

  Output& output(std::uint16_t channel) {
    auto it = outputs_.find(channel);
    if (it != outputs_.end()) return it->second;
    const auto& c = reader_->channels().at(channel);
    Output o;
    if (only_.empty() || only_.count(c.topic)) {
      const auto r = remap_.find(c.topic);
      TopicInfo t{r == remap_.end() ? c.topic : r->second,
                  c.schema_id ? reader_->schemas().at(c.schema_id).name : "",
                  {},
                  {}};
      if (t.type.empty())
        throw std::runtime_error(input_ + ": topic '" + c.topic +
                                 "' has no schema: its type is unknown");
      // Bytes of an older definition would reach this build's readers as wrong values.
      const auto& schema = reader_->schemas().at(c.schema_id);
      if (types_.name(schema.id).empty())
        types_.add(schema.id, schema.name, schema.encoding, schema.data);
      if (types_.outdated(schema.id))
        throw std::runtime_error(input_ + ": topic '" + c.topic +
                                 "' was recorded with an older definition of " + schema.name +
                                 ": `hubot bag migrate " + input_ +
                                 " -o NEW.mcap` rewrites it with this build's");
      // Publish with the QoS the graph uses for the topic, so that its readers match.
      for (const auto& g : ctx_.topics())
        if (g.topic == t.topic) t.qos = g.qos;
      t.qos.single_writer = false;
      o.publisher = ctx_.publisher_raw(t);
    }
    return outputs_.emplace(channel, std::move(o)).first->second;
  }

  void tick() {
    const auto now = static_cast<std::uint64_t>(ctx_.now().count());
    if (!started_) {
      started_ = true;
      start_graph_ = now;
      start_log_ = pending_ ? pending_->log_time : 0;
    }
    // A message is due when the graph has advanced as far as the recording, scaled by rate.
    while (pending_) {
      // A message logged before the first is due at once (no unsigned wrap into years).
      const std::uint64_t since =
          pending_->log_time > start_log_ ? pending_->log_time - start_log_ : 0;
      const double due = static_cast<double>(start_graph_) + static_cast<double>(since) / rate_;
      if (due > static_cast<double>(now)) break;
      Output& o = output(pending_->channel_id);
      if (bad_.count(index_)) {
        undecodable_.add();
      } else if (o.publisher) {
        o.publisher->publish(pending_->data);
        ++published_;
      }
      pending_ = reader_->next();
      ++index_;
    }
    if (pending_) return;
    if (loop_) {
      open();  // the same channels: the publishers stay
    } else if (stop_at_end_ && !ended_) {
      ended_ = true;
      ctx_.request_shutdown("replay of " + input_ + " finished");
    }
  }

  Context& ctx_;
  RecordedTypes types_{type_library()};
  std::string input_;
  double rate_ = 1.0;
  std::uint64_t offset_ns_ = 0, first_log_ = 0, start_graph_ = 0, start_log_ = 0, published_ = 0;
  bool loop_ = false, stop_at_end_ = true, started_ = false, ended_ = false;
  int passes_ = 0;
  std::map<std::string, bool> only_;
  std::map<std::string, std::string> remap_;
  std::unique_ptr<bag::McapReader> reader_;
  const bag::Message* pending_ = nullptr;
  std::map<std::uint16_t, Output> outputs_;
  std::set<std::uint64_t> bad_;  // messages (their place in the file) whose payload does not decode
  std::uint64_t index_ = 0;      // the pending message's place in the file
  Counter undecodable_ = ctx_.counter("messages not replayed (do not decode)");
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Player)
