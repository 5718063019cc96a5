// The recorder component in the harness: what it writes (schemas, channels, times, the
// graph), what it counts (received, written, lost on the way), and its errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <hubot/idl/msgs.hpp>
#include <hubot/runtime/testing/harness.hpp>
#include <regex>

#include "hubot/bag/mcap.hpp"
#include "hubot/core/testing/scratch.hpp"

namespace {

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

std::string temp_mcap(const std::string& name) {
  return (hubot::testing::scratch_dir() /
          ("hubot_rec_" + std::to_string(getpid()) + "_" + name + ".mcap"))
      .string();
}

struct Read {
  std::vector<bag::Message> messages;  // data not kept
  std::vector<std::vector<std::uint8_t>> payloads;
  std::map<std::uint16_t, bag::Channel> channels;
  std::map<std::uint16_t, bag::Schema> schemas;
  bag::ScanResult result;
  std::string meta(const std::string& record, const std::string& key) const {
    for (const auto& [name, kv] : result.metadata)
      if (name == record && kv.count(key)) return kv.at(key);
    return "";
  }
};

Read read(const std::string& path) {
  Read r;
  bag::ScanHandlers h;
  h.schema = [&](const bag::Schema& s) { r.schemas[s.id] = s; };
  h.channel = [&](const bag::Channel& c) { r.channels[c.id] = c; };
  h.message = [&](const bag::Message& m) {
    r.messages.push_back(m);
    r.payloads.emplace_back(m.data.begin(), m.data.end());
  };
  r.result = bag::scan(path, h);
  return r;
}

/// A graph of a talker (with `talker` as its parameters) and a recorder writing `out` (with
/// `rec` besides).
std::string talker_graph(const std::string& talker, const std::string& out,
                         const std::string& rec) {
  return "graph: rec\nclock: simulated\ncomponents:\n"
         "  - {name: talker, type: test_talker, params: {" +
         talker + "}}\n  - {name: rec, type: recorder, params: {output: " + out + ", " + rec +
         "}}\n";
}

/// That graph run for `d` on its simulated clock and stopped, without a failure.
void run(const std::string& graph, std::chrono::milliseconds d) {
  auto h = hubot::testing::Harness::from_graph(graph);
  h->advance(d);
  h->process().stop();
  EXPECT_THAT(h->failures(), ::testing::IsEmpty());
}

/// The numbered files a split recording `out` (NAME.mcap) made: NAME_0.mcap, NAME_1.mcap, ...
std::vector<std::string> splits_of(const std::string& out) {
  const std::string stem = out.substr(0, out.size() - 5);
  std::vector<std::string> files;
  for (int i = 0; std::filesystem::exists(stem + "_" + std::to_string(i) + ".mcap"); ++i)
    files.push_back(stem + "_" + std::to_string(i) + ".mcap");
  return files;
}

TEST(Recorder, RecordsATopicWithItsSchemaTimesAndTheGraph) {
  const std::string out = temp_mcap("talker");
  const std::string graph =
      talker_graph("rate: 100, count: 50", out, "topics: [chatter], compression: lz4");
  run(graph, 1s);
  const Read r = read(out);
  EXPECT_TRUE(r.result.complete) << r.result.problem;
  ASSERT_EQ(r.messages.size(), 50u);
  ASSERT_EQ(r.channels.size(), 1u);
  const auto& c = r.channels.begin()->second;
  EXPECT_EQ(c.topic, "chatter");
  EXPECT_EQ(c.message_encoding, "cdr");
  EXPECT_EQ(c.metadata.at("type"), "hubot::msg::PoseStamped");
  EXPECT_THAT(c.metadata.at("qos"), HasSubstr("reliable"));
  const auto& s = r.schemas.at(c.schema_id);
  EXPECT_EQ(s.name, "hubot::msg::PoseStamped");
  EXPECT_EQ(s.encoding, "omgidl");
  EXPECT_THAT(s.data, HasSubstr("struct PoseStamped"));
  for (std::size_t i = 0; i < r.messages.size(); ++i) {
    EXPECT_EQ(r.messages[i].sequence, i + 1);
    EXPECT_EQ(r.messages[i].log_time, (i + 1) * 10'000'000u);  // 100 Hz on the simulated clock
    if (i > 0) {
      EXPECT_GE(r.messages[i].publish_time, r.messages[i - 1].publish_time);
    }
    EXPECT_EQ(r.payloads[i][1], 1);  // CDR little-endian encapsulation
  }
  EXPECT_EQ(r.meta("hubot.recording", "chatter"), "received=50 written=50 lost=0");
  EXPECT_THAT(r.meta("hubot.graph", "text"), HasSubstr("type: recorder"));
  std::remove(out.c_str());
}

TEST(Recorder, SamplesLostOnTheWayAreCountedAndFailTheLaunch) {
  const std::string out = temp_mcap("lost");
  const std::string graph =
      "graph: rec\nclock: simulated\nexternal: [chatter]\ncomponents:\n"
      "  - {name: listener, type: test_listener}\n"
      "  - {name: rec, type: recorder, params: {output: " +
      out + ", regex: 'chat.*'}}\n";
  auto h = hubot::testing::Harness::from_graph(graph);
  auto pub = h->publisher<msg::PoseStamped>("chatter");
  msg::PoseStamped p;
  h->advance(1ms);
  for (int i = 0; i < 20; ++i) {
    if (i == 10) pub.lose_next(3);
    p.header().seq(static_cast<std::uint32_t>(i));
    pub.publish(p);
    h->advance(1ms);
  }
  h->process().stop();
  EXPECT_EQ(pub.lost(), 3u);
  ASSERT_EQ(h->failures().size(), 1u);
  EXPECT_THAT(h->failures()[0], HasSubstr("3 samples were sent but not recorded"));
  const Read r = read(out);
  EXPECT_EQ(r.messages.size(), 17u);
  EXPECT_EQ(r.meta("hubot.recording", "chatter"), "received=17 written=17 lost=3");
  std::remove(out.c_str());
}

TEST(Recorder, ATopicNeverSeenFailsTheLaunch) {
  const std::string out = temp_mcap("never");
  auto h = hubot::testing::Harness::from_graph(
      "graph: rec\nclock: simulated\ncomponents:\n"
      "  - {name: rec, type: recorder, params: {output: " +
      out + ", topics: [nope]}}\n");
  h->advance(100ms);
  h->process().stop();
  ASSERT_EQ(h->failures().size(), 1u);
  EXPECT_THAT(h->failures()[0], HasSubstr("topic 'nope' was never seen"));
  EXPECT_TRUE(read(out).result.complete);
  std::remove(out.c_str());
}

std::string start_error(const std::string& params) {
  try {
    hubot::testing::Harness h("recorder", params, "rec");
    h.advance(1ms);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(Recorder, BadParametersAndPathsAreNamed) {
  EXPECT_THAT(start_error("{output: " + hubot::testing::scratch_path("x.mcap") + "}"),
              HasSubstr("nothing to record: give 'topics', 'regex' or 'all: true'"));
  EXPECT_THAT(start_error("{}"), HasSubstr("parameter 'output' is empty"));
  EXPECT_THAT(
      start_error("{output: " + hubot::testing::scratch_path("x.mcap") + ", regex: '(unclosed'}"),
      HasSubstr("parameter 'regex': '(unclosed' is not a regular expression"));
  EXPECT_THAT(start_error("{output: /nonexistent/dir/x.mcap, all: true}"),
              HasSubstr("cannot create /nonexistent/dir/x.mcap: No such file or directory"));
  EXPECT_THAT(start_error("{output: /dev/full, all: true}"), HasSubstr("No space left on device"));
}

TEST(Recorder, SplitsBySizeIntoNumberedFiles) {
  const std::string out = temp_mcap("split");
  run(talker_graph("rate: 1000, count: 3000", out,
                   "all: true, compression: none, chunk_size: 16, split_size: 0.05"),
      4s);
  std::size_t total = 0;
  const auto files = splits_of(out);
  for (const auto& f : files) {
    const Read r = read(f);
    EXPECT_TRUE(r.result.complete) << f;
    EXPECT_EQ(r.channels.size(), 1u) << f;  // every file stands alone
    total += r.messages.size();
  }
  EXPECT_EQ(total, 3000u);
  EXPECT_GE(files.size(), 3u);
}

TEST(Recorder, AnExistingSplitOfTheNameIsRefusedAtTheStartNotMidway) {
  // NAME_2.mcap left from an earlier session: the recording would have stopped at its second
  // split, the rest of the session lost.
  const std::string out = temp_mcap("split_again");
  const std::string stem = out.substr(0, out.size() - 5);
  { std::ofstream(stem + "_2.mcap") << "an earlier session's"; }
  const std::string graph =
      talker_graph("rate: 1000, count: 3000", out,
                   "all: true, compression: none, chunk_size: 16, split_size: 0.05");
  try {
    auto h = hubot::testing::Harness::from_graph(graph);
    ADD_FAILURE() << "started over an existing split";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr(stem + "_2.mcap: a split of this recording's name exists"));
  }
  std::ifstream left(stem + "_2.mcap");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(left)), {}), "an earlier session's");
  EXPECT_FALSE(std::filesystem::exists(stem + "_0.mcap"));
  std::remove((stem + "_2.mcap").c_str());
}

}  // namespace

