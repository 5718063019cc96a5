// The type-driven CDR codec against the code fastddsgen generates: same bytes both ways.
#include "hubot/idl/cdr.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <limits>
#include <memory>

#include "hubot/idl/msgs.hpp"

using namespace hubot;
using ::testing::HasSubstr;

namespace {

template <class T>
std::vector<std::uint8_t> generated_bytes(const T& sample) {
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(
      find_type(type_name_of<T>)->create_support());
  auto* data = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support->getSerializedSizeProvider(data)());
  EXPECT_TRUE(support->serialize(data, &payload));
  return {payload.data, payload.data + payload.length};
}

template <class T>
T generated_from(const std::vector<std::uint8_t>& bytes) {
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(
      find_type(type_name_of<T>)->create_support());
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  T out;
  EXPECT_TRUE(support->deserialize(&payload, &out));
  return out;
}

template <class T>
YAML::Node decode(const std::vector<std::uint8_t>& b) {
  return cdr::decode(type_library(), type_name_of<T>, b.data(), b.size());
}

msg::RobotState robot_state() {
  msg::RobotState s;
  set_stamp(s.header(), 1234567890123ULL);
  s.header().seq(7);
  s.header().frame_id("raven_gold");
  s.arms()[0].tip().position().x(0.01);
  s.arms()[0].tip().position().y(-0.02);
  s.arms()[0].tip().orientation().w(1.0);
  s.arms()[1].grasp(0.75);
  s.run_level(msg::RUN_LEVEL_PEDAL_DOWN);
  s.valid(true);
  return s;
}

TEST(Cdr, DecodesWhatFastddsgenWrites) {
  const auto v = decode<msg::RobotState>(generated_bytes(robot_state()));
  EXPECT_EQ(v["header"]["stamp"]["sec"].as<std::uint32_t>(), 1234u);
  EXPECT_EQ(v["header"]["stamp"]["nsec"].as<std::uint32_t>(), 567890123u);
  EXPECT_EQ(v["header"]["seq"].as<int>(), 7);
  EXPECT_EQ(v["header"]["frame_id"].as<std::string>(), "raven_gold");
  EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["x"].as<double>(), 0.01);
  EXPECT_DOUBLE_EQ(v["arms"][0]["tip"]["position"]["y"].as<double>(), -0.02);
  EXPECT_DOUBLE_EQ(v["arms"][1]["grasp"].as<double>(), 0.75);
  EXPECT_EQ(v["run_level"].as<std::string>(), "RUN_LEVEL_PEDAL_DOWN");
  EXPECT_TRUE(v["valid"].as<bool>());
}

TEST(Cdr, EncodesExactlyTheBytesFastddsgenWrites) {
  const auto s = robot_state();
  const auto expected = generated_bytes(s);
  const auto v = decode<msg::RobotState>(expected);
  EXPECT_EQ(cdr::encode(type_library(), "hubot::msg::RobotState", v), expected);
}

TEST(Cdr, RoundTripsSequencesArraysStringsAndEnums) {
  msg::GuidingPath path;
  path.header().frame_id("lm2");
  for (int arm = 0; arm < 2; ++arm)
    for (int i = 0; i < 3; ++i) {
      msg::PathPoint p;
      p.t(0.02 * i);
      p.position().x(0.1 * i + arm);
      p.grasp(0.3);
      p.surgeme(static_cast<std::uint32_t>(i));
      p.label(i == 1 ? msg::LABEL_AUTOMATED : msg::LABEL_MANUAL);
      p.position_covariance()[4] = 1e-6 * (i + 1);
      path.arms()[static_cast<std::size_t>(arm)].points().push_back(p);
    }
  const auto bytes = generated_bytes(path);
  const auto v = decode<msg::GuidingPath>(bytes);
  EXPECT_EQ(v["arms"][1]["points"].size(), 3u);
  EXPECT_EQ(v["arms"][1]["points"][1]["label"].as<std::string>(), "LABEL_AUTOMATED");
  EXPECT_EQ(cdr::encode(type_library(), "hubot::msg::GuidingPath", v), bytes);

  msg::StereoImage img;
  img.left().width(2);
  img.left().height(1);
  img.left().encoding("mono8");
  img.left().data({1, 2});
  img.right().data({255});
  const auto ib = generated_bytes(img);
  const auto iv = decode<msg::StereoImage>(ib);
  EXPECT_EQ(iv["left"]["data"][1].as<int>(), 2);
  EXPECT_EQ(iv["right"]["encoding"].as<std::string>(), "");
  EXPECT_EQ(cdr::encode(type_library(), "hubot::msg::StereoImage", iv), ib);
}

