// The hubot command line on recordings: bag record, info, recover, export, migrate and play, run
// as a user runs them, and every refusal named.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/input.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "cli_support.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/runtime/testing/harness.hpp"

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

namespace {

/// Sequence numbers of every message in a recording (the file must be complete).
std::vector<std::uint32_t> sequences(const std::string& file) {
  std::vector<std::uint32_t> seq;
  hubot::bag::scan(
      file, {nullptr, nullptr, [&](const hubot::bag::Message& m) { seq.push_back(m.sequence); }});
  return seq;
}

TEST(CliBag, RecordFromAnotherProcessThenInfo) {
  const std::string d = domain(), out = temp_path(".mcap");
  Background graph("launch " + kGraphs +
                   "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
  const auto rec = run("bag record chatter -o " + out + " --duration 2 --domain " + d);
  EXPECT_EQ(rec.status, 0) << rec.out;
  EXPECT_THAT(
      rec.out,
      MatchesRegex(
          "(.|\n)*chatter \\| hubot::msg::PoseStamped \\| [0-9]+ \\| [0-9]+ \\| 0\n(.|\n)*"));
  const auto info = run("bag info " + out);
  EXPECT_EQ(info.status, 0) << info.out;
  EXPECT_THAT(info.out, HasSubstr("status:    complete"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      info.out, m, std::regex("chatter \\| hubot::msg::PoseStamped \\| ([0-9]+) \\| ([0-9.]+)")))
      << info.out;
  EXPECT_GT(std::stoi(m[1]), 100);
  EXPECT_NEAR(std::stod(m[2]), 200.0, 40.0);
  // What the talker sent while the recorder listened, every one of them.
  const auto seq = sequences(out);
  ASSERT_FALSE(seq.empty());
  for (std::size_t i = 1; i < seq.size(); ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << i;
}

TEST(CliBag, KilledRecorderLeavesAFileThatRecoverCompletes) {
  const std::string d = domain(), out = temp_path(".mcap"), fixed = temp_path(".mcap");
  Background graph("launch " + kGraphs +
                   "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
  Background rec("bag record -a -o " + out + " --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));  // flushes a chunk every second
  rec.kill_hard();
  const auto info = run("bag info " + out);
  EXPECT_EQ(info.status, 1) << info.out;
  EXPECT_THAT(info.out, HasSubstr("status:    DAMAGED: offset "));
  std::uint64_t readable = 0;
  const auto scan = hubot::bag::scan(
      out, {nullptr, nullptr, [&](const hubot::bag::Message&) { ++readable; }}, false);
  EXPECT_FALSE(scan.complete);
  EXPECT_GT(readable, 200u);  // at least two seconds of 200 Hz in complete chunks

  const auto r = run("bag recover " + out + " -o " + fixed);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("recovered " + std::to_string(readable) + " messages"));
  const auto info2 = run("bag info " + fixed);
  EXPECT_EQ(info2.status, 0) << info2.out;
  // Every message before the last complete chunk, in order, none missing.
  const auto seq = sequences(fixed);
  ASSERT_EQ(seq.size(), readable);
  for (std::size_t i = 1; i < seq.size(); ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << i;
}

TEST(CliBag, BadInputIsNamed) {
  auto r = run("bag record -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("give the topics to record, -a for all, or -e REGEX"));
  r = run("bag record -e '(' -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("'(' is not a regular expression"));
  r = run("bag record -a -o /nonexistent/dir/x.mcap --duration 0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot create /nonexistent/dir/x.mcap: No such file or directory"));
  r = run("bag info " + kGraphs + "/two_processes.yaml");
  EXPECT_EQ(r.status, 2) << "bad input";
  EXPECT_THAT(r.out, HasSubstr("offset 0: not an MCAP file"));
  r = run("bag info /nonexistent.mcap");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot open /nonexistent.mcap"));
  const std::string t = temp_path(".txt");
  std::ofstream(t) << "not a recording";
  r = run("bag recover " + t + " -o " + temp_path(".mcap"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("not an MCAP file"));
  // Every command that reads a recording: not there, a folder, not MCAP are bad input (2).
  for (const std::string command : {"recover", "migrate"}) {
    r = run("bag " + command + " /nonexistent.mcap -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr("/nonexistent.mcap: cannot read: No such file or directory"))
        << command;
    r = run("bag " + command + " " + kGraphs + " -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr(kGraphs + ": is a folder, not a file")) << command;
    r = run("bag " + command + " " + t + " -o " + temp_path(".mcap"));
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.out, HasSubstr("not an MCAP file (no MCAP magic at the start)")) << command;
  }
  // A topic nobody publishes: recorded as nothing, and said.
  r = run("bag record nobody_publishes -o " + temp_path(".mcap") + " --duration 0.5 --domain " +
          domain());
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("topic 'nobody_publishes' was never seen"));
}

}  // namespace

namespace {

/// Writes a generated demonstration as the rig records it: robot/measured_cp and
/// vision/landmarks at each sample time (log time = the sample's time).
/// `retime` gives a message of sample i another log time.
hubot::learning::Demonstration write_demo_recording(
    const std::string& path, std::uint64_t seed,
    const std::function<std::uint64_t(Eigen::Index, std::uint64_t)>& retime = nullptr) {
  using namespace hubot;
  learning::PegTransferOptions o;
  o.seed = seed;
  const learning::Demonstration d = learning::generate_peg_transfer(o).measured;
  bag::WriterOptions wo;
  bag::McapWriter w(path, wo);
  const char* types[2] = {"hubot::msg::RobotState", "hubot::msg::Landmarks"};
  const std::uint16_t robot = w.add_channel(
      w.add_schema(types[0], "omgidl", find_type(types[0])->idl), "robot/measured_cp", "cdr");
  const std::uint16_t marks = w.add_channel(
      w.add_schema(types[1], "omgidl", find_type(types[1])->idl), "vision/landmarks", "cdr");
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    YAML::Node r;
    for (int arm = 0; arm < 2; ++arm) {
      const auto x = d.robot.row(i).segment<8>(arm * learning::kArmDims);
      YAML::Node a;
      a["tip"]["position"]["x"] = x(0);
      a["tip"]["position"]["y"] = x(1);
      a["tip"]["position"]["z"] = x(2);
      a["tip"]["orientation"]["x"] = x(3);
      a["tip"]["orientation"]["y"] = x(4);
      a["tip"]["orientation"]["z"] = x(5);
      a["tip"]["orientation"]["w"] = x(6);
      a["grasp"] = x(7);
      r["arms"].push_back(a);
    }
    r["valid"] = true;
    YAML::Node l;
    for (int m = 0; m < 4; ++m) {
      YAML::Node item;
      item["id"] = m;
      item["position"]["x"] = d.vision(i, 3 * m);
      item["position"]["y"] = d.vision(i, 3 * m + 1);
      item["position"]["z"] = d.vision(i, 3 * m + 2);
      item["confidence"] = 1.0;
      l["items"].push_back(item);
    }
    auto t = static_cast<std::uint64_t>(std::llround(d.t(i) * 1e9)) + 1'000'000'000u;
    if (retime) t = retime(i, t);
    const auto rb = cdr::encode(type_library(), types[0], r),
               lb = cdr::encode(type_library(), types[1], l);
    w.write({robot, static_cast<std::uint32_t>(i + 1), t, t, rb});
    w.write({marks, static_cast<std::uint32_t>(i + 1), t, t, lb});
  }
  w.close();
  return d;
}

TEST(CliBag, ExportsTheDemonstrationOfARecordingAndLearnsFromRecordings) {
  const std::string rec = temp_path(".mcap"), csv = temp_path(".csv");
  const auto d = write_demo_recording(rec, 3);
  const auto r = run("bag export " + rec + " --demo " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  // Each 20 ms tick sees the state as it was just before it: sample k holds demonstration
  // sample k - 1, and the first tick (nothing seen yet) makes none.
  const auto back = hubot::learning::read_csv(csv, hubot::default_rig());
  ASSERT_EQ(back.size(), d.size() - 1);
  for (Eigen::Index i = 0; i < back.size(); ++i) {
    ASSERT_NEAR(back.t(i), 0.02 * static_cast<double>(i + 1), 1e-9) << i;
    ASSERT_LT((back.robot.row(i) - d.robot.row(i)).cwiseAbs().maxCoeff(), 1e-12) << i;
    ASSERT_LT((back.vision.row(i) - d.vision.row(i)).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
  // hubot learn takes recordings as they are.
  std::vector<std::string> recs = {rec};
  for (std::uint64_t s = 4; s <= 6; ++s) {
    recs.push_back(temp_path(".mcap"));
    write_demo_recording(recs.back(), s);
  }
  std::string args;
  for (const auto& f : recs) args += " " + f;
  const std::string model = temp_path(".yaml");
  const auto l = run("learn" + args + " -o " + model);
  EXPECT_EQ(l.status, 0) << l.out;
  EXPECT_THAT(l.out, HasSubstr("4 demonstrations -> " + model));
  // The CSV export: one file per topic, flattened names.
  const std::string dir = temp_path("_csv");
  const auto e = run("bag export " + rec + " --csv " + dir);
  ASSERT_EQ(e.status, 0) << e.out;
  std::ifstream f(dir + "/robot.measured_cp.csv");
  std::string header;
  std::getline(f, header);
  EXPECT_THAT(header, HasSubstr("log_time_ns,publish_time_ns,sequence,header.stamp.sec_s,header."
                                "stamp.nsec_ns,header.seq"));
  EXPECT_THAT(header, HasSubstr("arms[1].tip.orientation.w,arms[1].grasp_rad,run_level,valid"));
  // Bad input: a recording without the topics.
  const auto bad =
      run("bag export " + rec + " --demo " + temp_path(".csv") + " --robot-topic nope");
  EXPECT_EQ(bad.status, 2) << "bad input";
  EXPECT_THAT(
      bad.out,
      HasSubstr("no topic 'nope' in the recording (topics: robot/measured_cp, vision/landmarks)"));
}

TEST(CliBag, EveryReaderOfARecordingRefusesALogTimeThatJumpsAndNoneSpins) {
  // One message at log time 0 among 2026's: learn and the demo export once sampled through 56
  // years at 50 Hz, as bag play refused to.
  const std::string rec = temp_path(".mcap");
  write_demo_recording(rec, 3, [](Eigen::Index i, std::uint64_t t) {
    return i == 0 ? 0 : t + 1'798'000'000'000'000'000u;
  });
  for (const std::string& command : {"bag export " + rec + " --demo " + temp_path(".csv"),
                                     "learn " + rec + " -o " + temp_path(".yaml")}) {
    const auto r = run(command);
    EXPECT_EQ(r.status, 2) << command << "\n" << r.out;
    EXPECT_THAT(
        r.out,
        HasSubstr(rec + ": message 3 on 'robot/measured_cp': log time jumps forward from 0 to "))
        << command;
  }
  // Log times that end at the clock's last nanosecond: the 50 Hz ticks once wrapped to 0 and
  // went round again for ever. Now the demonstration ends there.
  const std::string late = temp_path(".mcap"), csv = temp_path(".csv");
  hubot::learning::PegTransferOptions o;
  o.seed = 3;
  const auto same = hubot::learning::generate_peg_transfer(o).measured;
  const auto last =
      static_cast<std::uint64_t>(std::llround(same.t(same.size() - 1) * 1e9)) + 1'000'000'000u;
  const auto d = write_demo_recording(
      late, 3, [&](Eigen::Index, std::uint64_t t) { return ~std::uint64_t{0} - (last - t); });
  const auto r = run("bag export " + late + " --demo " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_GT(hubot::learning::read_csv(csv, hubot::default_rig()).size(), d.size() / 2);
}

}  // namespace

namespace {

/// A CSV file of `bag export` as rows of cells, the header first.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name << " not among the columns";
  return static_cast<std::size_t>(it - header.begin());
}

TEST(CliBag, ARecordingOfAnOlderHubotDecodesByItsOwnSchemasAndMigrates) {
  // Recorded before the header stamp became {sec, nsec} (tests/data/README.md): its schemas say
  // uint64 stamp_ns. Read by this build's definitions, the same 8 bytes would be a wrong stamp.
  const std::string old = std::string(HUBOT_TEST_DATA) + "/recorded_before_time_stamps.mcap";
  const std::string before = temp_path("_csv"), after = temp_path("_csv"),
                    migrated = temp_path(".mcap");
  ASSERT_EQ(run("bag export " + old + " --csv " + before).status, 0);
  const auto a = read_csv(before + "/robot.measured_cp.csv");
  ASSERT_GT(a.size(), 200u);
  const std::size_t stamp = column(a[0], "header.stamp_ns"), log = column(a[0], "log_time_ns");
  for (std::size_t i = 1; i < a.size(); ++i)
    ASSERT_EQ(a[i][stamp], a[i][log]) << i;  // the simulated rig stamps at once

  // The player refuses it, naming the remedy: its bytes would reach readers as wrong stamps.
  const auto play = run("bag play " + old + " --domain " + domain());
  EXPECT_NE(play.status, 0) << play.out;
  EXPECT_THAT(play.out, HasSubstr("was recorded with an older definition of hubot::msg::"));
  EXPECT_THAT(play.out, HasSubstr("hubot bag migrate " + old + " -o NEW.mcap"));

  // Migrated: the same messages in this build's definitions, the stamp split, nothing else changed.
  const auto m = run("bag migrate " + old + " -o " + migrated);
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_THAT(m.out, ContainsRegex("1529 messages, 1529 brought to this build's definitions"));
  EXPECT_THAT(m.out, HasSubstr("hubot::msg::RobotState: 251"));
  ASSERT_EQ(run("bag export " + migrated + " --csv " + after).status, 0);
  const auto b = read_csv(after + "/robot.measured_cp.csv");
  ASSERT_EQ(b.size(), a.size());
  const std::size_t sec = column(b[0], "header.stamp.sec_s"),
                    nsec = column(b[0], "header.stamp.nsec_ns");
  std::vector<std::size_t> same(a[0].size());  // each old column's place among the new ones
  for (std::size_t c = 0; c < a[0].size(); ++c) same[c] = c == stamp ? 0 : column(b[0], a[0][c]);
  for (std::size_t i = 1; i < b.size(); ++i) {
    ASSERT_EQ(std::stoull(b[i][sec]) * 1000000000ULL + std::stoull(b[i][nsec]),
              std::stoull(a[i][stamp]))
        << i;
    for (std::size_t c = 0; c < a[0].size(); ++c) {
      if (c == stamp) continue;
      ASSERT_EQ(b[i][same[c]], a[i][c]) << a[0][c] << " row " << i;
    }
  }
  const auto info = run("bag info " + migrated);
  EXPECT_THAT(info.out, HasSubstr("metadata 'hubot.graph'")) << "the recording's metadata is kept";
  // What is already current is copied as it is.
  const auto again = run("bag migrate " + migrated + " -o " + temp_path(".mcap"));
  EXPECT_THAT(again.out, HasSubstr("1529 messages, 0 brought to this build's definitions"))
      << again.out;
  // And the migrated recording plays.
  const auto replay = run("bag play " + migrated + " --domain " + domain());
  EXPECT_EQ(replay.status, 0) << replay.out;
}

TEST(CliBag, PlayReplaysARecordingOntoTheDomain) {
  const std::string d = domain(), rec = temp_path(".mcap");
  {
    Background graph("launch " + kGraphs +
                     "/two_processes.yaml --only talker --duration 20 --arg TEST_DOMAIN=" + d);
    ASSERT_EQ(run("bag record chatter -o " + rec + " --duration 1.5 --domain " + d).status, 0);
  }
  Background echo(
      "topic echo replayed --type hubot::msg::PoseStamped --count 20 --timeout 20 --domain " + d);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Looping, so that the echo hears it whatever discovery takes; stopped by the test.
  Background play("bag play " + rec + " --loop --remap chatter:=replayed --domain " + d);
  EXPECT_EQ(echo.wait(), 0) << echo.output();
  EXPECT_THAT(echo.output(), HasSubstr("position:"));
  EXPECT_EQ(play.stop(), 0) << play.output();
  const auto bad = run("bag play /nonexistent.mcap");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("cannot open /nonexistent.mcap"));
}

}  // namespace

namespace {

TEST(CliBag, ExportSkipsAndNamesMessagesThatDoNotDecodeAndExportsTheRest) {
  // Once: a truncated payload gave an error without its topic, and one bad boolean byte made
  // `bag export --csv` write nothing for every topic.
  const std::string file = temp_path("_bad_payloads.mcap");
  {
    hubot::bag::McapWriter w(file);
    const auto* pedals = hubot::find_type("hubot::msg::Pedals");
    const auto* state = hubot::find_type("hubot::msg::RobotState");
    const auto cp =
        w.add_channel(w.add_schema(pedals->name, "omgidl", pedals->idl), "console/pedals", "cdr");
    const auto cs =
        w.add_channel(w.add_schema(state->name, "omgidl", state->idl), "robot/measured_cp", "cdr");
    YAML::Node p = hubot::cdr::zero_value(hubot::type_library(), pedals->name);
    p["engage"] = true;
    const auto good = hubot::cdr::encode(hubot::type_library(), pedals->name, p);
    auto bad_bool = good;
    bad_bool[good.size() - 4] = 7;  // the engage byte: neither 0 nor 1
    const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + 6);
    const auto robot =
        hubot::cdr::encode(hubot::type_library(), state->name,
                           hubot::cdr::zero_value(hubot::type_library(), state->name));
    std::uint32_t seq = 0;
    const std::vector<const std::vector<std::uint8_t>*> payloads = {&good, &bad_bool, &truncated,
                                                                    &good};
    for (const auto* payload : payloads) {
      hubot::bag::Message m;
      m.channel_id = cp;
      m.sequence = ++seq;
      m.log_time = m.publish_time = 1000 * seq;
      m.data = *payload;
      w.write(m);
      m.channel_id = cs;
      m.data = robot;
      w.write(m);
    }
    w.close();
  }
  const std::string dir = temp_path("_export");
  const auto r = run("bag export " + file + " --csv " + dir);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("console/pedals at log time 2000 ns: "));
  EXPECT_THAT(r.out, HasSubstr("boolean byte 7 is neither 0 nor 1"));
  EXPECT_THAT(r.out, HasSubstr("console/pedals at log time 3000 ns: "));
  EXPECT_THAT(r.out, HasSubstr("2 message(s) could not be decoded and were skipped"));
  EXPECT_THAT(r.out, HasSubstr("console/pedals: 2 rows"));
  EXPECT_THAT(r.out, HasSubstr("robot/measured_cp: 4 rows"));
}

TEST(CliBag, ExportGivesAnImageAsItsSize) {
  // The export's table holds no image bytes: `data.size`, and every other field spelt out.
  const std::string file = temp_path("_images.mcap");
  const auto* type = hubot::find_type("hubot::msg::CompressedImage");
  {
    hubot::bag::McapWriter w(file);
    const auto ch = w.add_channel(w.add_schema(type->name, "omgidl", type->idl),
                                  "vision/overlay/compressed", "cdr");
    YAML::Node image = hubot::cdr::zero_value(hubot::type_library(), type->name);
    image["format"] = "jpeg";
    image["header"]["frame_id"] = "camera_left";
    for (std::uint32_t i = 1; i <= 20; ++i) {
      image["data"] = YAML::Node(YAML::NodeType::Sequence);
      for (std::uint32_t b = 0; b < 5000 + i; ++b) image["data"].push_back(b % 251);
      hubot::bag::Message m;
      m.channel_id = ch;
      m.sequence = i;
      m.log_time = m.publish_time = 1000 * i;
      m.data = hubot::cdr::encode(hubot::type_library(), type->name, image);
      w.write(m);
    }
    w.close();
  }
  const std::string dir = temp_path("_export");
  ASSERT_EQ(run("bag export " + file + " --csv " + dir).status, 0);
  const auto rows = read_csv(dir + "/vision.overlay.compressed.csv");
  ASSERT_EQ(rows.size(), 21u);
  const std::size_t size = column(rows[0], "data.size"), format = column(rows[0], "format");
  EXPECT_EQ(rows[0].size(), 3u + 4u + 1u + 1u)
      << "times, sequence; header (stamp.sec, stamp.nsec, seq, frame_id); format; data.size";
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][size], std::to_string(5000 + i));
    EXPECT_EQ(rows[i][format], "jpeg");
  }
}

}  // namespace
