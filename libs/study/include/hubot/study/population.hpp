// The simulated study's subjects: novices and a few experienced surgeons, each with its own
// way of working (OperatorParams) drawn from the population's distributions, and the protocol
// they follow. Deterministic from a seed: subject i's parameters depend on the seed and i only;
// who is a surgeon and who goes on to the myomectomy, on the seed and the counts. Plain C++.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hubot/study/operator.hpp"

namespace hubot::study {

/// The population. Its medians were fitted to the paper's first manual peg transfer only
/// (docs/study.md says what to what); everything else the simulation predicts.
struct Population {
  OperatorParams novice;
  OperatorParams experienced;
  /// Between-subject spread: a subject's overall pace (all pauses and the Fitts slope) and,
  /// on top, each parameter on its own; coefficients of variation of log-normal draws.
  double pace_spread = 0.35;
  double parameter_spread = 0.15;
  /// The calibrated population (novices as the paper's volunteers, surgeons with console
  /// experience).
  static Population calibrated();
  /// The practised surgeon who gave the demonstrations: brief pauses, steady hands. The
  /// simulated rig's default surgeon (sim_operator subject 0).
  static OperatorParams demonstrator();
};

struct Subject {
  int id = 0;  ///< 1, 2, ...
  bool experienced = false;
  bool myomectomy = false;  ///< goes on to the myomectomy
  OperatorParams params;
};

/// `count` subjects, `experienced` of them surgeons, `myomectomy` of them doing the second
/// task (the paper: 20, 3, 13).
std::vector<Subject> draw_subjects(const Population& population, std::uint64_t seed, int count = 20,
                                   int experienced = 3, int myomectomy = 13);

/// The paper's proportions for a study of `count` subjects: 3 of 20 experienced surgeons, 13
/// of 20 on to the myomectomy (rounded).
int experienced_of(int count);
int myomectomy_of(int count);

enum class Task { kPegTransfer, kMyomectomy };
std::string task_name(Task t);

/// One trial of the protocol.
struct Trial {
  int subject = 0;
  Task task = Task::kPegTransfer;
  int number = 1;  ///< 1, 2, ... within the task: the practice it has had
  bool hubot = false;
};

enum class Design {
  kWithin,   ///< the paper's: peg transfer manual, Hubot, manual, Hubot; then (13) myomectomy
             ///< manual, Hubot
  kBetween,  ///< its discussion's: half the subjects manual throughout, half with Hubot throughout
};

/// Every trial of the study, in the order each subject does them (subject by subject).
std::vector<Trial> protocol(const std::vector<Subject>& subjects, Design design);

}  // namespace hubot::study
