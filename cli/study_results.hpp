// hubot study run's results as the trials left them, shared by the run (study_cmd.cpp) and
// the report it writes (study_report.cpp).
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hubot/study/population.hpp"

namespace hubot::cli {

/// One trial as it ended.
struct TrialResult {
  study::Trial trial;
  bool experienced = false;
  bool completed = false;
  std::string failure;  ///< why not completed
  std::map<std::string, std::optional<double>> measures;
  std::string name;  ///< s01_peg_transfer_1
};

/// The measures the study compares, between conditions and with the paper.
inline const std::vector<std::string> kCompared = {"time_s", "master_left_m", "master_right_m",
                                                   "efficiency_left", "efficiency_right"};

/// What the report says of the run besides its summary.
struct StudyFacts {
  const StudyOptions& options;
  study::Design design;
  std::vector<study::Task> tasks;
  std::size_t subjects;
  int experienced;
  std::size_t failed;
  bool figures;  ///< drawn into figures/
};

/// report.md: the run, each task's trials and comparisons, the paper's figures beside the
/// simulated ones, the figures and the failed trials, from `summary` (summary.json's content)
/// and `paper` (its "paper" entries).
std::string report_markdown(const StudyFacts& f, const std::vector<TrialResult>& results,
                            const nlohmann::json& summary, const nlohmann::json& paper);

}  // namespace hubot::cli
