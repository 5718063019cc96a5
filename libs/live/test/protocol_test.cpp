// The Foxglove WebSocket protocol's messages and one client's session, without a socket.
#include "hubot/live/protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

using hubot::live::Channel;
using hubot::live::Parameter;
using hubot::live::Session;
using nlohmann::json;
using ::testing::HasSubstr;

std::uint64_t le(const std::string& s, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

TEST(LiveProtocol, TheServersMessagesAreThoseOfTheSpecification) {
  const json info = json::parse(
      hubot::live::server_info("hubot rig", {"time", "parameters"}, {{"graph", "rig"}}, "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json({"time", "parameters"}));
  EXPECT_EQ(info["metadata"]["graph"], "rig");
  EXPECT_EQ(info["sessionId"], "42");
  const json ad = json::parse(hubot::live::advertise(
      {{3, "robot/measured_cp", "cdr", "hubot::msg::RobotState", "struct X {};", "omgidl"}}));
  EXPECT_EQ(ad["op"], "advertise");
  ASSERT_EQ(ad["channels"].size(), 1u);
  EXPECT_EQ(ad["channels"][0]["id"], 3);
  EXPECT_EQ(ad["channels"][0]["topic"], "robot/measured_cp");
  EXPECT_EQ(ad["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(ad["channels"][0]["schemaName"], "hubot::msg::RobotState");
  EXPECT_EQ(ad["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(json::parse(hubot::live::unadvertise({3, 4}))["channelIds"], json({3, 4}));
  const json st = json::parse(hubot::live::status(hubot::live::StatusLevel::kWarning, "slow"));
  EXPECT_EQ(st["level"], 1);
  EXPECT_EQ(st["message"], "slow");
  const json pv = json::parse(hubot::live::parameter_values(
      {{"arbiter.window", 0.05}, {"arbiter.mode", std::string("x")}}, "r1"));
  EXPECT_EQ(pv["id"], "r1");
  EXPECT_EQ(pv["parameters"][0]["name"], "arbiter.window");
  EXPECT_EQ(pv["parameters"][0]["value"], 0.05);
  EXPECT_EQ(pv["parameters"][0]["type"], "float64");
  EXPECT_FALSE(pv["parameters"][1].contains("type"));
}

TEST(LiveProtocol, BinaryFramesAreLittleEndianWithTheirOpcode) {
  std::string frame;
  const std::uint8_t payload[] = {0, 1, 0, 0, 0xaa, 0xbb};
  hubot::live::message_data(0x01020304u, 0x1122334455667788ull, payload, sizeof payload, frame);
  ASSERT_EQ(frame.size(), 13u + sizeof payload);
  EXPECT_EQ(frame[0], 0x01);
  EXPECT_EQ(le(frame, 1, 4), 0x01020304u);
  EXPECT_EQ(le(frame, 5, 8), 0x1122334455667788ull);
  EXPECT_EQ(static_cast<unsigned char>(frame[17]), 0xaa);
  hubot::live::time_data(1797499862123456789ull, frame);
  ASSERT_EQ(frame.size(), 9u);
  EXPECT_EQ(frame[0], 0x02);
  EXPECT_EQ(le(frame, 1, 8), 1797499862123456789ull);
}

TEST(LiveProtocol, ASessionSubscribesUnsubscribesAndNamesWhatItRefuses) {
  const std::vector<Channel> channels = {{1, "a", "cdr", "T", "", "omgidl"},
                                         {2, "b", "cdr", "T", "", "omgidl"}};
  const std::vector<Parameter> params = {{"arbiter.window", 0.05}, {"masters.max_force", 3.0}};
  Session s(&channels, &params);
  EXPECT_TRUE(s.handle(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})").empty());
  EXPECT_EQ(s.subscription_of(1), 7u);
  EXPECT_FALSE(s.subscription_of(2));
  auto replies = s.handle(
      R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2},{"id":8,"channelId":9},{"id":-1}]})");
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_THAT(replies[0], HasSubstr("subscription id 7 is in use"));
  EXPECT_THAT(replies[1], HasSubstr("no channel 9"));
  EXPECT_THAT(replies[2], HasSubstr("needs an unsigned 'id' and 'channelId'"));
  EXPECT_TRUE(s.handle(R"({"op":"unsubscribe","subscriptionIds":[7]})").empty());
  EXPECT_FALSE(s.subscription_of(1));
  EXPECT_THAT(s.handle(R"({"op":"unsubscribe","subscriptionIds":[7]})").front(),
              HasSubstr("no subscription 7"));
  // Parameters: read out, all or by name; a set is refused with the reason.
  const json all =
      json::parse(s.handle(R"({"op":"getParameters","parameterNames":[],"id":"q"})").front());
  EXPECT_EQ(all["parameters"].size(), 2u);
  EXPECT_EQ(all["id"], "q");
  const json one = json::parse(
      s.handle(R"({"op":"getParameters","parameterNames":["masters.max_force"]})").front());
  ASSERT_EQ(one["parameters"].size(), 1u);
  EXPECT_EQ(one["parameters"][0]["value"], 3.0);
  EXPECT_THAT(
      s.handle(R"({"op":"setParameters","parameters":[{"name":"masters.max_force","value":30}]})")
          .front(),
      HasSubstr("read-only"));
  // Garbage never throws: each gets a status naming what is wrong.
  for (const char* bad : {"not json", "[1,2]", R"({"op":3})", R"({"op":"subscribe"})",
                          R"({"op":"unsubscribe","subscriptionIds":5})", R"({"op":"fly"})"}) {
    const auto r = s.handle(bad);
    ASSERT_EQ(r.size(), 1u) << bad;
    EXPECT_EQ(json::parse(r.front())["op"], "status") << bad;
  }
  const std::uint8_t bytes[] = {1, 2, 3};
  EXPECT_THAT(s.handle_binary(bytes, sizeof bytes).front(), HasSubstr("no binary messages"));
}

TEST(LiveProtocol, ASlowClientLosesSamplesAndTheyAreCounted) {
  const std::vector<Channel> channels;
  const std::vector<Parameter> params;
  Session s(&channels, &params);
  EXPECT_TRUE(s.admit(0, 1000));
  EXPECT_TRUE(s.admit(1000, 1000));
  EXPECT_FALSE(s.admit(1001, 1000));
  EXPECT_FALSE(s.admit(50000, 1000));
  EXPECT_EQ(s.sent(), 2u);
  EXPECT_EQ(s.dropped(), 2u);
}

}  // namespace
