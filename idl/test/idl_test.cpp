// The IDL parser and the self-contained IDL emitter.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "hubot/idl/parser.hpp"
#include "hubot/idl/types.hpp"

using hubot::idl::Library;
using hubot::idl::ParseError;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string parse_error(const std::string& text) {
  Library lib;
  try {
    lib.parse(text, "t.idl");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Idl, ParsesModulesStructsEnumsArraysSequences) {
  Library lib;
  lib.parse(R"(
    // comment
    module a { module b {
      enum Color { RED, GREEN };
      /* block
         comment */
      struct Inner { double x; unsigned long long n; };
      @final struct Outer {
        Inner nested;
        Color shade;
        sequence<Inner> many;
        sequence<octet, 16> bytes;
        string<8> name;
        long grid[2][3];
      };
    }; };)",
            "t.idl");
  const auto& outer = lib.get("a::b::Outer");
  ASSERT_EQ(outer.members.size(), 6u);
  EXPECT_EQ(outer.members[0].type.name, "a::b::Inner");
  EXPECT_EQ(outer.members[3].type.bound, 16u);
  EXPECT_EQ(outer.members[4].type.bound, 8u);
  EXPECT_EQ(outer.members[5].array_dims, (std::vector<std::uint32_t>{2, 3}));
  EXPECT_EQ(lib.get("a::b::Inner").members[1].type.primitive, hubot::idl::Primitive::kUInt64);
  EXPECT_EQ(lib.get("a::b::Color").enumerators, (std::vector<std::string>{"RED", "GREEN"}));
}

TEST(Idl, UnitsComeFromTheCommentOnTheMembersLineAndSurviveTheSelfContainedText) {
  Library lib;
  lib.parse(R"(
    module m {
      struct V { double x; double y; };
      struct Arm {
        V position;        // [m], robot frame
        V velocity;        // [m/s]
        double angle;      // jaw angle [rad]
        double area;       // [m^2]
        V free;            // arms[i] and [0, 1] are not units
        double stamp_ns;   // [ns]
      };
      struct State { Arm arms[2]; sequence<Arm> more; double t; };
    };)",
            "t.idl");
  EXPECT_EQ(lib.unit_of("m::State", "arms[0].position.x"), "m");
  EXPECT_EQ(lib.unit_of("m::State", "more[3].velocity.y"), "m/s");
  EXPECT_EQ(lib.unit_of("m::State", "arms[1].angle"), "rad");
  EXPECT_EQ(lib.unit_of("m::State", "arms[1].area"), "m^2");
  EXPECT_EQ(lib.unit_of("m::State", "arms[1].free.x"), "");
  EXPECT_EQ(lib.unit_of("m::State", "t"), "");
  EXPECT_EQ(lib.unit_of("m::State", "arms[0].nope"), "");
  EXPECT_EQ(lib.unit_of("m::State", "arms[0].angle.x"), "");
  // The registry's text keeps them: the parsed registry gives the units of the rig's topics.
  Library again;
  again.parse(lib.self_contained_idl("m::State"), "again.idl");
  EXPECT_EQ(again.unit_of("m::State", "arms[0].position.x"), "m");
  EXPECT_EQ(again.unit_of("m::State", "arms[0].stamp_ns"), "ns");
  EXPECT_EQ(hubot::type_library().unit_of("hubot::msg::RobotState", "arms[0].tip.position.z"), "m");
  EXPECT_EQ(hubot::type_library().unit_of("hubot::msg::RobotState", "arms[0].tip.orientation.w"),
            "");
  EXPECT_EQ(hubot::type_library().unit_of("hubot::msg::HapticForce", "force[1].x"), "N");
}

TEST(Idl, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(parse_error("module m {\n  struct S { double x };\n};"),
            "t.idl:2:23: expected ';', found '}'");
  EXPECT_EQ(parse_error("struct S {\n  Missing m;\n};"), "t.idl:2:3: unknown type 'Missing'");
  EXPECT_EQ(parse_error("struct S { double x; };\nstruct S { double y; };"),
            "t.idl:2:1: 'S' is defined twice");
  EXPECT_THAT(parse_error("module m {\n  struct S { double x; };\n"), HasSubstr("is not closed"));
  EXPECT_THAT(parse_error("struct S { wstring w; };"), HasSubstr("unsupported IDL type 'wstring'"));
}

