// hubot bag: record (a recorder component on the wall clock), info, recover.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <regex>
#include <sstream>

#include "commands.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/output_folder.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/parser.hpp"
#include "hubot/idl/recorded_types.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"
#include "progress.hpp"

namespace hubot::cli {

namespace {

YAML::Node sequence(const std::vector<std::string>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& s : v) n.push_back(s);
  return n;
}

}  // namespace

/// Runs one component (`type`, with `params`) as a graph of its own on the wall clock, until
/// `duration`, a shutdown it asks for, or Ctrl-C. Exit status: 0, 1 (a failure), 2 (it could
/// not start: bad parameters or files).
int run_alone(const std::string& command, const std::string& type, const YAML::Node& params,
              int domain, std::optional<double> duration_s, const std::string& what,
              const ToolSecurity& security) {
  const auto secured = tool_security(security.keys, security.identity, domain);
  if (!secured) return 2;
  YAML::Node graph;
  std::string name = command;
  std::replace(name.begin(), name.end(), ' ', '_');
  graph["graph"] = name;
  graph["domain"] = domain;
  YAML::Node c;
  c["name"] = type;
  c["type"] = type;
  c["params"] = params;
  graph["components"].push_back(c);
  YAML::Emitter text;
  text << graph;
  const Catalog catalog = Catalog::load();
  const CheckedGraph checked =
      check_graph_text(text.c_str(), "<hubot " + command + ">", {}, catalog);
  if (!checked.ok()) {
    for (const auto& p : checked.problems)
      std::cerr << "hubot " << command << ": " << p.message << "\n";
    return 2;
  }
  install_stop_signals();
  try {
    ProcessOptions po{domain, ClockKind::kWall, "hubot-" + name, {}, "", "", ""};
    po.network =
        NetworkOptions::from_environment();  // ROS_DISCOVERY_SERVER: a server-discovered graph
    po.security = *secured;
    po.graph_processes =
        1;  // a tool is a graph of one process (`hubot node list` need not wait for more)
    Process p(po);
    p.add(checked.components.front());
    p.start();
    std::cerr << "hubot " << command << ": " << what << " (Ctrl-C to stop)\n";
    std::optional<std::chrono::nanoseconds> d;
    if (duration_s) d = std::chrono::nanoseconds(static_cast<std::int64_t>(*duration_s * 1e9));
    p.run(d);
    p.stop();
    for (const auto& f : p.failures()) std::cerr << "FAILED: " << f << "\n";
    return p.failed() ? 1 : 0;
  } catch (const StartError& e) {
    std::cerr << "hubot " << command << ": " << e.what() << "\n";
    return 2;
  }
}

int bag_record(const BagRecordOptions& o) {
  if (o.topics.empty() && !o.all && o.regex.empty()) {
    std::cerr << "hubot bag record: give the topics to record, -a for all, or -e REGEX\n";
    return 2;
  }
  for (const auto* r : {&o.regex, &o.exclude}) {
    if (r->empty()) continue;
    try {
      std::regex check(*r);
    } catch (const std::regex_error& e) {
      std::cerr << "hubot bag record: '" << *r << "' is not a regular expression (" << e.what()
                << ")\n";
      return 2;
    }
  }
  if (!bag::parse_compression(o.compression)) {
    std::cerr << "hubot bag record: unknown compression '" << o.compression
              << "' (zstd, lz4 or none)\n";
    return 2;
  }
  if (const std::string why = files::refuse_output(o.output, {}, o.overwrite); !why.empty()) {
    std::cerr << "hubot bag record: " << why << "\n";
    return 2;
  }
  YAML::Node params;
  params["output"] = o.output;
  params["overwrite"] = o.overwrite;
  params["topics"] = sequence(o.topics);
  params["all"] = o.all;
  params["regex"] = o.regex;
  params["exclude"] = o.exclude;
  params["compression"] = o.compression;
  params["split_size"] = o.split_size_mb;
  params["split_duration"] = o.split_duration_s;
  return run_alone("bag record", "recorder", params, o.domain, o.duration_s,
                   "recording into " + o.output, o.security);
}

int bag_play(const BagPlayOptions& o) {
  // The player ends the run when the replay is over.
  YAML::Node params;
  params["input"] = o.file;
  params["rate"] = o.rate;
  params["start_offset"] = o.start_offset_s;
  params["loop"] = o.loop;
  params["topics"] = sequence(o.topics);
  params["remap"] = sequence(o.remap);
  return run_alone("bag play", "player", params, o.domain, std::nullopt, "replaying " + o.file,
                   o.security);
}

