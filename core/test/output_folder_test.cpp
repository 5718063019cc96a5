// Output folders: a command replaces only a folder it made, never /, a home folder, the source
// tree or a folder holding an input. The refusals of / and a home folder are tested on the
// decision alone: nothing outside this test's scratch folder is ever removed.
#include "hubot/core/output_folder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hubot/core/testing/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hubot::files;

struct Scratch {
  fs::path dir =
      hubot::testing::scratch_dir() / ("hubot_output_folder_" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {  // this test's own folder only; a failure to remove it is a failure of the test
    std::error_code ec;
    fs::remove_all(dir, ec);
    EXPECT_FALSE(ec) << dir << ": " << ec.message();
  }
};

void touch(const fs::path& p) { std::ofstream(p) << "x"; }

TEST(OutputFolder, NeverTheRootAHomeFolderOrTheSourceTree) {
  EXPECT_NE(refuse_folder_replacement("/", "hubot study run", {}, {}).find("root folder"),
            std::string::npos);
  EXPECT_NE(refuse_folder_replacement("/./", "hubot study run", {}, {}).find("root folder"),
            std::string::npos);
  if (const char* home = std::getenv("HOME"); home && *home && fs::path(home) != "/") {
    EXPECT_NE(refuse_folder_replacement(home, "hubot study run", {}, {}).find("home folder"),
              std::string::npos);
  }
  EXPECT_NE(refuse_folder_replacement("/root", "hubot study run", {}, {}).find("home folder"),
            std::string::npos);
  // A folder holding the source tree (its parent), and the tree itself.
  Scratch s;
  fs::create_directories(s.dir / "src" / "libs");
  std::ofstream(s.dir / kOutputMarker) << "hubot study run\n";
  const std::string src = (s.dir / "src").string();
  EXPECT_NE(
      refuse_folder_replacement(s.dir.string(), "hubot study run", {}, {src}).find("holds " + src),
      std::string::npos);
  EXPECT_NE(refuse_folder_replacement(src, "hubot study run", {}, {src}).find("holds"),
            std::string::npos);
}

TEST(OutputFolder, OnlyAFolderTheCommandMadeItself) {
  Scratch s;
  const fs::path mine = s.dir / "mine", theirs = s.dir / "theirs", other = s.dir / "other";
  for (const auto& d : {mine, theirs, other}) fs::create_directories(d);
  touch(theirs / "notes.txt");
  ASSERT_EQ(mark_output_folder(mine.string(), "hubot study run"), "");
  ASSERT_EQ(mark_output_folder(other.string(), "hubot bag record"), "");
  EXPECT_EQ(refuse_folder_replacement(mine.string(), "hubot study run", {}, {}), "");
  EXPECT_NE(refuse_folder_replacement(theirs.string(), "hubot study run", {}, {})
                .find("was not made by hubot study run"),
            std::string::npos);
  EXPECT_NE(
      refuse_folder_replacement(other.string(), "hubot study run", {}, {}).find("was not made by"),
      std::string::npos)
      << "another command's marker is not this one's";
  // Refused: nothing removed.
  EXPECT_NE(replace_output_folder(theirs.string(), "hubot study run", {}, {}), "");
  EXPECT_TRUE(fs::exists(theirs / "notes.txt"));
  // Its own: removed whole.
  touch(mine / "report.md");
  EXPECT_EQ(replace_output_folder(mine.string(), "hubot study run", {}, {}), "");
  EXPECT_FALSE(fs::exists(mine));
}

TEST(OutputFolder, NeverAFolderHoldingAnInputMarkerOrNot) {
  Scratch s;
  const fs::path mine = s.dir / "mine";
  fs::create_directories(mine / "deep");
  ASSERT_EQ(mark_output_folder(mine.string(), "hubot study run"), "");
  touch(mine / "deep" / "graph.yaml");
  const std::string why = refuse_folder_replacement(mine.string(), "hubot study run",
                                                    {(mine / "deep" / "graph.yaml").string()}, {});
  EXPECT_NE(why.find("holds the input"), std::string::npos) << why;
  EXPECT_EQ(refuse_folder_replacement(mine.string(), "hubot study run",
                                      {(s.dir / "elsewhere.yaml").string()}, {}),
            "");
}

}  // namespace
