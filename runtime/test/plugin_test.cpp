// Plugin loading: every way a plugin can be broken gives an error naming the file and why.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/runtime/catalog.hpp"

using namespace hubot;
using ::testing::HasSubstr;

namespace {

std::string why(const std::string& file) {
  PluginInfo info;
  std::string reason;
  EXPECT_FALSE(
      Catalog::load_file(std::string(HUBOT_BROKEN_COMPONENT_DIR) + "/" + file, info, reason));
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
            "built for component ABI " + std::to_string(kComponentAbiVersion + 41) +
                ", this runtime is ABI " + std::to_string(kComponentAbiVersion) + "; rebuild it");
}

TEST(Plugins, UnresolvedSymbol) {
  EXPECT_THAT(why("libhubot_component_broken_undefined.so"), HasSubstr("cannot load: "));
  EXPECT_THAT(why("libhubot_component_broken_undefined.so"), HasSubstr("undefined symbol"));
}

TEST(Plugins, MissingFileAndNotAnElf) {
  EXPECT_THAT(why("libhubot_component_not_there.so"), HasSubstr("cannot open shared object file"));
  const auto dir = hubot::testing::scratch_dir() / "hubot_plugin_test";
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

// Drivers are found, opened and checked by the same catalog, on the same search path.
TEST(Drivers, AreFoundByKindAndNameAndDeclareTheirParameters) {
  std::string why;
  const auto d =
      Catalog::driver("testkind", "good", {"/nonexistent", HUBOT_TEST_DRIVER_KIND_DIR}, why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->spec.type, "good");
  EXPECT_EQ(d->path, std::string(HUBOT_TEST_DRIVER_KIND_DIR) + "/libhubot_testkind_good.so");
  ASSERT_TRUE(d->library);
  EXPECT_NE(d->library->function<void(ComponentSpec*)>("hubot_driver_spec"), nullptr);
  std::vector<std::string> problems;
  const ParamMap p = driver_params(d->spec, {"gain=2.5"}, problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(std::get<double>(p.at("gain")), 2.5);
  (void)driver_params(d->spec, {"gain=20"}, problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("good parameter 'gain'"));
}

TEST(Drivers, EveryWayOneIsWrongIsNamedWithItsFile) {
  const std::string dir = HUBOT_TEST_DRIVER_KIND_DIR;
  std::string why;
  EXPECT_FALSE(Catalog::driver("testkind", "absent", {dir}, why));
  EXPECT_EQ(why, "no libhubot_testkind_absent.so in " + dir);
  EXPECT_FALSE(Catalog::driver("testkind", "other", {dir}, why));
  EXPECT_EQ(why, dir +
                     "/libhubot_testkind_other.so: declares the driver 'good' but its file name "
                     "says 'other'");
  EXPECT_FALSE(Catalog::driver("testkind", "nospec", {dir}, why));
  EXPECT_EQ(why, dir +
                     "/libhubot_testkind_nospec.so: not a Hubot driver: it does not export "
                     "hubot_driver_spec");
  const auto junk_dir = hubot::testing::scratch_dir() / "drivers";
  std::filesystem::create_directories(junk_dir);
  std::ofstream(junk_dir / "libhubot_testkind_junk.so") << "not a library\n";
  EXPECT_FALSE(Catalog::driver("testkind", "junk", {junk_dir.string()}, why));
  EXPECT_THAT(why, HasSubstr("libhubot_testkind_junk.so: cannot load: "));
  // The list: the good one, and each broken one as an error naming its file.
  std::vector<std::string> errors;
  const auto all = Catalog::drivers("testkind", {dir, junk_dir.string()}, errors);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].spec.type, "good");
  EXPECT_EQ(errors.size(), 3u);  // other, nospec, junk
}

}  // namespace