namespace {

struct TopicStats {
  std::string topic, type;
  std::uint64_t count = 0, first = 0, last = 0;
};

/// A time in ns since the Unix epoch as a UTC date, "2026-12-17 09:31:02.123456789 UTC".
std::string date_of(std::uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000u);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  char frac[16];
  std::snprintf(frac, sizeof frac, ".%09llu", static_cast<unsigned long long>(ns % 1000000000u));
  return std::string(text) + frac + " UTC";
}

std::string seconds(std::uint64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << static_cast<double>(ns) * 1e-9;
  return s.str();
}

}  // namespace

int bag_info(const std::string& file) {
  std::map<std::uint16_t, std::string> schema_names;
  std::map<std::uint16_t, TopicStats> channels;
  bag::ScanHandlers h;
  h.schema = [&](const bag::Schema& s) { schema_names[s.id] = s.name; };
  h.channel = [&](const bag::Channel& c) {
    channels[c.id] = {c.topic, c.schema_id ? schema_names[c.schema_id] : "(no schema)", 0, 0, 0};
  };
  h.message = [&](const bag::Message& m) {
    auto& t = channels[m.channel_id];
    if (t.count == 0 || m.log_time < t.first) t.first = m.log_time;
    t.last = std::max(t.last, m.log_time);
    ++t.count;
  };
  bag::ScanResult r;
  try {
    r = bag::scan(file, h, false);
  } catch (const bag::McapError& e) {
    std::cerr << "hubot bag info: " << e.what() << "\n";
    return 2;  // bad input: not there, not readable
  }
  if (!r.complete && r.end_offset <= 8 && channels.empty()) {
    std::cerr << "hubot bag info: " << file << ": " << r.problem << "\n";
    return 2;  // bad input: not an MCAP file
  }
  bag::KeyValues losses;
  for (const auto& [name, kv] : r.metadata)
    if (name == "hubot.recording") losses = kv;
  std::uint64_t total = 0, start = UINT64_MAX, end = 0;
  for (const auto& [id, t] : channels) {
    total += t.count;
    if (t.count) {
      start = std::min(start, t.first);
      end = std::max(end, t.last);
    }
  }
  if (total == 0) start = end = 0;
  std::cout << "file:      " << file << " (" << std::filesystem::file_size(file) << " bytes)\n";
  if (r.complete)
    std::cout << "status:    complete\n";
  else
    std::cout << "status:    DAMAGED: " << r.problem << "\n           readable up to byte "
              << r.end_offset << "; `hubot bag recover " << file
              << " -o FILE` rebuilds a complete file from it\n";
  std::cout << "messages:  " << total << "\n";
  std::cout << "start:     " << date_of(start) << " (" << start << " ns)\n";
  std::cout << "duration:  " << seconds(end - start) << " s\n";
  if (r.statistics) std::cout << "chunks:    " << r.statistics->chunk_count << "\n";
  std::cout << "topics:\n";
  std::cout << "  topic | type | count | rate [Hz] | first [s] | last [s] | recorder's count\n";
  for (const auto& [id, t] : channels) {
    const double span = static_cast<double>(t.last - t.first) * 1e-9;
    const double rate = t.count > 1 && span > 0 ? static_cast<double>(t.count - 1) / span : 0.0;
    std::ostringstream rs;
    rs << std::fixed << std::setprecision(1) << rate;
    std::cout << "  " << t.topic << " | " << t.type << " | " << t.count << " | " << rs.str()
              << " | " << seconds(t.first - start) << " | " << seconds(t.last - start) << " | "
              << (losses.count(t.topic) ? losses.at(t.topic) : "-") << "\n";
  }
  for (const auto& [name, kv] : r.metadata) {
    if (name == "hubot.recording") continue;
    std::cout << "metadata '" << name << "':";
    for (const auto& [k, v] : kv)
      std::cout << " " << k
                << (v.size() > 60 ? " (" + std::to_string(v.size()) + " bytes)" : "=" + v);
    std::cout << "\n";
  }
  return r.complete ? 0 : 1;
}