namespace {

/// A small file system of its own (tmpfs), so that a disk can fill up during a test.
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& size) {
    char tmpl[] = "/tmp/hubot_small_disk.XXXXXX";
    dir_ = mkdtemp(tmpl);
    const std::string cmd = "mount -t tmpfs -o size=" + size + " hubot_test " + dir_ + " 2>&1";
    mounted_ = std::system(cmd.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) std::system(("umount " + dir_).c_str());
    std::filesystem::remove_all(dir_);
  }
  bool mounted() const { return mounted_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

class DiskFull : public ::testing::TestWithParam<const char*> {};

// Disks of several sizes: the last chunk's write is cut off at different places (in its
// records, or only in its message indexes), and the table counts written what a reader gets back.
INSTANTIATE_TEST_SUITE_P(Sizes, DiskFull, ::testing::Values("256k", "200k", "180k", "150k"));

TEST_P(DiskFull, ADiskThatFillsUpStopsTheRecordingCleanlyAndKeepsWhatWasWritten) {
  SmallDisk disk(GetParam());
  ASSERT_TRUE(disk.mounted()) << "this test mounts a tmpfs and must run as root (CI does)";
  const std::string out = disk.dir() + "/full.mcap";
  auto h = hubot::testing::Harness::from_graph(
      "graph: rec\nclock: simulated\ncomponents:\n"
      "  - {name: talker, type: test_talker, params: {rate: 1000}}\n"
      "  - {name: rec, type: recorder, params: {output: " +
      out + ", all: true, compression: none, chunk_size: 16}}\n");
  for (int i = 0; i < 600 && !h->process().stop_requested(); ++i) h->advance(100ms);
  ASSERT_TRUE(h->process().stop_requested()) << "the disk never filled up";
  EXPECT_THAT(h->process().stop_reason(), HasSubstr("the recording failed"));
  ::testing::internal::CaptureStdout();
  h->process().stop();
  const std::string table = ::testing::internal::GetCapturedStdout();
  const auto failures = h->failures();
  ASSERT_GE(failures.size(), 1u);
  EXPECT_THAT(failures[0], HasSubstr("recording stopped: " + out + ": cannot write at offset "));
  EXPECT_THAT(failures[0], HasSubstr("No space left on device"));
  // What reached the disk reads up to its last complete chunk.
  std::size_t n = 0;
  const auto r = bag::scan(
      out, {nullptr, nullptr, [&](const bag::Message& m) { EXPECT_EQ(m.sequence, ++n); }}, false);
  EXPECT_FALSE(r.complete);
  EXPECT_GT(n, 1000u);
  // Its table counts written what the file holds.
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(table, m, std::regex("chatter \\| [^|]+ \\| (\\d+) \\| (\\d+) \\|")))
      << table;
  EXPECT_EQ(std::stoul(m[2]), n) << table;
}

}  // namespace

