// The player component in the harness: a recording replayed into a graph gives the same
// samples, at the recorded pace times the rate, the same way every time; filters, remaps,
// offsets, loops and bad parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <hubot/idl/msgs.hpp>
#include <hubot/runtime/testing/harness.hpp>
#include <map>

namespace {

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

/// This run's own scratch folder: every file the tests write is in it, and nothing outside it
/// is ever replaced or removed (a file of an earlier run with the same pid once stopped a run).
const std::string& scratch() {
  static const std::string dir = [] {
    std::string t = (std::filesystem::temp_directory_path() / "hubot_player_test.XXXXXX").string();
    if (!mkdtemp(t.data()))
      throw std::runtime_error("cannot make a scratch folder in " +
                               std::filesystem::temp_directory_path().string());
    return t;
  }();
  return dir;
}

/// 100 numbered poses at 100 Hz on 'chatter', recorded by the recorder.
std::string recording() {
  static const std::string path = [] {
    const std::string p = scratch() + "/play.mcap";
    auto h = hubot::testing::Harness::from_graph(
        "graph: rec\nclock: simulated\ncomponents:\n"
        "  - {name: talker, type: test_talker, params: {rate: 100, count: 100}}\n"
        "  - {name: rec, type: recorder, params: {output: " +
        p + ", topics: [chatter]}}\n");
    h->advance(2s);
    h->process().stop();
    return p;
  }();
  return path;
}

struct Replay {
  std::vector<double> x;        // value.position.x of each echoed pose
  std::vector<std::int64_t> t;  // receive times [ns]
  std::string stop_reason;
};

Replay replay(const std::string& params, const std::string& listen = "chatter",
              const std::string& input = recording(), std::uint64_t* not_replayed = nullptr) {
  auto h = hubot::testing::Harness::from_graph(
      "graph: play\nclock: simulated\nexternal: [" + listen +
      "]\ncomponents:\n"
      "  - {name: player, type: player, params: {input: " +
      input + (params.empty() ? "" : ", " + params) +
      "}}\n"
      "  - {name: listener, type: test_listener, remap: {chatter: " +
      listen + "}}\n");
  auto& echo = h->probe<msg::PoseStamped>("echo");
  for (int i = 0; i < 400 && !h->process().stop_requested(); ++i) h->advance(10ms);
  Replay r;
  for (std::size_t i = 0; i < echo.samples().size(); ++i) {
    r.x.push_back(echo.samples()[i].value().position().x());
    r.t.push_back(echo.infos()[i].receive_time.count());
  }
  r.stop_reason = h->process().stop_reason();
  if (not_replayed) {
    h->process().stop();
    for (const auto& c : h->process().counters())
      if (c.name == "messages not replayed (do not decode)") *not_replayed = c.value;
  }
  return r;
}

TEST(Player, ReplaysEverySampleAtTheRecordedPaceTheSameWayEveryTime) {
  const Replay a = replay("");
  ASSERT_EQ(a.x.size(), 100u);
  for (std::size_t i = 0; i < a.x.size(); ++i)
    EXPECT_DOUBLE_EQ(a.x[i], 0.001 * static_cast<double>(i + 1)) << i;
  for (std::size_t i = 1; i < a.t.size(); ++i)
    EXPECT_NEAR(a.t[i] - a.t[i - 1], 10'000'000, 1'000'000) << i;
  EXPECT_THAT(a.stop_reason, HasSubstr("replay of " + recording() + " finished"));
  const Replay b = replay("");
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.t, b.t);
}

TEST(Player, RateOffsetLoopFilterAndRemap) {
  const Replay fast = replay("rate: 2");
  ASSERT_EQ(fast.x.size(), 100u);
  EXPECT_NEAR(static_cast<double>(fast.t.back() - fast.t.front()), 0.5 * 0.99e9, 2e6);
  const Replay late = replay("start_offset: 0.5");
  ASSERT_EQ(late.x.size(), 50u);
  EXPECT_DOUBLE_EQ(late.x.front(), 0.051);
  const Replay twice = replay("loop: true, start_offset: 0.8");  // 20 per pass, for 4 s
  EXPECT_GE(twice.x.size(), 60u);
  EXPECT_DOUBLE_EQ(twice.x[20], twice.x[0]);
  EXPECT_EQ(replay("topics: [chatter]").x.size(), 100u);
  const Replay moved = replay("remap: ['chatter:=replayed']", "replayed");
  EXPECT_EQ(moved.x.size(), 100u);
}