namespace {

/// Why `path` cannot be read as a recording (empty if it can): not there, not a regular file,
/// or not starting with MCAP's magic. A damaged end is for `bag recover`, not this check.
std::string refuse_recording(const std::string& path) {
  if (std::string why = files::refuse_input(path, SIZE_MAX); !why.empty()) return why;
  if (!bag::starts_as_mcap(path)) return path + ": not an MCAP file (no MCAP magic at the start)";
  return {};
}

}  // namespace

int bag_recover(const std::string& in, const std::string& out, bool overwrite) {
  if (const std::string why = refuse_recording(in); !why.empty()) {
    std::cerr << "hubot bag recover: " << why << "\n";
    return 2;  // bad input: not there, not a file, not an MCAP file
  }
  if (const std::string why = files::refuse_output(out, {in}, overwrite); !why.empty()) {
    std::cerr << "hubot bag recover: " << why << "\n";
    return 2;
  }
  try {
    std::uint64_t messages = 0;
    const bag::ScanResult probe =
        bag::scan(in, {nullptr, nullptr, [&](const bag::Message&) { ++messages; }}, false);
    if (!probe.complete && probe.end_offset <= 8) {
      std::cerr << "hubot bag recover: " << in << ": " << probe.problem << "\n";
      return 2;  // bad input: nothing of an MCAP file in it
    }
    const std::string temporary = files::writing_path(out);  // the output only once it is complete
    bag::ScanResult r;
    try {
      r = bag::recover(in, temporary);
    } catch (...) {
      if (temporary != out) std::remove(temporary.c_str());
      throw;
    }
    if (std::string why; temporary != out && !files::put_in_place(temporary, out, &why)) {
      std::cerr << "hubot bag recover: " << why << "\n";
      return 1;
    }
    // One judgement of damage, the scan's (as `info` and `play` judge it).
    if (r.complete && probe.complete) {
      std::cout << in << " is complete; " << messages << " messages copied into " << out << "\n";
      return 0;
    }
    std::uint64_t kept = 0;
    bag::scan(out, {nullptr, nullptr, [&](const bag::Message&) { ++kept; }});
    if (r.skipped.empty())
      r.skipped.push_back(
          {probe.end_offset, std::filesystem::file_size(in), probe.problem, {}, false});
    std::cout << "recovered " << kept << " messages into " << out << "; " << in << " ("
              << std::filesystem::file_size(in) << " bytes) is damaged:\n";
    for (const auto& d : r.skipped) {
      std::cout << "  skipped bytes " << d.begin << " to " << d.end << " (" << d.problem << ")";
      if (d.counted) {
        std::uint64_t lost = 0;
        std::string per_topic;
        for (const auto& [topic, n] : d.messages) {
          lost += n;
          per_topic += (per_topic.empty() ? "" : ", ") + topic + " " + std::to_string(n);
        }
        std::cout << ": " << lost << " messages lost"
                  << (per_topic.empty() ? "" : " (" + per_topic + ")");
      } else {
        std::cout << ": the messages lost there are not known (no intact index)";
      }
      std::cout << "\n";
    }
    return 0;
  } catch (const bag::McapError& e) {
    std::cerr << "hubot bag recover: " << e.what() << "\n";
    return 1;
  }
}

