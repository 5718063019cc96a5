// What a command may read, replace or refuse: overwrite only in a folder the command made, no
// file destroyed, bounded regular inputs, plain YAML, models and demonstrations that make no
// physical sense refused.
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

TEST(CliFiles, OverwriteReplacesFilesOnlyInAFolderTheCommandMade) {
  // A command that names the files it writes into a folder (demo generate, bag export --csv,
  // vision simulated-endoscope) replaces them with --overwrite only in a folder it made itself:
  // in another folder a file of the same name is someone else's.
  const std::string dir = temp_path("_folders");
  const std::string theirs = dir + "/theirs";
  std::filesystem::create_directories(theirs);
  for (const char* name : {"peg_transfer_1.csv", "stereo.yaml", "robot.measured_cp.csv"})
    std::ofstream(theirs + "/" + name) << "someone else's";
  // demo generate: refused in theirs, replaces in its own.
  auto r = run("demo generate --count 1 --seed 1 --overwrite -o " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("was not made by hubot demo generate"));
  EXPECT_EQ(file_text(theirs + "/peg_transfer_1.csv"), "someone else's");
  ASSERT_EQ(run("demo generate --count 1 --seed 1 -o " + dir + "/demos").status, 0);
  EXPECT_EQ(run("demo generate --count 1 --seed 1 --overwrite -o " + dir + "/demos").status, 0)
      << "its own folder";
  // vision simulated-endoscope: the same.
  r = run("vision simulated-endoscope --overwrite -o " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(theirs + "/stereo.yaml"), "someone else's");
  ASSERT_EQ(run("vision simulated-endoscope -o " + dir + "/truth").status, 0);
  EXPECT_EQ(run("vision simulated-endoscope --overwrite -o " + dir + "/truth").status, 0);
  // bag export --csv: the same, on a recording of one second of the rig.
  ASSERT_EQ(run("learn " + dir + "/demos/peg_transfer_1.csv -o " + dir + "/task.yaml").status, 0);
  const std::string bag = dir + "/rig.mcap";
  run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --arg model=" + dir +
      "/task.yaml --arg record=" + bag +
      " --arg camera=false --arg scene=false --duration 1");  // cut at 1 s: "did not complete", and
                                                              // recorded
  ASSERT_TRUE(std::filesystem::exists(bag));
  r = run("bag export " + bag + " --csv " + theirs + " --overwrite");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("was not made by hubot bag export"));
  EXPECT_EQ(file_text(theirs + "/robot.measured_cp.csv"), "someone else's");
  ASSERT_EQ(run("bag export " + bag + " --csv " + dir + "/csv").status, 0);
  EXPECT_EQ(run("bag export " + bag + " --csv " + dir + "/csv --overwrite").status, 0);
  // Without --overwrite, new files go into any folder; existing ones are refused one by one.
  r = run("bag export " + bag + " --csv " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("robot.measured_cp.csv: exists"));
  remove_scratch(dir);
}

TEST(CliFiles, TheDemoScriptLeavesAFolderItDidNotMake) {
  // Once: scripts/demo.sh began with `rm -rf "$HUBOT_DEMO_DIR"`: a folder given it was deleted
  // with whatever it held. Now it refuses, before anything is set up or built.
  const std::string dir = temp_path("_demo_dir");
  std::filesystem::create_directories(dir);
  write_text(dir, "notes.txt", "the surgeon's notes");
  const std::string demo =
      "HUBOT_DEMO_DIR=" + dir + " bash " HUBOT_LAUNCH_CONFIGS "/../scripts/demo.sh 2>&1";
  Result r = shell(demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir + " holds files this script did not make"));
  EXPECT_EQ(file_text(dir + "/notes.txt"), "the surgeon's notes");
  // Another command's marker is not the script's.
  write_text(dir, ".hubot-output", "hubot study run\n");
  r = shell(demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(dir + "/notes.txt"), "the surgeon's notes");
}

