// The live view through the hubot application, read by Foxglove's own client: `hubot view` on
// a domain, a publisher of known values, and the official @foxglove/ws-protocol client decoding
// with the official OMG IDL decoder (@foxglove/omgidl-serialization).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.hpp"
#include "hubot/testing/harness.hpp"

namespace {

using ::testing::HasSubstr;
using nlohmann::json;

/// The official client: connects, subscribes to `topic`, prints what it decoded (watch.mjs).
json watch(int port, const std::string& topic, int count, const std::string& extra = "") {
  const std::string cmd = "timeout 60 node " HUBOT_FOXGLOVE_CLIENT " ws://127.0.0.1:" + std::to_string(port) + " " + topic +
                          " " + std::to_string(count) + " " + extra + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  pclose(p);
  const json j = json::parse(out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out;
  return j.is_discarded() ? json::object() : j;
}

TEST(LiveView, TheOfficialClientDecodesWhatAPublisherSends) {
  const int domain = hubot::testing::isolated_domain();
  const int port = 21000 + domain;
  const std::string d = std::to_string(domain);
  Background view("view --domain " + d + " --port " + std::to_string(port) + " --duration 40");
  Background pub("topic pub robot/measured_cp RobotState '{header: {frame_id: raven_base}, arms: [{tip: {position: {x: 0.01, "
                 "y: 0.02, z: -0.03}, orientation: {w: 1}}, grasp: 0.5}, {tip: {position: {x: 0.04, y: -0.05, z: -0.06}, "
                 "orientation: {w: 1}}, grasp: 0.25}], valid: true}' --rate 50 --count 1500 --domain " + d);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the view discovers the topic
  const json got = watch(port, "robot/measured_cp", 5);
  ASSERT_TRUE(got.contains("server")) << got.dump();
  EXPECT_THAT(got["server"]["capabilities"].dump(), HasSubstr("time"));
  bool advertised = false;
  for (const auto& c : got["channels"])
    if (c["topic"] == "robot/measured_cp") {
      advertised = true;
      EXPECT_EQ(c["encoding"], "cdr");
      EXPECT_EQ(c["schemaEncoding"], "omgidl");
      EXPECT_EQ(c["schemaName"], "hubot::msg::RobotState");
    }
  EXPECT_TRUE(advertised) << got.dump();
  ASSERT_EQ(got["messages"].size(), 5u) << got.dump();
  for (const auto& m : got["messages"]) {
    const json& v = m["value"];
    EXPECT_EQ(v["header"]["frame_id"], "raven_base");
    EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["x"].get<double>(), 0.01);
    EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["z"].get<double>(), -0.03);
    EXPECT_DOUBLE_EQ(v["arms"][1]["tip"]["position"]["y"].get<double>(), -0.05);
    EXPECT_DOUBLE_EQ(v["arms"][1]["grasp"].get<double>(), 0.25);
    EXPECT_EQ(v["valid"], true);
  }
}

}  // namespace