int bag_migrate(const std::string& in, const std::string& out, bool overwrite) {
  if (const std::string why = refuse_recording(in); !why.empty()) {
    std::cerr << "hubot bag migrate: " << why << "\n";
    return 2;  // bad input: not there, not a file, not an MCAP file
  }
  if (const std::string why = files::refuse_output(out, {in}, overwrite); !why.empty()) {
    std::cerr << "hubot bag migrate: " << why << "\n";
    return 2;
  }
  const std::string temporary = files::writing_path(out);  // the output only once it is complete
  try {
    const auto& lib = type_library();
    RecordedTypes types(lib);
    std::map<std::uint16_t, std::uint16_t> schema_out, channel_out;  // recorded id -> written id
    std::map<std::uint16_t, std::uint16_t> schema_of;  // recorded channel -> its schema
    std::map<std::string, std::uint64_t> migrated;     // per type: samples rewritten
    std::uint64_t messages = 0;
    bag::ScanResult r;
    {
      bag::McapWriter w(temporary);
      bag::ScanHandlers h;
      h.schema = [&](const bag::Schema& sc) {
        if (schema_out.count(sc.id)) return;
        types.add(sc.id, sc.name, sc.encoding, sc.data);
        // An outdated type is written with this build's definition, the rest as recorded.
        schema_out[sc.id] = types.outdated(sc.id)
                                ? w.add_schema(sc.name, "omgidl", lib.self_contained_idl(sc.name))
                                : w.add_schema(sc.name, sc.encoding, sc.data);
      };
      h.channel = [&](const bag::Channel& c) {
        if (channel_out.count(c.id)) return;
        schema_of[c.id] = c.schema_id;
        channel_out[c.id] = w.add_channel(c.schema_id ? schema_out.at(c.schema_id) : 0, c.topic,
                                          c.message_encoding, c.metadata);
      };
      h.message = [&](const bag::Message& m) {
        ++messages;
        bag::Message copy = m;
        copy.channel_id = channel_out.at(m.channel_id);
        std::vector<std::uint8_t> payload;
        const std::uint16_t schema = schema_of.at(m.channel_id);
        if (types.outdated(schema)) {
          const std::string& type = types.name(schema);
          YAML::Node v = cdr::decode(*types.library(schema), type, m.data.data(), m.data.size());
          migrate_sample(v);
          payload = cdr::encode(lib, type, v);
          copy.data = payload;
          ++migrated[type];
        }
        w.write(copy);
      };
      r = bag::scan(in, h);
      for (const auto& [name, values] : r.metadata) w.add_metadata(name, values);
      w.close();
    }
    if (std::string why; temporary != out && !files::put_in_place(temporary, out, &why)) {
      std::cerr << "hubot bag migrate: " << why << "\n";
      return 1;
    }
    std::uint64_t rewritten = 0;
    for (const auto& [type, n] : migrated) rewritten += n;
    std::cout << out << ": " << messages << " messages, " << rewritten
              << " brought to this build's definitions";
    for (const auto& [type, n] : migrated) std::cout << "\n  " << type << ": " << n;
    std::cout << "\n";
    return 0;
  } catch (const std::exception& e) {
    if (temporary != out) std::remove(temporary.c_str());
    std::cerr << "hubot bag migrate: " << e.what() << "\n";
    return 1;
  }
}

