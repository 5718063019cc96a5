// The learning pipeline: demonstrations -> surgemes -> landmark-relative, time-aligned data ->
// one CHMM per surgeme (state count by BIC) -> GMR guiding path with covariances.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "hubot/learning/demonstration.hpp"
#include "hubot/learning/hmm.hpp"
#include "hubot/learning/segmentation.hpp"

namespace hubot::learning {

struct LearnOptions {
  SegmentationOptions segmentation;
  int min_states = 2;
  int max_states = 8;
  Eigen::Index dtw_radius = 10;  ///< multiscale DTW window widening [samples]
  /// The CHMM is fitted on every n-th aligned sample (the path is still regressed at every
  /// step): a 50 Hz demonstration of a smooth motion holds little more at 50 Hz than at 25 Hz.
  int model_stride = 2;
  HmmOptions hmm;
  /// Called before each surgeme is modelled (index, count) and once at the end (count, count).
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// One surgeme of the task, as learned.
struct SurgemeModel {
  Label label = Label::kAutomated;
  int target[2] = {kNoLandmark, kNoLandmark};
  GaussianHmm hmm;            ///< over [time [s], 16-D relative robot data]
  double log_likelihood = 0;  ///< of the aligned demonstrations under the CHMM
  double seconds = 0;         ///< time spent learning it [s]
  int em_iterations = 0;      ///< EM iterations of the state-count search
  Eigen::VectorXd time;       ///< regression times [s] from the surgeme's start
  Eigen::MatrixXd path;       ///< T × 16 relative path (positions relative to each arm's anchor)
  /// Per point and arm: the GMR covariance of the position [m²] (it shapes the guidance tube).
  std::vector<std::array<Eigen::Matrix3d, 2>> position_covariance;
  Eigen::MatrixXd grasp_variance;  ///< T × 2 [rad²]
  /// Where each arm comes from: the previous surgeme's target (none for the first), and the
  /// mean aligned positions relative to it (T × 6: left xyz, right xyz). The guiding path blends
  /// from this frame at the start to the target's frame at the end, so a moved landmark moves
  /// the parts of the path that leave it or approach it, and nothing else.
  int start_target[2] = {kNoLandmark, kNoLandmark};
  Eigen::MatrixXd start_path;
};

/// The site landmarks a path is anchored on [m], task frame.
struct SiteLandmarks {
  Eigen::Vector3d lm2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d lm3 = Eigen::Vector3d::Zero();
};

struct TaskModel {
  std::string rig;  ///< the rig whose task frame it is in (its demonstrations'); empty: not known
  LearnOptions options;
  std::vector<SurgemeModel> surgemes;
  SiteLandmarks demonstrated;  ///< mean site landmarks of the demonstrations
};

/// The point an arm's motion in a surgeme is stored relative to: a site landmark; for the
/// other tool (hand-over), the point between the two sites; none: the task frame itself.
Eigen::Vector3d anchor(int target, const SiteLandmarks& sites);

/// Learns the task. Throws DataError for unusable or inconsistent demonstrations.
TaskModel learn(const std::vector<Demonstration>& demos, const LearnOptions& options = {});

/// One point of the guiding path in the task frame.
struct GuidingPoint {
  int surgeme = 0;
  Label label = Label::kAutomated;
  double t = 0;                    ///< time from the start of the surgeme [s]
  Eigen::Matrix<double, 16, 1> x;  ///< l_x..l_grasp, r_x..r_grasp
  Eigen::Matrix3d position_covariance[2];
  double grasp_variance[2] = {0, 0};  ///< [rad²]
};

/// The guiding path of both arms anchored on `sites`. With `blend` false each surgeme is
/// anchored on its target landmark alone (the seed paper's generalization), for comparison.
std::vector<GuidingPoint> guiding_path(const TaskModel& model, const SiteLandmarks& sites,
                                       bool blend = true);

/// One state of a surgeme's CHMM as the execution phase sees it (its progress by the forward
/// algorithm, docs/execution.md): per arm the Gaussian of the tool's position and jaw with the
/// time marginalized out, anchored as the guiding path is at the state's mean time; the
/// probability of staying per model step; the guiding path's points it stands for.
struct GuidingState {
  int surgeme = 0;
  double stay = 0;
  std::size_t first = 0, last = 0;      ///< indices into the guiding path
  std::array<Eigen::Vector4d, 2> mean;  ///< per arm: x, y, z [m] task frame, grasp [rad]
  std::array<Eigen::Matrix4d, 2> covariance;
};

struct GuidingStates {
  double step_s = 0;                 ///< time between the samples the CHMMs were fitted on [s]
  std::vector<GuidingState> states;  ///< every surgeme's, left to right: they tile the path
};

/// The task's CHMM states on `path` (guiding_path of the same model). Each state stands for
/// the points from halfway after the previous state's mean time to halfway before the next's;
/// the last state of a surgeme (its CHMM never leaves it) stays for what is left of the surgeme.
GuidingStates guiding_states(const TaskModel& model, const std::vector<GuidingPoint>& path);

/// Throws DataError naming the surgeme, point and arm if the anchored path leaves the rig's
/// workspace or jaw range, or steps further than the envelope's path step between points.
void check_guiding_path(const std::vector<GuidingPoint>& path, const Rig& rig);

/// Throws DataError naming `what` if a site landmark is where no tool of `rig` can reach.
void check_site_landmarks(const SiteLandmarks& sites, const std::string& what, const Rig& rig);

/// Mean site landmarks of a demonstration (markers 2 and 3 over all samples).
SiteLandmarks site_landmarks(const Demonstration& d);

/// Makes each arm's quaternion continuous in sign (q and −q are one rotation).
void make_quaternions_continuous(Demonstration& d);

/// The model file: versioned YAML (`hubot_task_model: 1`).
/// It is written only if load_task_model would take it on `rig`.
void save_task_model(const TaskModel& model, const std::string& path, const Rig& rig);
std::string task_model_yaml(const TaskModel& model);
/// Loads and checks shapes, finiteness and positive-definiteness; a DataError names the file,
/// line and column and the entry ("surgemes[2].hmm.states[1].covariance"). A model learned on
/// another rig (its `rig:`) is refused: its paths are in that rig's task frame.
TaskModel load_task_model(const std::string& path, const Rig& rig);
TaskModel parse_task_model(const std::string& text, const std::string& name, const Rig& rig);

}  // namespace hubot::learning
