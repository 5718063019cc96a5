#include "hubot/vision/stereo_calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace hubot::vision {

namespace {

struct Found {
  std::string name;
  std::vector<cv::Point2f> left, right;
};

bool corners(const cv::Mat& image, const cv::Size& pattern, std::vector<cv::Point2f>& out) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  if (!cv::findChessboardCorners(grey, pattern, out,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(grey, out, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
  return true;
}

}  // namespace

StereoCalibrationResult calibrate_stereo(const std::vector<StereoView>& views,
                                         const ChessboardOptions& o) {
  if (o.cols < 2 || o.rows < 2 || o.cols == o.rows)
    throw VisionError(
        "the chessboard must have at least 2x2 inner corners, and a different count across and "
        "down (" +
        std::to_string(o.cols) + "x" + std::to_string(o.rows) + ")");
  if (!(o.square > 0) || o.square > 0.5)
    throw VisionError("the chessboard square must be 0-500 mm");
  if (o.distortion_coefficients != 5 && o.distortion_coefficients != 8)
    throw VisionError("distortion coefficients: 5 or 8");
  StereoCalibrationResult result;
  const cv::Size pattern(o.cols, o.rows);
  cv::Size size;
  std::vector<Found> found;
  for (const StereoView& v : views) {
    if (v.left.empty() || v.right.empty()) {
      result.left_out.emplace_back(v.name, "an image could not be read");
      continue;
    }
    if (v.left.size() != v.right.size()) {
      result.left_out.emplace_back(v.name, "the left and right images differ in size");
      continue;
    }
    if (size.area() == 0) size = v.left.size();
    if (v.left.size() != size)
      throw VisionError(v.name + ": " + std::to_string(v.left.cols) + "x" +
                        std::to_string(v.left.rows) + " px, the first view is " +
                        std::to_string(size.width) + "x" + std::to_string(size.height));
    Found f{v.name, {}, {}};
    const bool l = corners(v.left, pattern, f.left), r = corners(v.right, pattern, f.right);
    if (!l || !r) {
      result.left_out.emplace_back(v.name, std::string("no ") + std::to_string(o.cols) + "x" +
                                               std::to_string(o.rows) +
                                               " chessboard found in the " +
                                               (!l && !r ? "two images"
                                                : !l     ? "left image"
                                                         : "right image"));
      continue;
    }
    found.push_back(std::move(f));
  }
  std::vector<cv::Point3f> board;
  for (int j = 0; j < o.rows; ++j)
    for (int i = 0; i < o.cols; ++i)
      board.emplace_back(static_cast<float>(i * o.square), static_cast<float>(j * o.square), 0.0f);
  const int flags_single = o.distortion_coefficients == 8 ? cv::CALIB_RATIONAL_MODEL : 0;
  for (int round = 0;; ++round) {
    if (found.size() < 3)
      throw VisionError("stereo calibration: " + std::to_string(found.size()) +
                        " usable views; at least 3 are needed (better 15 or more, the board tilted "
                        "and all over the image)");
    std::vector<std::vector<cv::Point3f>> object(found.size(), board);
    std::vector<std::vector<cv::Point2f>> left, right;
    for (const auto& f : found) left.push_back(f.left), right.push_back(f.right);
    cv::Mat K1, D1, K2, D2, R, T, E, F, errors;
    std::vector<cv::Mat> rv, tv;
    cv::calibrateCamera(object, left, size, K1, D1, rv, tv, flags_single);
    cv::calibrateCamera(object, right, size, K2, D2, rv, tv, flags_single);
    const double rms = cv::stereoCalibrate(
        object, left, right, K1, D1, K2, D2, size, R, T, E, F, errors,
        cv::CALIB_USE_INTRINSIC_GUESS | flags_single,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-7));
    // Per view: the RMS of its two images' errors.
    std::vector<double> per_view(found.size());
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double a = errors.at<double>(static_cast<int>(i), 0),
                   b = errors.at<double>(static_cast<int>(i), 1);
      per_view[i] = std::sqrt(0.5 * (a * a + b * b));
    }
    std::vector<double> sorted = per_view;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double limit = std::max(3.0 * median, 0.5);
    std::size_t worst = 0;
    for (std::size_t i = 1; i < per_view.size(); ++i)
      if (per_view[i] > per_view[worst]) worst = i;
    if (per_view[worst] > limit && round < 10 && found.size() > 3) {
      char why[160];
      std::snprintf(why, sizeof why, "reprojection error %.2f px, more than 3x the median %.2f px",
                    per_view[worst], median);
      result.left_out.emplace_back(found[worst].name, why);
      found.erase(found.begin() + static_cast<long>(worst));
      continue;
    }
    StereoCalibration& c = result.calibration;
    c.width = size.width;
    c.height = size.height;
    cv::cv2eigen(K1, c.left.K);
    cv::cv2eigen(K2, c.right.K);
    Eigen::MatrixXd d;
    cv::cv2eigen(D1.reshape(1, 1), d);
    c.left.D = d.transpose();
    cv::cv2eigen(D2.reshape(1, 1), d);
    c.right.D = d.transpose();
    cv::cv2eigen(R, c.R);
    Eigen::MatrixXd t;
    cv::cv2eigen(T, t);
    c.T = t;
    c.rms = rms;
    for (const auto& f : found) result.used.push_back(f.name);
    check_stereo_calibration(c, "the calibration found");
    return result;
  }
}

}  // namespace hubot::vision
