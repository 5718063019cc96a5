// Stereo geometry of a calibrated endoscope: a raw pixel to its rectified place (both images
// share rows after rectification, so a point's two images lie on one epipolar line), the
// triangulation of a matched pair into the left camera frame, and the projection of a point
// back into either raw image. Eigen in the interface; OpenCV (cv::stereoRectify,
// cv::undistortPoints, cv::projectPoints) inside.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

enum class Side { kLeft = 0, kRight = 1 };

/// A triangulated point.
struct StereoPoint {
  Eigen::Vector3d position;  ///< [m], left camera frame (x right, y down, z along the view)
  double epipolar_px;        ///< |row difference| of the two rectified images [px]
  double disparity_px;       ///< rectified column difference [px]
};

class StereoGeometry {
 public:
  explicit StereoGeometry(const StereoCalibration& c);
  ~StereoGeometry();
  StereoGeometry(StereoGeometry&&) noexcept;
  StereoGeometry& operator=(StereoGeometry&&) noexcept;

  const StereoCalibration& calibration() const;

  /// Where a raw pixel of `side` lies in its rectified image [px].
  Eigen::Vector2d rectify(Side side, const Eigen::Vector2d& raw) const;

  /// The point seen at `left` and `right` (raw pixels); nullopt when the rectified disparity is
  /// not positive (the point would lie behind the cameras or at infinity).
  std::optional<StereoPoint> triangulate(const Eigen::Vector2d& left,
                                         const Eigen::Vector2d& right) const;

  /// The raw pixel of `side` at which a point of the left camera frame is seen (lens distortion
  /// included); nullopt for a point not in front of that camera.
  std::optional<Eigen::Vector2d> project(Side side, const Eigen::Vector3d& p_left) const;
  /// Many points at once (faster); points behind the camera come out as NaN.
  std::vector<Eigen::Vector2d> project(Side side, const std::vector<Eigen::Vector3d>& p_left) const;

  /// The rectified disparity of a point at depth `z` [m] (for search ranges) [px].
  double disparity_at(double z) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hubot::vision