namespace {

/// Sequences of numbers longer than this are exported as their length (images, blobs): the
/// decoder skips their elements and gives one field, `NAME.size`.
constexpr cdr::DecodeOptions kTable{.longest_sequence = 16};

/// A column's name with its unit from the IDL ("arms[0].tip.position.x_m"), unless the field's
/// name already ends with it (an older recording's "header.stamp_ns").
std::string column_name(const idl::Library& lib, const std::string& type,
                        const std::string& field) {
  const std::string unit = lib.unit_of(type, field);
  if (unit.empty()) return field;
  std::string u;
  for (char c : unit) {
    if (c == '/')
      u += "_per_";
    else if (c != '^')
      u += c;
  }
  if (field.size() > u.size() && field.ends_with("_" + u)) return field;
  return field + "_" + u;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

int bag_export_csv(const std::string& file, const std::string& dir, bool overwrite) {
  if (const std::string why = files::refuse_overwrite_in(dir, "hubot bag export", overwrite);
      !why.empty()) {
    std::cerr << "hubot bag export: " << why << "\n";
    return 2;
  }
  const bool ours = files::new_or_empty(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "hubot bag export: cannot create " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  if (ours) files::mark_output_folder(dir, "hubot bag export");
  struct Table {
    std::string topic, type;
    std::uint16_t schema_id = 0;
    std::vector<std::string> columns;
    std::map<std::string, std::size_t> index;
    std::unique_ptr<files::AtomicFile> out;
    std::uint64_t rows = 0;
  };
  // An older recording decodes by its own definitions (recorded_types.hpp).
  RecordedTypes types(type_library());
  std::map<std::uint16_t, Table> tables;
  cdr::Fields fields;
  // A message that does not decode is reported (topic, log time, why) and skipped; the rest
  // of the recording is exported and the command exits 1.
  std::uint64_t skipped = 0;
  bool second_pass = false;
  auto decode = [&](const bag::Message& m, Table& t) {
    fields.clear();
    try {
      cdr::decode_fields(*types.library(t.schema_id), t.type, m.data.data(), m.data.size(), fields,
                         kTable);
      return true;
    } catch (const std::exception& e) {
      if (second_pass) {
        ++skipped;
        std::cerr << "hubot bag export: " << t.topic << " at log time " << m.log_time
                  << " ns: " << e.what() << ": skipped\n";
      }
      return false;
    }
  };
  bag::ScanHandlers h;
  h.schema = [&](const bag::Schema& s) {
    if (types.name(s.id).empty()) types.add(s.id, s.name, s.encoding, s.data);
  };
  h.channel = [&](const bag::Channel& c) {
    Table& t = tables[c.id];
    t.topic = c.topic;
    t.schema_id = c.schema_id;
    t.type = types.name(c.schema_id);
  };
  std::uint64_t messages = 0;
  try {
    // First pass: the columns of every topic (sequences may grow from message to message).
    std::fprintf(stderr, "hubot bag export: %s: reading the recording for its columns\n",
                 file.c_str());
    h.message = [&](const bag::Message& m) {
      ++messages;
      Table& t = tables[m.channel_id];
      if (!types.library(t.schema_id) || !decode(m, t)) return;
      for (const auto& [k, v] : fields)
        if (t.index.emplace(k, t.columns.size()).second) t.columns.push_back(k);
    };
    bag::scan(file, h);
    for (auto& [id, t] : tables) {
      if (!types.library(t.schema_id)) {
        std::cerr << "hubot bag export: '" << t.topic << "' has type '" << t.type
                  << "': " << types.problem(t.schema_id) << ": skipped\n";
        continue;
      }
      std::string name = t.topic;
      std::replace(name.begin(), name.end(), '/', '.');
      const std::string path = (std::filesystem::path(dir) / (name + ".csv")).string();
      if (const std::string why = files::refuse_output(path, {file}, overwrite); !why.empty()) {
        std::cerr << "hubot bag export: " << why << "\n";
        return 2;
      }
      t.out = std::make_unique<files::AtomicFile>(path);
      if (!t.out->is_open()) {
        std::cerr << "hubot bag export: cannot write " << path << "\n";
        return 1;
      }
      t.out->stream() << "log_time_ns,publish_time_ns,sequence";
      for (const auto& c : t.columns)
        t.out->stream() << "," << csv_field(column_name(*types.library(t.schema_id), t.type, c));
      t.out->stream() << "\n";
    }
    // Second pass: one row per message, empty cells for fields a message does not have.
    std::vector<std::string> row;
    second_pass = true;
    Progress progress("hubot bag export", "messages", messages);
    std::uint64_t done = 0;
    h.message = [&](const bag::Message& m) {
      if (++done % 1000 == 0 || done == messages) progress.update(done);
      Table& t = tables[m.channel_id];
      if (!t.out || !decode(m, t)) return;
      row.assign(t.columns.size(), "");
      for (const auto& [k, v] : fields) row[t.index.at(k)] = v;
      auto& f = t.out->stream();
      f << m.log_time << "," << m.publish_time << "," << m.sequence;
      for (const auto& c : row) f << "," << csv_field(c);
      f << "\n";
      ++t.rows;
    };
    bag::scan(file, h);
  } catch (const std::exception& e) {
    std::cerr << "hubot bag export: " << e.what() << "\n";
    return 1;
  }
  for (auto& [id, t] : tables) {
    if (!t.out) continue;
    if (std::string why; !t.out->commit(&why)) {
      std::cerr << "hubot bag export: " << why << "\n";
      return 1;
    }
    std::cout << t.topic << ": " << t.rows << " rows, " << t.columns.size() + 3 << " columns\n";
  }
  if (skipped > 0) {
    std::cerr << "hubot bag export: " << skipped
              << " message(s) could not be decoded and were skipped\n";
    return 1;
  }
  return 0;
}

int bag_export_demo(const std::string& file, const DemoTopics& topics, double rate,
                    const std::string& out, bool overwrite, const Rig& rig) {
  if (const std::string why = files::refuse_output(out, {file}, overwrite); !why.empty()) {
    std::cerr << "hubot bag export: " << why << "\n";
    return 2;
  }
  try {
    const learning::Demonstration d = demonstration_from_recording(file, topics, rate, rig);
    learning::write_csv(d, out);
    std::cout << out << ": " << d.size() << " samples at " << rate << " Hz (" << d.t(d.size() - 1)
              << " s)\n";
    return 0;
  } catch (const learning::DataError& e) {
    std::cerr << "hubot bag export: " << e.what() << "\n";
    return 2;  // bad input
  }
}

}  // namespace hubot::cli
