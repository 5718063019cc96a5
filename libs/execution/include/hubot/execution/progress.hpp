// Where the task is along the guiding path, per arm: the seed paper's windowed search run on
// each arm's own path, a window that passes the path's pauses whole, and the one rule that
// lets an arm at rest follow the other instead of holding it back. Plain C++/Eigen, no DDS;
// allocation-free, for the arbiter's 1 kHz cycle (docs/execution.md, "Task progress").
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "hubot/execution/guidance.hpp"

namespace hubot::execution {

struct ProgressOptions {
  std::size_t window = 30;    ///< w: points searched ahead of an arm's current one, pauses not counted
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
std::size_t windowed_nearest(const ArmPath& path, std::size_t from, std::size_t last, const Eigen::Vector3d& tool,
                             double grasp, double grasp_weight);

/// The task's progress along both arms' paths (the same length: the surgemes and their labels
/// belong to the task, index by index).
///  - Each arm moves on by its own windowed search from its own index: never backward; a tool
///    lost to its window (lost_m) is looked for on to the end of the next surgeme.
///  - An arm behind the other is carried toward the other's index through the points of its
///    path its tool is within carry_m of (an arm resting never holds the other back).
///  - The task is where the arm behind is (`task()`): an arm that still has its part of a
///    surgeme to do holds the task there, one at rest does not.
/// Every call is allocation-free and noexcept.
class TaskProgress {
 public:
  explicit TaskProgress(const ProgressOptions& options = {}) : o_(options) {}

  /// Both arms at `index` (a new path, a step back).
  void reset(std::size_t index = 0) noexcept { index_ = {index, index}; }
  /// One update from the tools (robot frame) and jaws; indices clamped to the path.
  void update(const std::array<ArmPath, 2>& paths, const std::array<Eigen::Vector3d, 2>& tools,
              const std::array<double, 2>& grasps) noexcept;
  /// Both arms at least at `index` (the robot drove them there).
  void advance_to(std::size_t index) noexcept;
  /// One arm at least at `index`.
  void advance_arm(std::size_t arm, std::size_t index) noexcept { index_[arm] = std::max(index_[arm], index); }

  std::size_t arm(std::size_t a) const { return index_[a]; }
  /// Where the task is: the arm behind.
  std::size_t task() const { return std::min(index_[0], index_[1]); }

  void set_window(std::size_t window) { o_.window = window; }

 private:
  ProgressOptions o_;
  std::array<std::size_t, 2> index_{0, 0};
};

}  // namespace hubot::execution
