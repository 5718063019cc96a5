// Hubot's MCAP files in the official TypeScript reader (@mcap/core, with CRC checks) and
// decoder (@foxglove/omgidl-serialization, from the file's own omgidl schemas): every message
// decodes to the values Hubot encoded, with every compression.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "hubot/bag/mcap.hpp"
#include "hubot/core/testing/scratch.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"

namespace {

using namespace hubot;

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[65536];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  if (status != 0) ADD_FAILURE() << cmd << " exited with " << status << "\n" << out.substr(0, 2000);
  return out;
}

/// Every field of `expected` is in `actual` with the same value (numbers to 1e-6 relative:
/// float fields pass through single precision).
void expect_subset(const YAML::Node& expected, const YAML::Node& actual, const std::string& path) {
  ASSERT_TRUE(actual.IsDefined()) << path << " missing";
  if (expected.IsMap()) {
    ASSERT_TRUE(actual.IsMap()) << path;
    for (const auto& kv : expected) {
      const std::string key = kv.first.as<std::string>();
      expect_subset(kv.second, actual[key], path + "." + key);
    }
  } else if (expected.IsSequence()) {
    ASSERT_TRUE(actual.IsSequence()) << path;
    ASSERT_EQ(expected.size(), actual.size()) << path;
    for (std::size_t i = 0; i < expected.size(); ++i)
      expect_subset(expected[i], actual[i], path + "[" + std::to_string(i) + "]");
  } else {
    const std::string e = expected.as<std::string>(), a = actual.as<std::string>();
    double x = 0, y = 0;
    if (YAML::convert<double>::decode(expected, x) && YAML::convert<double>::decode(actual, y) &&
        e != "true" && e != "false")
      EXPECT_LE(std::abs(x - y), 1e-6 * std::max(1.0, std::abs(x)))
          << path << ": " << e << " vs " << a;
    else
      EXPECT_EQ(e, a) << path;
  }
}

struct Sample {
  std::string topic, type, yaml;
};

const std::vector<Sample>& samples() {
  static const std::vector<Sample> s = {
      {"robot/measured_cp", "hubot::msg::RobotState",
       "{header: {stamp: {sec: 1765700000, nsec: 123456789}, seq: 7, frame_id: raven}, arms: ["
       "{tip: {position: {x: 0.01, y: -0.02, z: 0.3}, orientation: {x: 0, y: 0, z: "
       "0.7071067811865476, w: 0.7071067811865476}}, grasp: 0.25},"
       "{tip: {position: {x: -0.05, y: 0.02, z: 0.31}, orientation: {x: 1, y: 0, z: 0, w: 0}}, "
       "grasp: -0.1}],"
       " run_level: RUN_LEVEL_PEDAL_DOWN, valid: true}"},
      {"vision/landmarks", "hubot::msg::Landmarks",
       "{header: {stamp: {sec: 0, nsec: 42}, seq: 1, frame_id: camera}, items: ["
       "{id: 0, position: {x: 0.1, y: 0.2, z: 0.3}, confidence: 0.5},"
       "{id: 3, position: {x: -1.5e-3, y: 2.25, z: 1e-9}, confidence: 1}]}"},
      {"master/pedals", "hubot::msg::Pedals",
       "{engage: true, takeover: false, collaborate: true, step_back: false}"},
      {"vision/stereo", "hubot::msg::StereoImage",
       "{header: {stamp: {sec: 5, nsec: 0}, seq: 2, frame_id: endoscope}, left: {width: 2, height: "
       "1, encoding: bgr8, step: 6,"
       " data: [1, 2, 3, 250, 251, 252]}, right: {width: 1, height: 1, encoding: mono8, step: 1, "
       "data: [9]}}"},
  };
  return s;
}

class OfficialReader : public ::testing::TestWithParam<bag::Compression> {};