TEST(CliFiles, NoCommandDestroysAFile) {
  // Once: `learn demo1.csv -o demo1.csv` replaced the demonstration with the model, `path export
  // t.yaml -o t.yaml` replaced the model, `bag record -a -o existing.mcap` replaced a recording
  // with an empty file; all exited 0.
  const std::string dir = temp_path("_files");
  ASSERT_EQ(run("demo generate --count 3 --seed 1 -o " + dir).status, 0);
  const std::string demo = dir + "/peg_transfer_1.csv", model = dir + "/task.yaml";
  const std::string demo_text = file_text(demo);
  auto r = run("learn " + dir + "/peg_transfer_*.csv -o " + demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(demo + ": is also an input"));
  EXPECT_EQ(file_text(demo), demo_text);
  ASSERT_EQ(run("learn " + dir + "/peg_transfer_*.csv -o " + model).status, 0);
  const std::string model_text = file_text(model);
  r = run("learn " + dir + "/peg_transfer_*.csv -o " + model);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(model + ": exists; give --overwrite to replace it"));
  r = run("path export " + model + " -o " + model + " --overwrite");
  EXPECT_EQ(r.status, 2) << "an input is refused even with --overwrite: " << r.out;
  EXPECT_EQ(file_text(model), model_text);
  // --overwrite replaces; what was there stays until the new file is complete.
  ASSERT_EQ(run("path export " + model + " -o " + dir + "/path.csv").status, 0);
  EXPECT_EQ(run("path export " + model + " -o " + dir + "/path.csv").status, 2);
  EXPECT_EQ(run("path export " + model + " -o " + dir + "/path.csv --overwrite").status, 0);
  r = run("demo generate --count 3 --seed 1 -o " + dir);
  EXPECT_EQ(r.status, 2) << r.out;

  // A recording: refused, recover into itself refused, export into an existing file refused.
  const std::string bag = dir + "/existing.mcap";
  { std::ofstream(bag) << "not empty"; }
  r = run("bag record -a -o " + bag + " --duration 1 --domain " + domain());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(bag + ": exists; give --overwrite to replace it"));
  EXPECT_EQ(file_text(bag), "not empty");
  r = run("bag recover " + bag + " -o " + bag + " --overwrite");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(bag), "not empty");
  r = run("bag export " + bag + " --demo " + demo);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(file_text(demo), demo_text);
  // The recorder of a launched graph refuses an existing output the same way.
  r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
          "/sim_peg_transfer.yaml --arg model=" + model + " --arg record=" + bag + " --duration 1");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(bag + ": exists; give overwrite: true"));
  EXPECT_EQ(file_text(bag), "not empty");
  // No temporary file is left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace

namespace {

TEST(CliFiles, InputsAreRegularFilesOfBoundedSizeAndYamlIsPlain) {
  // Once: a 513-byte alias bomb in a graph's params used 10 GB and ran on past 60 s;
  // `include: /dev/zero`, `graph check /dev/zero` and `learn /dev/zero` read without limit.
  const std::string dir = temp_path("_inputs");
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    return write_text(dir, name, text);
  };
  std::string bomb =
      "graph: bomb\ncomponents:\n  - name: m\n    type: motion_generator\n    params:\n      a0: "
      "&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i < 9; ++i) {
    bomb += "      a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
    bomb += "]\n";
  }
  auto r = run("graph check " + write("bomb.yaml", bomb));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("expands to more than 200000 YAML nodes"));

  r = run("graph check " + write("zero.yaml", "graph: z\ncomponents:\n  - include: /dev/zero\n"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("zero.yaml:3:14: cannot include: /dev/zero: is not a regular file"));
  r = run("graph check " +
          write("folder.yaml", "graph: z\ncomponents:\n  - include: " + dir + "\n"));
  EXPECT_THAT(r.out, HasSubstr("folder.yaml:3:14: cannot include: " + dir + ": is a folder"))
      << r.out;
  r = run("graph check /dev/zero");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/zero: cannot read the graph file: is not a regular file"));
  r = run("learn /dev/zero -o " + dir + "/m.yaml");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/zero: is not a regular file"));
  r = run("path export /dev/urandom -o " + dir + "/p.csv");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/urandom: is not a regular file"));

  // Includes nested deeper than 16.
  for (int i = 0; i < 20; ++i)
    write("deep" + std::to_string(i) + ".yaml",
          i == 19 ? "components: []\n"
                  : "components:\n  - include: deep" + std::to_string(i + 1) + ".yaml\n");
  write("deep.yaml", "graph: deep\ncomponents:\n  - include: deep0.yaml\n");
  r = run("graph check " + dir + "/deep.yaml");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("includes nested deeper than 16"));

  // Plain YAML only: a key twice, a second document, a tag.
  const std::string base = "graph: g\ncomponents:\n  - name: m\n    type: motion_generator\n";
  // Deep nesting: said so, not "bad file".
  r = run("graph check " + write("deep.yaml", "graph: g\ncomponents: " + std::string(5000, '[') +
                                                  std::string(5000, ']') + "\n"));
  EXPECT_THAT(r.out, HasSubstr("deep.yaml:2:77: YAML nested deeper than 64 levels")) << r.out;
  r = run("graph check " + write("twice.yaml", base + "    params: {rate: 10, rate: 20}\n"));
  EXPECT_THAT(r.out, HasSubstr("twice.yaml:5:24: key 'rate' is given twice")) << r.out;
  r = run("graph check " + write("docs.yaml", base + "---\ngraph: other\n"));
  EXPECT_THAT(r.out, HasSubstr("docs.yaml:5:1: a second YAML document")) << r.out;
  r = run("graph check " +
          write("tag.yaml", base + "    params: {rate: !!python/object:os.system 10}\n"));
  EXPECT_THAT(r.out,
              HasSubstr("YAML tag 'tag:yaml.org,2002:python/object:os.system' is not allowed"))
      << r.out;
  r = run("graph check " + write("binary.yaml", base + "    params: {rate: !!binary aGVsbG8=}\n"));
  EXPECT_THAT(r.out, HasSubstr("is not allowed")) << r.out;
}

}  // namespace

