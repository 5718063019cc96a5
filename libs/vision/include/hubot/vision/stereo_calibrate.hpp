// Stereo calibration from chessboard views: the inner corners found in each pair
// (cv::findChessboardCorners, refined by cv::cornerSubPix), each camera calibrated alone, then
// the pair together (cv::stereoCalibrate). A view whose corners are not found in both images is
// named and left out; so is a view whose reprojection error is far above the others' (a moved
// board, a blurred frame), and the pair is calibrated again without it.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

struct StereoView {
  std::string name;  ///< for messages (the file names)
  cv::Mat left, right;
};

struct ChessboardOptions {
  int cols = 9, rows = 6;           ///< inner corners
  double square = 0.005;            ///< [m]
  int distortion_coefficients = 5;  ///< 5 (k1 k2 p1 p2 k3) or 8 (the rational model)
};

struct StereoCalibrationResult {
  StereoCalibration calibration;
  std::vector<std::string> used;                              ///< the views calibrated on
  std::vector<std::pair<std::string, std::string>> left_out;  ///< view, why
};

/// Throws VisionError when fewer than 3 views are usable, or the images differ in size.
StereoCalibrationResult calibrate_stereo(const std::vector<StereoView>& views,
                                         const ChessboardOptions& o);

}  // namespace hubot::vision