namespace {

TEST(Recorder, SplitsByDurationIntoNumberedFiles) {
  const std::string out = temp_mcap("splitd");
  run(talker_graph("rate: 100, count: 350", out, "topics: [chatter], split_duration: 1.0"), 4s);
  std::vector<std::size_t> counts;
  for (const auto& f : splits_of(out)) counts.push_back(read(f).messages.size());
  // 3.5 s of samples: three full seconds and a half.
  EXPECT_EQ(counts, (std::vector<std::size_t>{100, 100, 100, 50}));
}

TEST(Recorder, WhatItRecordsOpensInTheOfficialReaderWithThePublishedValues) {
  const std::string out = temp_mcap("official");
  auto h = hubot::testing::Harness::from_graph(
      "graph: rec\nclock: simulated\nexternal: [chatter]\ncomponents:\n"
      "  - {name: listener, type: test_listener}\n"
      "  - {name: rec, type: recorder, params: {output: " +
      out + ", all: true, compression: zstd}}\n");
  auto pub = h->publisher<msg::PoseStamped>("chatter");
  h->advance(1ms);
  for (int i = 0; i < 50; ++i) {
    msg::PoseStamped p;
    p.header().seq(static_cast<std::uint32_t>(i));
    p.header().frame_id("tool_" + std::to_string(i % 3));
    p.value().position().x(0.001 * i);
    p.value().orientation().w(1.0);
    pub.publish(p);
    h->advance(2ms);
  }
  h->process().stop();
  const std::string cmd = "node " HUBOT_MCAP_READER_SCRIPT " " + out;
  FILE* f = popen(cmd.c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string text;
  char buf[65536];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  ASSERT_EQ(pclose(f), 0) << text.substr(0, 2000);
  const YAML::Node doc = YAML::Load(text);
  // Both topics of the graph: the published one and the listener's echo.
  std::map<std::string, std::vector<YAML::Node>> by_topic;
  for (const auto& m : doc["messages"]) by_topic[m["topic"].as<std::string>()].push_back(m);
  ASSERT_EQ(by_topic["chatter"].size(), 50u);
  ASSERT_EQ(by_topic["echo"].size(), 50u);
  for (int i = 0; i < 50; ++i) {
    const auto& v = by_topic["chatter"][static_cast<std::size_t>(i)]["value"];
    EXPECT_EQ(v["header"]["seq"].as<int>(), i);
    EXPECT_EQ(v["header"]["frame_id"].as<std::string>(), "tool_" + std::to_string(i % 3));
    EXPECT_DOUBLE_EQ(v["value"]["position"]["x"].as<double>(), 0.001 * i);
    EXPECT_DOUBLE_EQ(v["value"]["orientation"]["w"].as<double>(), 1.0);
  }
  EXPECT_EQ(doc["stream_messages"].as<int>(), 100);
  std::remove(out.c_str());
}

}  // namespace