TEST(Cdr, YamlBecomesTheGeneratedObject) {
  const auto bytes = cdr::encode(type_library(), "hubot::msg::ArbiterState",
                                 YAML::Load("{mode: MODE_AUTOMATED, reason: pedal, "
                                            "arms: [{path_index: 4}, {target: {x: 0.5}}]}"));
  const auto a = generated_from<msg::ArbiterState>(bytes);
  EXPECT_EQ(a.mode(), msg::MODE_AUTOMATED);
  EXPECT_EQ(a.reason(), "pedal");
  EXPECT_EQ(a.arms()[0].path_index(), 4u);
  EXPECT_DOUBLE_EQ(a.arms()[1].target().x(), 0.5);
  EXPECT_EQ(a.header().frame_id(), "");  // missing fields are zero
}

TEST(Cdr, NonFiniteDoublesSurvive) {
  auto s = robot_state();
  s.arms()[0].tip().position().z(std::numeric_limits<double>::quiet_NaN());
  s.arms()[1].tip().position().z(-std::numeric_limits<double>::infinity());
  const auto v = decode<msg::RobotState>(generated_bytes(s));
  EXPECT_EQ(v["arms"][0]["tip"]["position"]["z"].as<std::string>(), ".nan");
  EXPECT_EQ(v["arms"][1]["tip"]["position"]["z"].as<std::string>(), "-.inf");
  const auto back =
      generated_from<msg::RobotState>(cdr::encode(type_library(), "hubot::msg::RobotState", v));
  EXPECT_TRUE(std::isnan(back.arms()[0].tip().position().z()));
  EXPECT_TRUE(std::isinf(back.arms()[1].tip().position().z()));
}

TEST(Cdr, TruncatedPayloadNamesOffsetAndField) {
  auto bytes = generated_bytes(robot_state());
  bytes.resize(40);  // inside arms[0].tip.position.x (bytes 36..43)
  try {
    decode<msg::RobotState>(bytes);
    FAIL() << "no error";
  } catch (const cdr::CodecError& e) {
    EXPECT_THAT(e.what(), HasSubstr("hubot::msg::RobotState: payload ends after 40 bytes"));
    EXPECT_THAT(e.what(), HasSubstr("field 'arms[0].tip.position.x'"));
    EXPECT_THAT(e.what(), HasSubstr("at offset"));
  }
  // Every truncation point is an error, never a crash.
  const auto full = generated_bytes(robot_state());
  for (std::size_t n = 0; n < full.size(); ++n) {
    std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<long>(n));
    EXPECT_THROW(decode<msg::RobotState>(cut), cdr::CodecError) << n;
  }
}