TEST(Idl, IdentifiersAreCaseInsensitive) {
  // fastddsgen rejects `Header header;`; so do we, with a clearer message.
  EXPECT_EQ(parse_error("struct Header { double x; };\nstruct S {\n  Header header;\n};"),
            "t.idl:3:3: member 'header' differs from its type 'Header' only in case; IDL "
            "identifiers are case-insensitive");
  EXPECT_EQ(parse_error("struct S { double x; double X; };"),
            "t.idl:1:22: member 'X' of 'S' is declared twice");
  EXPECT_EQ(
      parse_error("module m {\n  struct Pose { double x; };\n  struct S { m::Pose pose; };\n};"),
      "t.idl:3:14: member 'pose' differs from its type 'Pose' only in case; IDL "
      "identifiers are case-insensitive");
}

TEST(Idl, AMemberMayShareTheNameOfATypeInAnotherModule) {
  // As fastddsgen 2.3 allows: Foxglove's `Pose pose;` compiles with Pose in a module below.
  Library lib;
  lib.parse(
      "module m {\n  module base { struct Pose { double x; }; };\n  struct Arrow { base::Pose "
      "pose; };\n};",
      "t.idl");
  EXPECT_EQ(lib.get("m::Arrow").members.at(0).type.name, "m::base::Pose");
}

TEST(Idl, NamesOfOtherModulesAreWrittenAsFoxglovesParserReadsThem) {
  // Foxglove's OMG IDL parser takes no leading `::`: a name inside the current module is
  // written relative to it, any other in full.
  Library lib;
  lib.parse(
      "module m {\n  struct V { double x; };\n  module base { struct P { m::V v; }; };\n"
      "  struct A { base::P p; };\n};",
      "t.idl");
  const std::string text = lib.self_contained_idl("m::A");
  EXPECT_THAT(text, HasSubstr("m::V v;"));
  EXPECT_THAT(text, HasSubstr("base::P p;"));
  EXPECT_THAT(text, Not(HasSubstr("::m::")));
  Library again;
  again.parse(text, "again.idl");
  EXPECT_EQ(again.get("m::base::P").members.at(0).type.name, "m::V");
}

TEST(Idl, IncludesAreResolvedOnce) {
  Library lib;
  int reads = 0;
  auto resolver = [&](const std::string&, const std::string& name,
                      std::string& resolved) -> std::optional<std::string> {
    ++reads;
    resolved = name;
    if (name == "base.idl") return std::string("module m { struct Base { double v; }; };");
    return std::nullopt;
  };
  lib.parse("#include \"base.idl\"\n#include \"base.idl\"\nmodule m { struct D { Base b; }; };",
            "top.idl", resolver);
  EXPECT_EQ(lib.get("m::D").members[0].type.name, "m::Base");
  EXPECT_EQ(reads, 2);
  EXPECT_EQ(parse_error("#include \"nope.idl\"\n"),
            "t.idl:1:1: #include \"nope.idl\" but no include path is set");
}

TEST(Idl, SelfContainedTextHasEveryDependencyAndNoInclude) {
  for (const auto& t : hubot::registered_types()) {
    SCOPED_TRACE(t.name);
    const std::string text = t.idl;
    EXPECT_EQ(text.find("#include"), std::string::npos);
    // It parses alone, defines the type, and writes back to the same text.
    Library alone;
    alone.parse(text, "schema.idl");
    ASSERT_NE(alone.find(t.name), nullptr);
    EXPECT_EQ(alone.self_contained_idl(t.name), text);
  }
}

TEST(Idl, RegistryHasEveryTopicType) {
  for (const char* name :
       {"hubot::msg::MessageHeader", "hubot::msg::Pose", "hubot::msg::RobotState",
        "hubot::msg::RobotCommand", "hubot::msg::MasterState", "hubot::msg::HapticForce",
        "hubot::msg::Pedals", "hubot::msg::Landmarks", "hubot::msg::GuidingPath",
        "hubot::msg::ArbiterState", "hubot::msg::StereoImage"}) {
    SCOPED_TRACE(name);
    const auto* t = hubot::find_type(name);
    ASSERT_NE(t, nullptr);
    std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(t->create_support());
    ASSERT_NE(support, nullptr);
  }
  EXPECT_EQ(hubot::find_type("hubot::msg::Nope"), nullptr);
}

}  // namespace
