// Where the task is along the guiding path, per arm, by either of two estimators (plain
// C++/Eigen, no DDS; allocation-free, for the arbiter's 1 kHz cycle; docs/execution.md, "Task
// progress"):
//  - TaskProgress: the seed paper's windowed search run on each arm's own path, a window that
//    passes the path's pauses whole, and the one rule that lets an arm at rest follow the other
//    instead of holding it back;
//  - ForwardProgress: the forward algorithm over the task's surgeme CHMMs, each arm's own chain
//    of their states, and the nearest point of the most likely state.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "hubot/execution/guidance.hpp"

namespace hubot::execution {

struct ProgressOptions {
  std::size_t window =
      30;  ///< w: points searched ahead of an arm's current one, pauses not counted
  double grasp_weight = 2.0;  ///< weight of the grasp in the distance (x, y, z, grasp)
  /// A pause or rest of the path: its points stay within this (weighted distance) of one point
  /// [m]. A window that ends inside one reaches through it to the first point after. A learned
  /// rest wanders (a GMR mean over demonstrations whose landmarks differ moves by a few mm where
  /// the demonstrator held still): 1 cm of wander is still a rest; a jaw that acts (tenths of a
  /// radian, weighted ×2) is far beyond it.
  double still_m = 0.01;
  /// An arm behind the other is carried on toward the other's index through the points of its
  /// own path within this of its tool [m] (jaw weighted in): a tool at rest is consistent with
  /// every point of its rest, however the learned rest wanders within it, and follows the other
  /// arm. 5 mm, the forbidden region's default radius: carrying a moving arm a little ahead of
  /// its tool never renders a force.
  double carry_m = 0.005;
  /// A tool farther than this from every point of its window is lost to the window: it is
  /// looked for on to the end of the next surgeme, and moved to where it is found within this
  /// [m] (jaw weighted in); found nowhere, it stays.
  double lost_m = 0.02;
};

/// The last point of the window searched from `from` on `path`: `window` points ahead, then on
/// through the points within still_m of that one (a pause of the path) to the first point after.
std::size_t window_end(const ArmPath& path, std::size_t from, const ProgressOptions& options);

/// The point closest to the tool among `from`..`last` (the first of equals), by the search
/// distance. `from` for a non-finite tool.
std::size_t windowed_nearest(const ArmPath& path, std::size_t from, std::size_t last,
                             const Eigen::Vector3d& tool, double grasp, double grasp_weight);

/// A rule both estimators share: a tool farther than `lost_m` from point `i` of its path (it
/// went on where the estimator cannot see: after a step back, past a stretch that goes away
/// and comes back) is looked for on to the end of the next surgeme; the point it is found at
/// within lost_m, else `i`.
std::size_t found_further(const ArmPath& path, std::size_t i, const Eigen::Vector3d& tool,
                          double grasp, double lost_m, double grasp_weight) noexcept;

/// The rule both estimators share: the arm behind the other is carried on toward the other's
/// index through the points of its own path its tool is within `carry_m` of (search distance):
/// an arm at rest never holds the other back. Returns the arm behind.
std::size_t carry_behind(const std::array<ArmPath, 2>& paths,
                         const std::array<Eigen::Vector3d, 2>& tools,
                         const std::array<double, 2>& grasps, std::array<std::size_t, 2>& index,
                         double carry_m, double grasp_weight) noexcept;

/// An estimate of where each arm is along its path (both paths the same length: the surgemes and
/// their labels belong to the task, index by index). No index ever moves backward but by
/// reset(). Every call is allocation-free and noexcept.
class ProgressEstimator {
 public:
  virtual ~ProgressEstimator() = default;
  /// Both arms at `index` (a new path, a step back).
  virtual void reset(std::size_t index = 0) noexcept = 0;
  /// One update from the tools (task frame) and jaws at `now_s` [s]; indices clamped to the path.
  virtual void update(const std::array<ArmPath, 2>& paths,
                      const std::array<Eigen::Vector3d, 2>& tools,
                      const std::array<double, 2>& grasps, double now_s) noexcept = 0;
  /// One arm at least at `index` (the robot drove it there).
  virtual void advance_arm(std::size_t arm, std::size_t index) noexcept = 0;
  virtual std::size_t arm(std::size_t a) const noexcept = 0;

  /// Both arms at least at `index`.
  void advance_to(std::size_t index) noexcept {
    advance_arm(0, index);
    advance_arm(1, index);
  }
  /// Where the task is: the arm behind (an arm that still has its part of a surgeme to do
  /// holds the task there).
  std::size_t task() const noexcept { return std::min(arm(0), arm(1)); }
};

/// The task's progress along both arms' paths by the windowed search (the same length: the surgemes
/// and their labels belong to the task, index by index).
///  - Each arm moves on by its own windowed search from its own index: never backward; a tool
///    lost to its window (lost_m) is looked for on to the end of the next surgeme.
///  - An arm behind the other is carried toward the other's index through the points of its
///    path its tool is within carry_m of (an arm resting never holds the other back).
///  - The task is where the arm behind is (`task()`): an arm that still has its part of a
///    surgeme to do holds the task there, one at rest does not.
class TaskProgress final : public ProgressEstimator {
 public:
  explicit TaskProgress(const ProgressOptions& options = {}) : o_(options) {}