TEST_P(OfficialReader, DecodesEveryMessageHubotWrote) {
  const std::string path =
      (hubot::testing::scratch_dir() / ("hubot_official_" + std::to_string(getpid()) + ".mcap"))
          .string();
  const auto& lib = type_library();
  std::vector<YAML::Node> sent;
  {
    bag::WriterOptions o;
    o.compression = GetParam();
    o.chunk_size = 512;  // several chunks
    bag::McapWriter w(path, o);
    std::map<std::string, std::uint16_t> schema;
    std::vector<std::uint16_t> channel;
    for (const auto& s : samples()) {
      if (!schema.count(s.type))
        schema[s.type] = w.add_schema(s.type, "omgidl", find_type(s.type)->idl);
      channel.push_back(w.add_channel(schema[s.type], s.topic, "cdr", {{"qos_profile", "sensor"}}));
    }
    w.add_metadata("hubot", {{"version", "test"}});
    for (std::uint32_t round = 0; round < 20; ++round)
      for (std::size_t i = 0; i < samples().size(); ++i) {
        const auto& s = samples()[i];
        YAML::Node v = YAML::Load(s.yaml);
        if (v["header"]) v["header"]["seq"] = round + 1;
        const auto payload = cdr::encode(lib, s.type, v);
        w.write({channel[i], round + 1, 1000u * round + i, 1000u * round, payload});
        sent.push_back(v);
      }
    w.close();
  }
  const YAML::Node out = YAML::Load(run("node " HUBOT_MCAP_READER_SCRIPT " " + path));
  ASSERT_TRUE(out["messages"].IsSequence());
  ASSERT_EQ(out["messages"].size(), sent.size());
  EXPECT_EQ(out["stream_messages"].as<std::size_t>(), sent.size());
  EXPECT_EQ(out["statistics"]["messageCount"].as<std::size_t>(), sent.size());
  EXPECT_EQ(out["statistics"]["channelCount"].as<int>(), 4);
  EXPECT_EQ(out["channels"][0]["metadata"]["qos_profile"].as<std::string>(), "sensor");
  EXPECT_EQ(out["metadata"][0]["name"].as<std::string>(), "hubot");
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const auto& m = out["messages"][i];
    const auto& s = samples()[i % samples().size()];
    SCOPED_TRACE("message " + std::to_string(i) + " on " + s.topic);
    EXPECT_EQ(m["topic"].as<std::string>(), s.topic);
    EXPECT_EQ(m["schema"].as<std::string>(), s.type);
    EXPECT_EQ(m["sequence"].as<std::uint32_t>(), i / samples().size() + 1);
    EXPECT_EQ(m["log_time"].as<std::uint64_t>(),
              1000u * (i / samples().size()) + i % samples().size());
    YAML::Node expected = YAML::Clone(sent[i]);
    if (s.type == "hubot::msg::RobotState") {
      // Enumerators decode to their values.
      EXPECT_EQ(m["value"]["run_level"].as<int>(), 3);
      expected.remove("run_level");
    }
    expect_subset(expected, m["value"], "value");
    // What Foxglove's and Lichtblick's "header stamp" time mode reads: header.stamp.sec and .nsec.
    if (sent[i]["header"]) {
      const YAML::Node stamp = m["value"]["header"]["stamp"];
      EXPECT_TRUE(stamp["sec"] && stamp["nsec"]) << YAML::Dump(m["value"]["header"]);
      EXPECT_EQ(stamp["sec"].as<std::uint64_t>() * 1000000000u + stamp["nsec"].as<std::uint64_t>(),
                sent[i]["header"]["stamp"]["sec"].as<std::uint64_t>() * 1000000000u +
                    sent[i]["header"]["stamp"]["nsec"].as<std::uint64_t>());
    }
  }
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Compressions, OfficialReader,
                         ::testing::Values(bag::Compression::kNone, bag::Compression::kZstd,
                                           bag::Compression::kLz4),
                         [](const auto& p) {
                           const auto n = bag::compression_name(p.param);
                           return n.empty() ? std::string("none") : std::string(n);
                         });

}  // namespace
