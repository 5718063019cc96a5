// recorder: writes the serialized samples of any set of topics (a list, a regex, or all) into
// MCAP, for every type in the IDL registry and without per-type code. A thin adapter around
// libhubot_bag: one channel per topic (cdr, with its QoS), one omgidl schema per type, log
// time = receive time, publish time = source time. Counts per topic what arrived, what was
// written and what the publishers sent that never arrived (sequence gaps, DDS sample-lost),
// prints it at stop, stores it in the file, and fails the launch when anything was lost.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <hubot/runtime/component.hpp>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "hubot/bag/mcap.hpp"
#include "hubot/core/files.hpp"

#ifndef HUBOT_VERSION
#define HUBOT_VERSION "unknown"
#endif

namespace hubot::components {

class Recorder : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("recorder", "Records topics of any type into an MCAP file")
        .param_string("output", "",
                      "MCAP file to write (with splits: NAME_0.mcap, NAME_1.mcap, ...); {stamp}: "
                      "the session's start, UTC, "
                      "so that each session and each restart writes its own")
        .param_bool("overwrite", false,
                    "replace an existing output (written beside it, renamed over it once "
                    "complete); false: refuse it")
        .param_strings("topics", {}, "topics to record, by name")
        .param_string("regex", "",
                      "record the topics whose whole name matches this regular expression")
        .param_string("exclude", "", "never record the topics whose whole name matches this")
        .param_bool("all", false, "record every topic")
        .param_string("compression", "zstd", "chunk compression", {"zstd", "lz4", "none"})
        .param_int("chunk_size", 1024, "KiB", {1, 1 << 20},
                   "a chunk is written once it holds this much")
        .param_double("flush_period", 1.0, "s", {0.001, 3600.0},
                      "an open chunk is written at least this often (bounds what a crash loses)")
        .param_double("split_size", 0.0, "MB", {0.0, 1e9},
                      "start a new file after this many MB (0: never)")
        .param_double("split_duration", 0.0, "s", {0.0, 1e9},
                      "start a new file after this long (0: never)")
        .param_int("queue_depth", 1000, "samples", {1, 1000000}, "reader history per topic")
        .param_double("discovery_period", 0.2, "s", {0.01, 60.0},
                      "how often to look for new topics on the domain (wall clock)")
        // For the bandwidth across hosts (`hubot graph check`): the graph's topics it records.
        .reads_chosen_topics([](const ParamMap& p, const std::string& topic) {
          try {
            return Selection(std::get<bool>(p.at("all")),
                             std::get<std::vector<std::string>>(p.at("topics")),
                             std::get<std::string>(p.at("regex")),
                             std::get<std::string>(p.at("exclude")))
                .wanted(topic);
          } catch (const std::invalid_argument&) {
            return false;  // a bad regex: the launch refuses it with the reason
          }
        })
        .run_on_own_thread();
  }

  explicit Recorder(Context& ctx)
      : ctx_(ctx),
        selection_(ctx.param<bool>("all"), ctx.param<std::vector<std::string>>("topics"),
                   ctx.param<std::string>("regex"), ctx.param<std::string>("exclude")) {
    output_ = ctx.param<std::string>("output");
    if (output_.empty())
      throw std::invalid_argument("parameter 'output' is empty: give the MCAP file to write");
    overwrite_ = ctx.param<bool>("overwrite");
    if (selection_.listed.empty() && !selection_.regex && !selection_.all)
      throw std::invalid_argument("nothing to record: give 'topics', 'regex' or 'all: true'");
    options_.compression = *bag::parse_compression(ctx.param<std::string>("compression"));
    options_.chunk_size = static_cast<std::size_t>(ctx.param<std::int64_t>("chunk_size")) * 1024;
    options_.library = std::string("hubot ") + HUBOT_VERSION;
    split_bytes_ = static_cast<std::uint64_t>(ctx.param<double>("split_size") * 1e6);
    split_ns_ = static_cast<std::int64_t>(ctx.param<double>("split_duration") * 1e9);
    depth_ = static_cast<int>(ctx.param<std::int64_t>("queue_depth"));
    output_ = session_name(output_, ctx.now());
    refuse_existing_splits();
    open_file();
    subscribe_new_topics();
    ctx.timer(
        seconds(ctx.param<double>("flush_period")), [this] { flush(); }, "flush");
    if (!ctx.simulated_clock())
      ctx.timer(
          seconds(ctx.param<double>("discovery_period")), [this] { subscribe_new_topics(); },
          "discovery");
  }

  void on_stop() override {
    std::ostringstream table;
    table << "recorder '" << ctx_.name() << "': " << file_count_ << " file(s), last "
          << current_path_ << "\n";
    table << "  topic | type | received | written | lost\n";
    bag::KeyValues stats;
    std::uint64_t lost_total = 0;
    for (auto& [name, t] : topics_) {
      // A best-effort gap is seen twice, as a sequence gap and as DDS's sample-lost status:
      // count it once (DDS may also know of losses after the last sample received).
      const std::uint64_t lost =
          std::max(t.gaps, t.subscription ? t.subscription->lost_samples() : 0);
      lost_total += lost + (t.received - t.written);
      table << "  " << name << " | " << t.type << " | " << t.received << " | " << t.written << " | "
            << lost << "\n";
      stats[name] = "received=" + std::to_string(t.received) +
                    " written=" + std::to_string(t.written) + " lost=" + std::to_string(lost);
    }
    std::vector<std::string> missing;
    for (const auto& l : selection_.listed)
      if (!topics_.count(l)) missing.push_back(l);
    for (const auto& m : missing) table << "  " << m << " | never seen\n";
    ctx_.log().info("recorded {} topic(s) into {} file(s)", topics_.size(), file_count_);
    std::fputs(table.str().c_str(), stdout);
    std::fflush(stdout);
    if (writer_) {
      try {
        writer_->add_metadata("hubot.recording", stats);
        close_file();
      } catch (const bag::McapError& e) {
        ctx_.report_failure(e.what());
      }
      writer_.reset();
    }
    if (lost_total > 0)
      ctx_.report_failure(std::to_string(lost_total) +
                          " samples were sent but not recorded (see the table)");
    for (const auto& m : missing)
      ctx_.report_failure("topic '" + m + "' was never seen: nothing recorded from it");
  }

 private:
  struct Topic {
    std::string type;
    std::shared_ptr<const RawSubscription> subscription;
    std::uint16_t channel = 0;
    bool has_channel = false;
    QosProfile qos;
    std::uint64_t received = 0, written = 0, gaps = 0;
    std::uint64_t written_before = 0;                      // into the files before the one open
    std::map<std::uint64_t, std::uint64_t> last_sequence;  // per writer
  };

  static std::chrono::nanoseconds seconds(double s) {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
  }

  /// Which topics it records: all, listed, or matching a regex, less those excluded.
  struct Selection {
    bool all = false;
    std::vector<std::string> listed;
    std::optional<std::regex> regex, exclude;
    Selection(bool all_topics, std::vector<std::string> topics, const std::string& regex_text,
              const std::string& exclude_text)
        : all(all_topics),
          listed(std::move(topics)),
          regex(compile("regex", regex_text)),
          exclude(compile("exclude", exclude_text)) {}

    static std::optional<std::regex> compile(const char* param, const std::string& text) {
      if (text.empty()) return std::nullopt;
      try {
        return std::regex(text, std::regex::ECMAScript);
      } catch (const std::regex_error& e) {
        throw std::invalid_argument(std::string("parameter '") + param + "': '" + text +
                                    "' is not a regular expression (" + e.what() + ")");
      }
    }
    bool wanted(const std::string& topic) const {
      if (exclude && std::regex_match(topic, *exclude)) return false;
      if (all) return true;
      if (std::find(listed.begin(), listed.end(), topic) != listed.end()) return true;
      return regex && std::regex_match(topic, *regex);
    }
  };
  bool wanted(const std::string& topic) const { return selection_.wanted(topic); }

  void subscribe_new_topics() {
    for (const auto& info : ctx_.topics()) {
      if (topics_.count(info.topic) || !wanted(info.topic)) continue;
      // Take what the writers offer, with a deep history: the recorder must not be the one
      // that loses samples while it writes a chunk.
      TopicInfo mine = info;
      mine.qos.history = QosProfile::History::kKeepLast;
      mine.qos.depth = depth_;
      mine.qos.deadline = std::chrono::nanoseconds(0);
      mine.qos.single_writer = false;
      if (refused_.count(info.topic)) continue;
      Topic& t = topics_[info.topic];
      t.type = info.type;
      t.qos = info.qos;
      // Map nodes do not move: the callback keeps its topic's entry.
      Topic* entry = &t;
      const std::string name = info.topic;
      try {
        t.subscription = ctx_.subscribe_raw(
            mine, [this, entry, name](std::span<const std::uint8_t> p, const SampleInfo& i) {
              on_sample(name, *entry, p, i);
            });
      } catch (const std::runtime_error& e) {
        // A reader DDS refuses (in a secured graph, a topic outside the recorder's permissions,
        // seen by discovery): said once with the reason, and the rest recorded.
        ctx_.log().warn("not recording '{}': {}", info.topic, e.what());
        ctx_.counter("topics not recorded (reader refused)").add(1);
        topics_.erase(info.topic);
        refused_.insert(info.topic);
        continue;
      }
      ctx_.log().info("recording '{}' ({})", info.topic, info.type);
    }
  }

  void add_channel(const std::string& name, Topic& t) {
    auto s = schemas_.find(t.type);
    if (s == schemas_.end()) {
      const TypeInfo* type = find_type(t.type);
      if (!type)
        ctx_.log().warn("type {} of '{}' is not in the IDL registry: recorded without a schema",
                        t.type, name);
      const std::uint16_t id = type ? writer_->add_schema(t.type, "omgidl", type->idl) : 0;
      s = schemas_.emplace(t.type, id).first;
    }
    t.channel =
        writer_->add_channel(s->second, name, "cdr", {{"type", t.type}, {"qos", describe(t.qos)}});
    t.has_channel = true;
  }

  void on_sample(const std::string& name, Topic& t, std::span<const std::uint8_t> payload,
                 const SampleInfo& info) {
    ++t.received;
    auto [last, first] = t.last_sequence.try_emplace(info.writer_id, info.sequence);
    if (!first) {
      if (info.sequence > last->second + 1) t.gaps += info.sequence - last->second - 1;
      last->second = std::max(last->second, info.sequence);
    }
    if (!writer_) return;  // the disk failed: counted as received, not written
    try {
      if (split_due(info.receive_time.count())) {
        rotate();
        file_start_ = info.receive_time.count();  // the new file starts with this sample
      }
      if (!t.has_channel) add_channel(name, t);
      writer_->write({t.channel, static_cast<std::uint32_t>(info.sequence),
                      static_cast<std::uint64_t>(info.receive_time.count()),
                      static_cast<std::uint64_t>(info.source_time.count()), payload});
      ++t.written;
    } catch (const bag::McapError& e) {
      disk_failed(e);
    }
  }

  bool split_due(std::int64_t now) {
    if (split_bytes_ > 0 && writer_->bytes_written() >= split_bytes_) return true;
    if (split_ns_ > 0) {
      if (file_start_ < 0) file_start_ = now;
      return now - file_start_ >= split_ns_;
    }
    return false;
  }

  /// `{stamp}` in the output is the session's start, UTC (20261224_193005); if a recording of
  /// that name exists (a restart within the second), the first free "_2", "_3", ... after it.
  /// Each session, and each restart of the recorder, then writes a file of its own.
  std::string session_name(const std::string& pattern, std::chrono::nanoseconds now) const {
    const auto at = pattern.find("{stamp}");
    if (at == std::string::npos) return pattern;
    const std::time_t t = static_cast<std::time_t>(now.count() / 1000000000);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d_%H%M%S", &tm);
    for (int n = 1; n < 1000; ++n) {
      std::string name = pattern;
      name.replace(at, 7, std::string(stamp) + (n == 1 ? "" : "_" + std::to_string(n)));
      std::error_code ec;
      if (!std::filesystem::exists(path_of(name, 0), ec)) return name;  // its first file
    }
    return pattern;  // refused below, by name
  }

  /// The name before a split's "_N.mcap": the output's, less ".mcap".
  std::string split_stem() const { return split_stem(output_); }
  static std::string split_stem(const std::string& output) {
    const std::filesystem::path p(output);
    return p.extension() == ".mcap" ? p.stem().string() : p.filename().string();
  }

  std::string path_of(int index) const { return path_of(output_, index); }
  /// File `index` of a recording named `output` (itself without splits).
  std::string path_of(const std::string& output, int index) const {
    if (split_bytes_ == 0 && split_ns_ == 0) return output;
    return (std::filesystem::path(output).parent_path() /
            (split_stem(output) + "_" + std::to_string(index) + ".mcap"))
        .string();
  }

  /// With splits, every file of the recording's name is looked for at the start: a split met
  /// later (NAME_3.mcap of an earlier session) would otherwise stop the recording midway.
  void refuse_existing_splits() const {
    if ((split_bytes_ == 0 && split_ns_ == 0) || overwrite_) return;
    const std::filesystem::path p(output_);
    const std::string stem = split_stem();
    std::error_code ec;
    const auto dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > stem.size() + 6 && name.compare(0, stem.size() + 1, stem + "_") == 0 &&
          name.compare(name.size() - 5, 5, ".mcap") == 0 &&
          name.find_first_not_of("0123456789", stem.size() + 1) == name.size() - 5)
        throw std::invalid_argument(
            e.path().string() +
            ": a split of this recording's name exists; give overwrite: true "
            "(bag record --overwrite) to replace the splits, or another output");
    }
  }

  void open_file() {
    current_path_ = path_of(file_count_);
    // An existing recording is never destroyed: refused, or (overwrite) replaced only once the
    // new one is complete; until then the new one is written beside it.
    if (const std::string why = files::refuse_output(current_path_, {}, overwrite_,
                                                     "overwrite: true (bag record --overwrite)");
        !why.empty())
      throw std::invalid_argument(why);
    writing_path_ =
        files::regular_file(current_path_) ? files::temporary_beside(current_path_) : current_path_;
    writer_ = std::make_unique<bag::McapWriter>(writing_path_, options_);
    ++file_count_;
    file_start_ = -1;
    schemas_.clear();
    for (auto& [name, t] : topics_) {
      t.has_channel = false;
      t.written_before = t.written;
    }
    writer_->add_metadata("hubot", {{"version", HUBOT_VERSION}, {"recorder", ctx_.name()}});
    if (!ctx_.graph_file().empty() || !ctx_.graph_text().empty())
      writer_->add_metadata("hubot.graph",
                            {{"file", ctx_.graph_file()}, {"text", ctx_.graph_text()}});
  }

  void close_file() {
    writer_->close();
    std::string why;
    if (writing_path_ != current_path_ && !files::put_in_place(writing_path_, current_path_, &why))
      ctx_.report_failure(why);
  }

  void rotate() {
    close_file();
    ctx_.log().info("recorder: {} complete, next file", current_path_);
    open_file();
  }

  void flush() {
    if (!writer_) return;
    try {
      writer_->flush();
    } catch (const bag::McapError& e) {
      disk_failed(e);
    }
  }

  void disk_failed(const bag::McapError& e) {
    // What is on disk stays readable up to its last complete chunk (`hubot bag recover`): the
    // table counts written what is there, not what the open or the failed chunk held.
    ctx_.report_failure(std::string("recording stopped: ") + e.what());
    for (auto& [name, t] : topics_)
      if (t.has_channel) t.written = t.written_before + writer_->messages_on_disk(t.channel);
    writer_.reset();
    ctx_.request_shutdown("the recording failed");
  }

  Context& ctx_;
  Selection selection_;
  std::string output_, current_path_, writing_path_;
  bool overwrite_ = false;
  bag::WriterOptions options_;
  std::uint64_t split_bytes_ = 0;
  std::int64_t split_ns_ = 0, file_start_ = -1;
  int depth_ = 1000;
  int file_count_ = 0;
  std::unique_ptr<bag::McapWriter> writer_;
  std::map<std::string, std::uint16_t> schemas_;
  std::map<std::string, Topic> topics_;
  std::set<std::string> refused_;  // topics access control would not let it read
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Recorder)