TEST(Cdr, GarbageIsRejected) {
  // A valid empty Landmarks whose sequence length claims 2^31 - 1 elements.
  auto b = cdr::encode(type_library(), "hubot::msg::Landmarks", YAML::Node());
  b[b.size() - 4] = 0xff;
  b[b.size() - 3] = 0xff;
  b[b.size() - 2] = 0xff;
  b[b.size() - 1] = 0x7f;
  EXPECT_THAT(
      [&] {
        try {
          decode<msg::Landmarks>(b);
        } catch (const cdr::CodecError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("exceeds the"));
  std::vector<std::uint8_t> pl = {0x00, 0x03, 0x00, 0x00};
  EXPECT_THAT(
      [&] {
        try {
          decode<msg::Pedals>(pl);
        } catch (const cdr::CodecError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("unsupported encapsulation 0x0003 at offset 0"));
}

TEST(Cdr, EncodingErrorsNameTheField) {
  auto err = [](const std::string& type, const std::string& yaml) {
    try {
      cdr::encode(type_library(), type, YAML::Load(yaml));
    } catch (const cdr::CodecError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(err("hubot::msg::Pedals", "{takeover: maybe}"),
            "hubot::msg::Pedals: 'maybe' is not a boolean (true or false) (field 'takeover')");
  EXPECT_EQ(err("hubot::msg::Pedals", "{takover: true}"),
            "hubot::msg::Pedals: unknown field 'takover' of hubot::msg::Pedals (field 'takover')");
  EXPECT_EQ(err("hubot::msg::ArbiterState", "{mode: MODE_FAST}"),
            "hubot::msg::ArbiterState: 'MODE_FAST' is not an enumerator of "
            "hubot::msg::CollaborationMode (MODE_FULLY_MANUAL, MODE_HAPTIC_GUIDANCE, "
            "MODE_AUTOMATED) (field 'mode')");
  EXPECT_THAT(err("hubot::msg::MessageHeader", "{seq: -1}"), HasSubstr("out of range"));
  EXPECT_THAT(err("hubot::msg::HapticForce", "{force: [{x: 1}]}"),
              HasSubstr("expected a list of exactly 2 elements (field 'force')"));
  EXPECT_THAT(err("hubot::msg::Vector3", "{x: one}"),
              HasSubstr("'one' is not a number (field 'x')"));
}

TEST(Cdr, ZeroValueListsEveryField) {
  const auto v = cdr::zero_value(type_library(), "hubot::msg::Pedals");
  for (const char* f : {"header", "engage", "takeover", "collaborate", "step_back"})
    EXPECT_TRUE(v[f]) << f;
}

}  // namespace

namespace {

// Every kind of element a long sequence may have, each followed by a field of another
// alignment: a skipped sequence must leave the reader exactly where the full decode does.
constexpr const char* kBlobs = R"(
module t {
  enum Side { LEFT, RIGHT };
  struct Blobs {
    uint8 before;
    sequence<double> samples;
    uint8 mark1;
    sequence<string> names;
    uint16 mark2;
    sequence<octet> jpeg;
    uint8 mark3;
    sequence<Side> sides;
    sequence<uint8> short_one;
    double after;
  };
};
)";

YAML::Node blobs(std::size_t n) {
  YAML::Node v;
  v["before"] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    v["samples"].push_back(0.5 * static_cast<double>(i));
    v["names"].push_back(std::string(i % 5, 'x'));
    v["jpeg"].push_back(static_cast<unsigned>(i % 256));
    v["sides"].push_back(i % 2 ? "RIGHT" : "LEFT");
  }
  v["mark1"] = 2;
  v["mark2"] = 3;
  v["mark3"] = 4;
  v["short_one"].push_back(9);
  v["after"] = 2.25;
  return v;
}

}  // namespace

TEST(Cdr, LongSequencesOfPrimitivesCanBeSkippedAsTheirSize) {
  idl::Library lib;
  lib.parse(kBlobs, "blobs.idl");
  const auto bytes = cdr::encode(lib, "t::Blobs", blobs(1000));
  const auto full = cdr::decode(lib, "t::Blobs", bytes.data(), bytes.size());
  ASSERT_EQ(full["jpeg"].size(), 1000u);
  const auto summary =
      cdr::decode(lib, "t::Blobs", bytes.data(), bytes.size(), {.longest_sequence = 16});
  for (const char* field : {"samples", "names", "jpeg", "sides"}) {
    ASSERT_TRUE(summary[field].IsMap()) << field;
    EXPECT_EQ(summary[field]["size"].as<std::size_t>(), 1000u) << field;
  }
  EXPECT_TRUE(summary["short_one"].IsSequence()) << "a sequence within the limit is spelt out";
  for (const char* field : {"before", "mark1", "mark2", "mark3", "after"})
    EXPECT_EQ(summary[field].as<std::string>(), full[field].as<std::string>()) << field;

  // A short payload is still an error, named as before, at every cut.
  for (std::size_t n = 4; n < bytes.size(); n += 97) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(n));
    EXPECT_THROW(cdr::decode(lib, "t::Blobs", cut.data(), cut.size(), {.longest_sequence = 16}),
                 cdr::CodecError)
        << n;
  }
}

namespace {

/// The tree's leaves in order, named by their paths: what decode_fields() must give.
void leaves(const YAML::Node& v, const std::string& name, cdr::Fields& out) {
  if (v.IsMap()) {
    for (const auto& kv : v)
      leaves(kv.second,
             name.empty() ? kv.first.as<std::string>() : name + "." + kv.first.as<std::string>(),
             out);
  } else if (v.IsSequence()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      leaves(v[i], name + "[" + std::to_string(i) + "]", out);
  } else {
    out.emplace_back(name, v.as<std::string>());
  }
}

void expect_fields_as_tree(const idl::Library& lib, const std::string& type,
                           const std::vector<std::uint8_t>& bytes,
                           const cdr::DecodeOptions& options = {}) {
  cdr::Fields tree, flat = {{"left", "over"}};
  leaves(cdr::decode(lib, type, bytes.data(), bytes.size(), options), "", tree);
  cdr::decode_fields(lib, type, bytes.data(), bytes.size(), flat, options);
  EXPECT_EQ(flat, tree) << type;
  for (std::size_t n = 0; n < bytes.size();
       n += 1 + bytes.size() / 50) {  // the same errors, word for word
    std::string by_tree, by_fields;
    try {
      cdr::decode(lib, type, bytes.data(), n, options);
    } catch (const cdr::CodecError& e) {
      by_tree = e.what();
    }
    try {
      cdr::decode_fields(lib, type, bytes.data(), n, flat, options);
    } catch (const cdr::CodecError& e) {
      by_fields = e.what();
    }
    EXPECT_FALSE(by_tree.empty()) << type << " cut at " << n;
    EXPECT_EQ(by_fields, by_tree) << type << " cut at " << n;
  }
}

}  // namespace

TEST(Cdr, FieldsAreTheTreesLeavesWithoutTheTree) {
  expect_fields_as_tree(type_library(), "hubot::msg::RobotState", generated_bytes(robot_state()));
  msg::GuidingPath path;
  for (int i = 0; i < 3; ++i) {
    msg::PathPoint p;
    p.t(0.02 * i);
    p.label(i == 1 ? msg::LABEL_AUTOMATED : msg::LABEL_MANUAL);
    path.arms()[1].points().push_back(p);
  }
  expect_fields_as_tree(type_library(), "hubot::msg::GuidingPath", generated_bytes(path));
  idl::Library lib;
  lib.parse(kBlobs, "blobs.idl");
  const auto bytes = cdr::encode(lib, "t::Blobs", blobs(40));
  expect_fields_as_tree(lib, "t::Blobs", bytes);
  cdr::Fields fields;
  cdr::decode_fields(lib, "t::Blobs", bytes.data(), bytes.size(), fields, {.longest_sequence = 16});
  const cdr::Fields::value_type jpeg{"jpeg.size", "40"};
  EXPECT_EQ(std::count(fields.begin(), fields.end(), jpeg), 1)
      << "a skipped sequence is one field, its size";
  expect_fields_as_tree(lib, "t::Blobs", bytes, {.longest_sequence = 16});
}
