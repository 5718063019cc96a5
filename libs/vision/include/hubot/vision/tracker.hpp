// Markers → landmarks: the markers found in both images of a stereo pair, matched along the
// epipolar lines of the rectified pair, triangulated, given a confidence, optionally smoothed,
// and brought into the task frame by the hand–eye transforms (or left in the left camera
// frame when there are none). The confidence is the product of how whole each image of it is
// (roundness, and the part of its outline that is not against another marker or the image's
// edge), how alike its two images are in size, and how well they share a row. A marker not
// found in both images, or whose two images do not
// agree, is lost: confidence 0 and a NaN position — never its last place presented as fresh.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hubot/core/pose.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/markers.hpp"
#include "hubot/vision/stereo.hpp"

namespace hubot::vision {

struct Landmark {
  int id = 0;
  Eigen::Vector3d position;  ///< [m] in the tracker's frame(); NaN when lost
  Eigen::Vector3d camera;    ///< [m] the same in the left camera frame; NaN when lost
  double confidence = 0;     ///< 0 lost .. 1
};

struct TrackerOptions {
  double min_depth = 0.02, max_depth = 0.30;  ///< where markers may be along the view [m]
  double max_epipolar_px = 3.0;  ///< two blobs more rows apart than this (rectified) do not match
  double min_confidence = 0.3;   ///< below it a landmark is lost (a sliver of a hidden marker)
  /// Per-id smoothing time constant [s]; 0 none. An exponential filter: it follows a step by
  /// 63 % after this time and lags a steady motion by this time (speed × smoothing).
  std::array<double, 4> smoothing_s{0, 0, 0, 0};
  DetectOptions detect;
};

class LandmarkTracker {
 public:
  LandmarkTracker(const StereoCalibration& calibration, std::vector<MarkerColour> colours,
                  TrackerOptions options = {},
                  std::optional<Eigen::Isometry3d> camera_to_task = std::nullopt);

  /// The landmarks of one pair taken at `t` [s], one per marker colour, ordered by id. Throws
  /// VisionError for images that are not 8-bit BGR of the calibration's size.
  const std::vector<Landmark>& track(const cv::Mat& left, const cv::Mat& right, double t);

  std::string_view frame() const {
    return camera_to_task_ ? kTaskFrame : std::string_view(kCameraFrame);
  }
  const StereoGeometry& geometry() const { return geometry_; }
  /// The camera in the task frame (camera_to_task of a hand-eye file); none: landmarks in the
  /// camera's.
  const std::optional<Eigen::Isometry3d>& camera_to_task() const { return camera_to_task_; }

 private:
  StereoGeometry geometry_;
  MarkerDetector detectors_[2];
  TrackerOptions o_;
  std::optional<Eigen::Isometry3d> camera_to_task_;
  std::vector<Landmark> out_;
  std::vector<double> last_t_;  // per colour: when last seen (smoothing), NaN when lost
};

/// Throws VisionError naming `what` and `side` unless `image` is 8-bit BGR of the calibration's
/// size.
void check_image(const cv::Mat& image, const StereoCalibration& c, const std::string& what);

}  // namespace hubot::vision