  void reset(std::size_t index = 0) noexcept override { index_ = {index, index}; }
  void update(const std::array<ArmPath, 2>& paths, const std::array<Eigen::Vector3d, 2>& tools,
              const std::array<double, 2>& grasps, double now_s = 0) noexcept override;
  void advance_arm(std::size_t arm, std::size_t index) noexcept override {
    index_[arm] = std::max(index_[arm], index);
  }
  std::size_t arm(std::size_t a) const noexcept override { return index_[a]; }

  void set_window(std::size_t window) { o_.window = window; }

 private:
  ProgressOptions o_;
  std::array<std::size_t, 2> index_{0, 0};
};

// ---------------------------------------------------------------------------------------------
// Progress as inference: the forward algorithm over the surgemes' CHMMs.

/// One state of a surgeme's CHMM as one arm sees it: the Gaussian of its tool's position and
/// jaw (x, y, z [m], task frame; grasp [rad]) with the time marginalized out, anchored as the
/// guiding path is, and the stretch of the guiding path it stands for.
struct ProgressState {
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
  double stay = 0;                  ///< probability of staying in it for one model step, [0, 1)
  std::size_t first = 0, last = 0;  ///< the path's points it spans (the surgeme's own, in order)
  // Made by prepare_progress_model (slow side): the whitening of the emission's covariance
  // and its log normalizer, log stay and log leave.
  Eigen::Matrix4d whiten = Eigen::Matrix4d::Identity();
  double log_norm = 0, log_stay = 0, log_leave = 0;
};

/// The task's states in order, per arm (the same chain for both: every surgeme's states, left
/// to right), the model's step, and the forward variables' storage.
struct ProgressModel {
  double step_s = 0.04;  ///< time between the samples the CHMMs were fitted on [s]
  std::array<std::vector<ProgressState>, 2> arms;
  std::array<Eigen::VectorXd, 2> log_alpha;  ///< sized by prepare_progress_model
  bool empty() const { return arms[0].empty(); }
};

struct ForwardOptions {
  /// The surgeon's tool is not the demonstrations' mean: each emission's covariance is the
  /// state's plus this much isotropic noise [m] (5 mm, the forbidden region's radius: the
  /// tolerance guidance gives) and of the jaw [rad].
  double position_noise_m = 0.005;
  double grasp_noise_rad = 0.1;
  double grasp_weight = 2.0;  ///< of the grasp in the search distance within a state
  double carry_m = 0.005;  ///< the arm behind is carried (carry_behind), as by the windowed search
  /// The index moves only to a point within this of the tool [m, position]; a tool this far
  /// from its point (jaw weighted in) is looked for further on (found_further).
  double lost_m = 0.02;
};

/// Throws std::invalid_argument naming the state if the model does not fit a path of
/// `points` points (spans out of order or past the path, a stay outside [0, 1), a covariance
/// not finite or not positive definite); then fills the derived fields. Slow side (allocates).
void prepare_progress_model(ProgressModel& model, std::size_t points,
                            const ForwardOptions& options = {});

/// Where each arm is by the forward algorithm over its chain of states: every model step the
/// belief over the states moves on by their transitions and is weighed by how likely the tool
/// and jaw are in each; the arm's index then moves to its tool's nearest point (by the search
/// distance) from its index to the end of its most likely state, if the tool is within lost_m
/// of that point: the index follows the belief only where the tool is (a missed grasp's jaw,
/// open again, sends the belief past the release). The chain is left to right: belief never
/// flows back, and an index never moves back. An arm at rest where the
/// path rests moves through the rest's states at the pace they were demonstrated (all are
/// equally likely, the transitions carry it on) and stops where the path leaves the rest.
class ForwardProgress final : public ProgressEstimator {
 public:
  explicit ForwardProgress(const ForwardOptions& options = {}) : o_(options) {}

  /// The control loop's way: a prepared model for the path (prepare_progress_model) swapped
  /// in, `model` gets the old one; both arms at the start. Neither allocates nor throws.
  void adopt(ProgressModel& model) noexcept;
  bool has_model() const { return !m_.empty(); }

  void reset(std::size_t index = 0) noexcept override;
  void update(const std::array<ArmPath, 2>& paths, const std::array<Eigen::Vector3d, 2>& tools,
              const std::array<double, 2>& grasps, double now_s) noexcept override;
  void advance_arm(std::size_t arm, std::size_t index) noexcept override;
  std::size_t arm(std::size_t a) const noexcept override { return index_[a]; }

  /// The most likely state of an arm's chain.
  std::size_t state(std::size_t a) const noexcept { return map_[a]; }
  const ProgressModel& model() const { return m_; }

 private:
  /// The arm's belief all in the state that holds `index`.
  void place(std::size_t a, std::size_t index) noexcept;
  void forward(std::size_t a, const Eigen::Vector4d& x) noexcept;

  ForwardOptions o_;
  ProgressModel m_;
  std::array<std::size_t, 2> index_{0, 0};
  std::array<std::size_t, 2> map_{0, 0};
  double next_step_s_ = -1;
};

}  // namespace hubot::execution
