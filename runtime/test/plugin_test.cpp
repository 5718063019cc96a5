// Plugin loading: every way a plugin can be broken gives an error naming the file and why.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hubot/runtime/catalog.hpp"

using namespace hubot;
using ::testing::HasSubstr;

namespace {

std::string why(const std::string& file) {
  PluginInfo info;
  std::string reason;
  EXPECT_FALSE(Catalog::load_file(std::string(HUBOT_BROKEN_COMPONENT_DIR) + "/" + file, info, reason));
  return reason;
}

TEST(Plugins, MissingRegistrationSymbol) {
  EXPECT_EQ(why("libhubot_component_broken_nosymbol.so"),
            "not a Hubot component: no hubot_component_factory symbol (missing "
            "HUBOT_REGISTER_COMPONENT?)");
}

TEST(Plugins, TypeNameMustMatchFileName) {
  EXPECT_EQ(why("libhubot_component_broken_misnamed.so"),
            "registers type 'some_other_name' but its file name says 'broken_misnamed'");
}

TEST(Plugins, AbiMismatch) {
  EXPECT_EQ(why("libhubot_component_broken_abi.so"),
            "built for component ABI 42, this runtime is ABI 1; rebuild it");
}

TEST(Plugins, UnresolvedSymbol) {
  EXPECT_THAT(why("libhubot_component_broken_undefined.so"), HasSubstr("cannot load: "));
  EXPECT_THAT(why("libhubot_component_broken_undefined.so"), HasSubstr("undefined symbol"));
}

TEST(Plugins, MissingFileAndNotAnElf) {
  EXPECT_THAT(why("libhubot_component_not_there.so"), HasSubstr("cannot open shared object file"));
  const auto dir = std::filesystem::temp_directory_path() / "hubot_plugin_test";
  std::filesystem::create_directories(dir);
  const auto junk = dir / "libhubot_component_junk.so";
  std::ofstream(junk) << "this is not a shared library\n";
  PluginInfo info;
  std::string reason;
  EXPECT_FALSE(Catalog::load_file(junk.string(), info, reason));
  EXPECT_THAT(reason, HasSubstr("cannot load: "));
  EXPECT_THAT(reason, HasSubstr(junk.string()));
  // The catalog reports the broken file and still lists the good ones.
  const auto c = Catalog::load({dir.string(), HUBOT_TEST_COMPONENT_DIR});
  ASSERT_EQ(c.errors().size(), 1u);
  EXPECT_EQ(c.errors()[0].path, junk.string());
  EXPECT_NE(c.find("test_talker"), nullptr);
  std::filesystem::remove_all(dir);
}

TEST(Plugins, BrokenDirectoryListsEveryError) {
  const auto c = Catalog::load({HUBOT_BROKEN_COMPONENT_DIR});
  EXPECT_EQ(c.plugins().size(), 0u);
  EXPECT_EQ(c.errors().size(), 4u);
}

TEST(Plugins, SpecsAreReadWithoutRunning) {
  const auto c = Catalog::load();
  const PluginInfo* p = c.find("motion_monitor");
  ASSERT_NE(p, nullptr);
  const auto& s = p->spec;
  ASSERT_EQ(s.ports.size(), 2u);
  EXPECT_EQ(s.ports[0].topic, "robot/measured_cp");
  EXPECT_EQ(s.ports[0].type, "hubot::msg::RobotState");
  EXPECT_EQ(s.ports[0].direction, PortDirection::kInput);
  const ParamSpec* rate = s.find_param("report_rate");
  ASSERT_NE(rate, nullptr);
  EXPECT_EQ(rate->unit, "Hz");
  EXPECT_EQ(rate->min, 0.1);
  EXPECT_EQ(std::get<double>(rate->default_value), 10.0);
}

TEST(Plugins, SearchPathPutsTheEnvironmentFirst) {
  setenv("HUBOT_COMPONENT_PATH", "/a:/b", 1);
  const auto dirs = Catalog::default_search_path();
  setenv("HUBOT_COMPONENT_PATH", HUBOT_TEST_COMPONENT_DIR, 1);
  ASSERT_EQ(dirs.size(), 3u);
  EXPECT_EQ(dirs[0], "/a");
  EXPECT_EQ(dirs[1], "/b");
}

}  // namespace
