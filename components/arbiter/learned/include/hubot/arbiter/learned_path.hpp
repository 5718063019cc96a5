// A learned task model as the execution phase takes it: both arms' guiding paths anchored on
// the site landmarks, and the CHMM states on them for the forward algorithm. The one place
// the learning phase's types become the execution phase's.
#pragma once

#include <array>

#include "hubot/execution/progress.hpp"
#include "hubot/learning/task_model.hpp"

namespace hubot::execution {

struct LearnedPath {
  std::array<ArmPath, 2> paths;
  ProgressModel states;  ///< not yet prepared (prepare_progress_model)
};

/// The model's guiding path on `sites` and its CHMM states. Throws learning::DataError.
LearnedPath learned_path(const learning::TaskModel& model, const learning::SiteLandmarks& sites);

/// The execution phase's path of one guiding path (learning::guiding_path).
std::array<ArmPath, 2> arm_paths(const std::vector<learning::GuidingPoint>& points);

/// The execution phase's states of the model's (learning::guiding_states).
ProgressModel progress_model(const learning::GuidingStates& states);

}  // namespace hubot::execution