std::string start_error(const std::string& params) {
  try {
    hubot::testing::Harness h("player", params, "player");
    h.advance(1ms);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(Player, BadParametersAndFilesAreNamed) {
  EXPECT_THAT(start_error("{}"), HasSubstr("parameter 'input' is empty"));
  EXPECT_THAT(start_error("{input: /nonexistent.mcap}"),
              HasSubstr("cannot open /nonexistent.mcap"));
  EXPECT_THAT(start_error("{input: " + recording() + ", remap: [nonsense]}"),
              HasSubstr("parameter 'remap': 'nonsense' is not 'recorded:=new'"));
}

}  // namespace

#include "hubot/bag/mcap.hpp"

namespace {

/// A copy of the test recording (as `name`), each message passed to `edit` with its place in
/// the file and its bytes; false from it leaves the message out.
std::string edited_copy(const std::string& name,
                        const std::function<bool(std::size_t, hubot::bag::Message&,
                                                 std::vector<std::uint8_t>&)>& edit) {
  const std::string p = scratch() + "/" + name + ".mcap";
  std::filesystem::remove(p);  // inside this run's scratch folder
  hubot::bag::McapWriter w(p);
  std::map<std::uint16_t, std::uint16_t> schemas, channels;
  std::size_t i = 0;
  hubot::bag::scan(recording(), {[&](const hubot::bag::Schema& s) {
                                   schemas[s.id] = w.add_schema(s.name, s.encoding, s.data);
                                 },
                                 [&](const hubot::bag::Channel& c) {
                                   channels[c.id] = w.add_channel(schemas[c.schema_id], c.topic,
                                                                  c.message_encoding);
                                 },
                                 [&](const hubot::bag::Message& m) {
                                   hubot::bag::Message copy = m;
                                   std::vector<std::uint8_t> data(m.data.begin(), m.data.end());
                                   if (!edit(i++, copy, data)) return;
                                   copy.channel_id = channels[m.channel_id];
                                   copy.data = data;
                                   w.write(copy);
                                 }});
  w.close();
  return p;
}

/// A copy of the test recording with every message's log time taken from `times` in turn.
std::string retimed(const std::vector<std::uint64_t>& times) {
  return edited_copy("retimed",
                     [&](std::size_t i, hubot::bag::Message& m, std::vector<std::uint8_t>&) {
                       if (i >= times.size()) return false;
                       m.log_time = times[i];
                       return true;
                     });
}

TEST(Player, ARecordingThatIsDamagedOrImplausibleIsRefusedBeforeAnythingIsPublished) {
  // Log times 1, 2^63, 2^64 - 1: once a replay that waited forever.
  EXPECT_THAT(
      start_error("{input: " + retimed({1, std::uint64_t{1} << 63, ~std::uint64_t{0}}) + "}"),
      HasSubstr("message 2 on 'chatter': log time jumps forward from 1 to 9223372036854775808 ns, "
                "more than 3600"));
  EXPECT_THAT(start_error("{input: " + retimed({~std::uint64_t{0}, 1}) + "}"),
              HasSubstr("log time jumps back"));
  // A topic filter that matches nothing: an error, not 18 s of nothing.
  EXPECT_THAT(start_error("{input: " + recording() + ", topics: [nosuch]}"),
              HasSubstr("topic 'nosuch' is not in " + recording() + " (topics: chatter)"));
  // One flipped byte inside a chunk: nothing is published, and the error says where.
  const std::string damaged = recording() + ".damaged.mcap";
  std::filesystem::copy_file(recording(), damaged,
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(damaged) / 3));
    f.put('\x5a');
  }
  auto h = hubot::testing::Harness::from_graph(
      "graph: play\nclock: simulated\nexternal: [chatter]\ncomponents:\n"
      "  - {name: listener, type: test_listener}\n");
  auto& echo = h->probe<msg::PoseStamped>("echo");
  EXPECT_THAT(start_error("{input: " + damaged + "}"), HasSubstr("nothing replayed"));
  h->advance(10ms);
  EXPECT_TRUE(echo.empty());
}

}  // namespace

namespace {

/// A copy of the test recording with the payloads of some messages (by their place) edited.
std::string with_payloads(
    const std::map<std::size_t, std::function<void(std::vector<std::uint8_t>&)>>& edits) {
  return edited_copy("payloads",
                     [&](std::size_t i, hubot::bag::Message&, std::vector<std::uint8_t>& data) {
                       if (const auto e = edits.find(i); e != edits.end()) e->second(data);
                       return true;
                     });
}

TEST(Player, APayloadThatDoesNotDecodeIsNeitherPublishedNorSilentlyDropped) {
  // bag play published truncated payloads and a string length of 2^32 as they were.
  const std::string bad = with_payloads({
      {2, [](std::vector<std::uint8_t>& d) { d.resize(d.size() / 2); }},
      {5, [](std::vector<std::uint8_t>& d) { d.resize(6); }},
      {7, [](std::vector<std::uint8_t>& d) { std::fill(d.begin() + 4, d.end(), 0xFF); }},
  });
  std::uint64_t not_replayed = 0;
  const Replay r = replay("", "chatter", bad, &not_replayed);
  EXPECT_EQ(r.x.size(), 97u) << "the three that do not decode reach no reader";
  EXPECT_EQ(not_replayed, 3u);
  for (const double x : r.x) {
    EXPECT_NE(x, 0.003);
    EXPECT_NE(x, 0.006);
    EXPECT_NE(x, 0.008);
  }
  std::filesystem::remove(bad);
}

}  // namespace
