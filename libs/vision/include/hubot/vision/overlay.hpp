// The surgeon's visual cues on the left endoscope image (the paper's overlay): the guiding
// path of each arm projected onto the image — automated parts in the arm's colour (left green,
// right yellow, as their markers), parts with haptic guidance in red —, the current path point
// of each arm, the collaboration mode as a word on a band of its own colour, and a bar per arm
// for the force rendered on its master.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hubot/core/mode.hpp"
#include "hubot/core/pose.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/stereo.hpp"

namespace hubot::vision {

struct OverlayState {
  std::optional<Mode> mode;  ///< none: no arbiter heard (NO ARBITER), never a mode
  std::array<std::optional<Eigen::Vector3d>, 2>
      current;                        ///< the path point each arm is at [m], task frame
  std::array<double, 2> force{0, 0};  ///< rendered force per master [N]
  double max_force = 3.0;             ///< the bar's full length [N]
  std::string alarm;  ///< what the console says of its processes ("ALARM: ..."): a red band under
                      ///< the mode; empty: none
};

class OverlayPainter {
 public:
  /// Without the camera's place in the task frame (camera_to_task) nothing in the task frame
  /// can be placed on the image: the path and points are left out (the mode and forces are drawn).
  OverlayPainter(const StereoGeometry& geometry, std::optional<Eigen::Isometry3d> camera_to_task);

  /// The guiding path of each arm (task frame): where it runs and which of its points are
  /// automated.
  void set_path(const std::array<ArmPath, 2>& paths);

  /// Draws onto `image` (8-bit BGR, the left image).
  void draw(cv::Mat& image, const OverlayState& s) const;

 private:
  std::optional<Eigen::Vector2d> to_image(const Eigen::Vector3d& task) const;

  const StereoGeometry& geometry_;
  std::optional<Eigen::Isometry3d> task_to_camera_;
  std::array<std::vector<Eigen::Vector2d>, 2> pixels_;  // NaN where not visible
  std::array<std::vector<bool>, 2> automated_;
};

}  // namespace hubot::vision
