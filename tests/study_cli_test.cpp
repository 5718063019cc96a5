// The simulated user study through the hubot application: a small study, reproducible from its
// seed, every trial in its tables, the figures drawn, and a failed trial counted, not dropped.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli_run.hpp"

using ::testing::HasSubstr;

namespace {

std::string read(const std::string& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliStudy, ASmallStudyIsReproducibleFromItsSeedAndWritesItsTablesFiguresAndReport) {
  const std::string a = temp_path("_study_a"), b = temp_path("_study_b");
  const auto first = run("study run --subjects 1 --seed 5 --jobs 2 -o " + a);
  ASSERT_EQ(first.status, 0) << first.out;
  const auto second = run("study run --subjects 1 --seed 5 --jobs 1 --no-figures -o " + b);
  ASSERT_EQ(second.status, 0) << second.out;
  // Not a terminal: one line per trial, no bar.
  EXPECT_THAT(first.out, HasSubstr("trial 6/6 "));
  EXPECT_THAT(first.out, ::testing::Not(HasSubstr("\r")));
  // The same seed, the same numbers, however many trials ran at once.
  const std::string csv = read(a + "/trials.csv");
  EXPECT_EQ(csv, read(b + "/trials.csv"));
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(
      header,
      "subject,experienced,task,trial,hubot,completed,time_s,master_left_m,master_right_m,robot_"
      "left_m,robot_right_m,"
      "efficiency_left,efficiency_right,clutches,corrections,missed_grasps,takeovers,failure");
  int rows = 0, myomectomies = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_THAT(line, ::testing::MatchesRegex(
                          "1,0,(peg_transfer,[1-4]|myomectomy,[12]),[01],1,[0-9.]+,.*"));
    myomectomies += line.find(",myomectomy,") != std::string::npos;
  }
  // Four peg transfers, then (13 of 20, rounded: the one subject) the myomectomy twice.
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(myomectomies, 2);
  // summary.json: JSON, which YAML reads; the paired comparisons and the paper's figures.
  const YAML::Node s = YAML::LoadFile(a + "/summary.json");
  EXPECT_EQ(s["trials"]["run"].as<int>(), 6);
  EXPECT_EQ(s["tasks"]["myomectomy"]["trial"]["2"]["time_s"]["n"].as<int>(), 1);
  EXPECT_EQ(s["trials"]["failed"].as<int>(), 0);
  EXPECT_EQ(s["subjects"].size(), 1u);
  EXPECT_EQ(s["tasks"]["peg_transfer"]["trial"]["1"]["time_s"]["n"].as<int>(), 1);
  EXPECT_EQ(s["tasks"]["peg_transfer"]["comparisons"].size(), 5u);
  EXPECT_GT(s["paper"].size(), 10u);
  const std::string report = read(a + "/report.md");
  EXPECT_THAT(report, HasSubstr("## Beside the paper"));
  EXPECT_THAT(report, HasSubstr("| peg transfer time, trial 1 (manual) [s] | 100.0 |"));
  EXPECT_THAT(report, HasSubstr("figures/peg_transfer.png"));
  EXPECT_THAT(report, HasSubstr("## Myomectomy"));
  for (const char* f : {"/figures/tool_paths.png", "/figures/peg_transfer.png",
                        "/figures/myomectomy.png", "/paths/s01_peg_transfer_1.csv"})
    EXPECT_GT(std::filesystem::file_size(a + f), 1000u) << f;
  EXPECT_FALSE(std::filesystem::exists(b + "/figures/peg_transfer.png"));
  // An existing study is not overwritten unless asked.
  const auto again = run("study run --subjects 1 --seed 5 -o " + a);
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.out, HasSubstr("exists and is not empty (--overwrite replaces it)"));
}