namespace {

/// `text` with its `line`-th line (1-based) passed through `edit`.
std::string with_line(const std::string& text, int line,
                      const std::function<std::string(std::string)>& edit) {
  std::istringstream in(text);
  std::string out, l;
  for (int i = 1; std::getline(in, l); ++i) out += (i == line ? edit(l) : l) + "\n";
  return out;
}

/// Replaces the `column`-th comma-separated field (0-based) of a CSV line.
std::string field(std::string line, int column, const std::string& value) {
  std::size_t b = 0;
  for (int c = 0; c < column; ++c) b = line.find(',', b) + 1;
  const std::size_t e = line.find(',', b);
  return line.replace(b, e == std::string::npos ? std::string::npos : e - b, value);
}

TEST(CliLearn, ModelsAndDemonstrationsThatMakeNoPhysicalSenseAreRefused) {
  const std::string dir = temp_path("_physics");
  ASSERT_EQ(run("demo generate --count 4 --seed 1 -o " + dir).status, 0);
  const std::string demo = file_text(dir + "/peg_transfer_1.csv");
  auto learn_from = [&](const std::string& text) {
    const std::string f = temp_path(".csv");
    std::ofstream(f) << text;
    return run("learn " + f + " " + dir + "/peg_transfer_2.csv -o " + temp_path(".yaml"));
  };
  // Columns: t, l_x, l_y, l_z, l_qx, l_qy, l_qz, l_qw, l_grasp, r_...
  struct Case {
    std::string what, expect;
    std::function<std::string(std::string)> edit;
    int line;
  };
  const std::vector<Case> cases = {
      {"a 1e6 s gap", "s after the previous sample (at most 1.000000 s)",
       [](std::string l) { return field(l, 0, "1000001"); }, 0},
      {"qw = 5", "not a unit quaternion", [](std::string l) { return field(l, 7, "5"); }, 30},
      {"all-zero quaternion", "not a unit quaternion",
       [](std::string l) { return field(field(field(field(l, 4, "0"), 5, "0"), 6, "0"), 7, "0"); },
       30},
      {"grasp 1e30", "the jaw angle is out of range (-0.175000 to 1.571000 rad) (column 'l_grasp')",
       [](std::string l) { return field(l, 8, "1e30"); }, 30},
      {"a tool at 1e30 m", "outside the green arm's workspace (rig 'sim_raven') (column 'r_x')",
       [](std::string l) { return field(l, 9, "1e30"); }, 30},
      // The column that is out, not its arm's first (l_x was named for a bad l_z).
      {"l_z at 1 m", "outside the gold arm's workspace (rig 'sim_raven') (column 'l_z')",
       [](std::string l) { return field(l, 3, "1"); }, 30},
  };
  const int lines = static_cast<int>(std::count(demo.begin(), demo.end(), '\n'));
  for (const auto& c : cases) {
    const int line = c.line ? c.line : lines;  // the gap: the last sample
    const auto r = learn_from(with_line(demo, line, c.edit));
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(":" + std::to_string(line) + ":")) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(c.expect)) << c.what << ": " << r.out;
  }
  // A byte-order mark is not part of the header.
  EXPECT_EQ(learn_from("\xEF\xBB\xBF" + demo).status, 0);
  for (const char* bad :
       {"--safety-mm nan", "--hysteresis-mm nan", "--safety-mm 5 --hysteresis-mm 7"}) {
    const auto r = run("learn " + dir + "/peg_transfer_1.csv " + dir + "/peg_transfer_2.csv -o " +
                       temp_path(".yaml") + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
  }

  // Models: each edit of a good model is refused by `path export` with the entry named.
  const std::string model = dir + "/task.yaml";
  ASSERT_EQ(run("learn " + dir + "/peg_transfer_*.csv -o " + model).status, 0);
  struct ModelCase {
    std::string what, expect;
    std::function<void(YAML::Node&)> edit;
  };
  const std::vector<ModelCase> models = {
      {"safety_mm: -20", "segmentation.safety_mm: must be positive",
       [](YAML::Node& m) { m["segmentation"]["safety_mm"] = -20; }},
      {"times going back", "surgemes[0].path.time[3]: times must be at least 0 and increasing",
       [](YAML::Node& m) { m["surgemes"][0]["path"]["time"][3] = -1.0; }},
      {"a negative grasp variance", "surgemes[1].path.grasp_variance[2]: a variance is negative",
       [](YAML::Node& m) { m["surgemes"][1]["path"]["grasp_variance"][2][0] = -0.1; }},
      {"a zero quaternion", "surgemes[0].path.mean[4]: the orientation is not a unit quaternion",
       [](YAML::Node& m) {
         for (int k = 3; k < 7; ++k) m["surgemes"][0]["path"]["mean"][4][k] = 0.0;
       }},
      {"a 50 cm jump", "surgemes[2].path.mean[5]: a position is further than",
       [](YAML::Node& m) {
         m["surgemes"][2]["path"]["mean"][5][1] =
             m["surgemes"][2]["path"]["mean"][5][1].as<double>() + 0.5;
       }},
      {"a 5 cm jump", "surgemes[2].path.mean[5]: a step of",
       [](YAML::Node& m) {
         m["surgemes"][2]["path"]["mean"][5][1] =
             m["surgemes"][2]["path"]["mean"][5][1].as<double>() + 0.05;
       }},
      {"a coordinate of 1e300", "is further than",
       [](YAML::Node& m) { m["surgemes"][0]["path"]["mean"][0][0] = 1e300; }},
      {"a demonstrated landmark at 1e6 m",
       "demonstrated_landmarks.lm2: is where no tool of the rig 'sim_raven' can reach",
       [](YAML::Node& m) { m["demonstrated_landmarks"]["lm2"][0] = 1e6; }},
  };
  for (const auto& c : models) {
    YAML::Node m = YAML::LoadFile(model);
    c.edit(m);
    const std::string f = temp_path(".yaml");
    YAML::Emitter e;
    e.SetDoublePrecision(17);
    e << m;
    std::ofstream(f) << e.c_str();
    const auto r = run("path export " + f + " -o " + temp_path(".csv"));
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(f + ":")) << c.what;
    EXPECT_THAT(r.out, HasSubstr(c.expect)) << c.what << ": " << r.out;
  }
  // Anchored on a landmark at 1e6 m: refused, naming the landmarks file.
  const std::string lm = temp_path(".yaml");
  std::ofstream(lm) << "lm2: [1e6, 0, -0.1]\nlm3: [0.05, 0.0, -0.1]\n";
  const auto r = run("path export " + model + " --landmarks " + lm + " -o " + temp_path(".csv"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(
      r.out,
      HasSubstr(lm + ": lm2 (1000000.000000, 0.000000, -0.100000) m is where no tool can reach"));
}

}  // namespace