TEST(CliStudy, AFailedTrialIsCountedAndReportedNeverDropped) {
  // Every launch ends after 20 s of graph time: no subject completes a peg transfer that fast.
  const std::string dir = temp_path("_study_failed");
  const auto r = run("study run --subjects 1 --no-figures -o " + dir, "env DURATION=20");
  EXPECT_EQ(r.status, 1) << r.out;
  // Trials are reported as they end, two at a time: the order of the lines is not fixed.
  for (const char* trial : {"s01_peg_transfer_1 \\(manual\\)", "s01_peg_transfer_4 \\(Hubot\\)",
                            "s01_myomectomy_2 \\(Hubot\\)"})
    EXPECT_THAT(r.out, ::testing::ContainsRegex(std::string("trial [1-6]/6 ") + trial +
                                                ": FAILED: the task was not completed"));
  EXPECT_THAT(r.out, HasSubstr("6 trials (6 failed)"));
  std::istringstream lines(read(dir + "/trials.csv"));
  std::string line;
  std::getline(lines, line);
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_THAT(line, ::testing::MatchesRegex(
                          "1,0,(peg_transfer,[1-4]|myomectomy,[12]),[01],0,,,,,,,,,,,,.+"))
        << line;
  }
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(YAML::LoadFile(dir + "/summary.json")["trials"]["failed"].as<int>(), 6);
  EXPECT_THAT(read(dir + "/report.md"), HasSubstr("## Failed trials"));
}

TEST(CliStudy, BetweenGroupsEachSubjectKeepsOneConditionAndThePaperIsNotSetBeside) {
  // Launches cut at 20 s of graph time: quick, and enough to see who did what.
  const std::string dir = temp_path("_study_between");
  const auto r =
      run("study run --subjects 2 --design between --no-figures -o " + dir, "env DURATION=20");
  EXPECT_EQ(r.status, 1) << r.out;  // every trial cut short
  std::istringstream lines(read(dir + "/trials.csv"));
  std::string line;
  std::getline(lines, line);
  std::map<char, std::set<char>> condition;  // subject -> the hubot column's values
  while (std::getline(lines, line)) {
    const auto fields = line.find(',', line.find(',', line.find(',', line.find(',') + 1) + 1) + 1);
    condition[line[0]].insert(line[fields + 1]);
  }
  EXPECT_EQ(condition['1'], std::set<char>{'0'}) << "subject 1: manual throughout";
  EXPECT_EQ(condition['2'], std::set<char>{'1'}) << "subject 2: Hubot throughout";
  EXPECT_THAT(read(dir + "/report.md"),
              HasSubstr("The paper's figures come from its within-subject design"));
  EXPECT_EQ(YAML::LoadFile(dir + "/summary.json")["design"].as<std::string>(), "between");
}

TEST(CliStudy, BadArgumentsAreRefusedWithTheReason) {
  const std::string dir = temp_path("_study_bad");
  auto r = run("study run --design crossover -o " + dir);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("--design"));
  r = run("study run --subjects 0 -o " + dir);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("--subjects"));
  r = run("study run --graph /nonexistent.yaml -o " + dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("/nonexistent.yaml does not exist (--graph)"));
}

TEST(CliStudy, OverwriteReplacesOnlyAStudyFolderItMade) {
  // --overwrite once removed whatever folder it was given (-o / took /etc). Now it replaces only
  // a folder holding its own marker: a folder of someone else's files is left whole.
  const std::string dir = temp_path("_study_theirs");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/thesis.tex") << "years of work"; }
  const auto r = run("study run --subjects 1 --overwrite -o " + dir);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("was not made by hubot study run"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/thesis.tex"));
  // Nor a folder holding the trial graph, even one it made.
  const std::string mine = temp_path("_study_mine");
  std::filesystem::create_directories(mine);
  { std::ofstream(mine + "/.hubot-output") << "hubot study run\n"; }
  std::filesystem::copy_file(std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_study.yaml",
                             mine + "/graph.yaml");
  const auto g =
      run("study run --subjects 1 --overwrite --graph " + mine + "/graph.yaml -o " + mine);
  EXPECT_EQ(g.status, 2) << g.out;
  EXPECT_THAT(g.out, HasSubstr("holds the input"));
  EXPECT_TRUE(std::filesystem::exists(mine + "/graph.yaml"));
  remove_scratch(dir);
  remove_scratch(mine);
}

}  // namespace
