#include "hubot/vision/stereo.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace hubot::vision {

struct StereoGeometry::Impl {
  StereoCalibration c;
  cv::Mat K[2], D[2], R1, R2, P1, P2, rvec_right, tvec_right;
  Eigen::Matrix3d R1_eigen;
  double f = 0, cx1 = 0, cx2 = 0, cy = 0, baseline = 0;
};

StereoGeometry::StereoGeometry(const StereoCalibration& c) : impl_(std::make_unique<Impl>()) {
  check_stereo_calibration(c, "the stereo calibration");
  Impl& m = *impl_;
  m.c = c;
  const Camera* cams[2] = {&c.left, &c.right};
  for (int s = 0; s < 2; ++s) {
    cv::eigen2cv(cams[s]->K, m.K[s]);
    Eigen::RowVectorXd d = cams[s]->D.transpose();
    cv::eigen2cv(d, m.D[s]);
  }
  cv::Mat R, T, Q;
  cv::eigen2cv(c.R, R);
  cv::eigen2cv(c.T, T);
  // alpha 0: the rectified images show only valid pixels; flags keep the principal points
  // apart (CALIB_ZERO_DISPARITY would move them to one column; either works with cx1, cx2).
  cv::stereoRectify(m.K[0], m.D[0], m.K[1], m.D[1], cv::Size(c.width, c.height), R, T, m.R1, m.R2,
                    m.P1, m.P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
  cv::cv2eigen(m.R1, m.R1_eigen);
  m.f = m.P1.at<double>(0, 0);
  m.cx1 = m.P1.at<double>(0, 2);
  m.cx2 = m.P2.at<double>(0, 2);
  m.cy = m.P1.at<double>(1, 2);
  m.baseline = -m.P2.at<double>(0, 3) / m.f;  // P2(0,3) = -f·b for a right camera at +b
  if (!(m.baseline > 0)) {
    // A right camera to the left of the left one (T.x > 0): the pair is swapped.
    throw VisionError(
        "the stereo calibration: the right camera is not to the right of the left one (T = [" +
        std::to_string(c.T.x()) + ", " + std::to_string(c.T.y()) + ", " + std::to_string(c.T.z()) +
        "]: x_right = R x_left + T has T.x < 0 for a right camera on the right)");
  }
  cv::Rodrigues(R, m.rvec_right);
  m.tvec_right = T.clone();
}

StereoGeometry::~StereoGeometry() = default;
StereoGeometry::StereoGeometry(StereoGeometry&&) noexcept = default;
StereoGeometry& StereoGeometry::operator=(StereoGeometry&&) noexcept = default;

const StereoCalibration& StereoGeometry::calibration() const { return impl_->c; }

Eigen::Vector2d StereoGeometry::rectify(Side side, const Eigen::Vector2d& raw) const {
  const Impl& m = *impl_;
  const int s = static_cast<int>(side);
  std::vector<cv::Point2d> in{{raw.x(), raw.y()}}, out;
  cv::undistortPoints(in, out, m.K[s], m.D[s], s == 0 ? m.R1 : m.R2, s == 0 ? m.P1 : m.P2);
  return {out[0].x, out[0].y};
}

std::optional<StereoPoint> StereoGeometry::triangulate(const Eigen::Vector2d& left,
                                                       const Eigen::Vector2d& right) const {
  const Impl& m = *impl_;
  const Eigen::Vector2d l = rectify(Side::kLeft, left), r = rectify(Side::kRight, right);
  const double d = (l.x() - m.cx1) - (r.x() - m.cx2);
  if (!(d > 0) || !std::isfinite(d)) return std::nullopt;
  const double z = m.f * m.baseline / d;
  const double y_mean = 0.5 * (l.y() + r.y());
  const Eigen::Vector3d rectified((l.x() - m.cx1) * z / m.f, (y_mean - m.cy) * z / m.f, z);
  return StereoPoint{m.R1_eigen.transpose() * rectified, std::abs(l.y() - r.y()), d};
}

std::vector<Eigen::Vector2d> StereoGeometry::project(
    Side side, const std::vector<Eigen::Vector3d>& p_left) const {
  const Impl& m = *impl_;
  const int s = static_cast<int>(side);
  std::vector<cv::Point3d> in;
  in.reserve(p_left.size());
  const Eigen::Matrix3d& R = m.c.R;
  std::vector<bool> in_front(p_left.size());
  for (std::size_t i = 0; i < p_left.size(); ++i) {
    const Eigen::Vector3d q = s == 0 ? p_left[i] : Eigen::Vector3d(R * p_left[i] + m.c.T);
    in_front[i] = q.z() > 1e-6 && q.allFinite();
    in.emplace_back(p_left[i].x(), p_left[i].y(), p_left[i].z());
  }
  std::vector<Eigen::Vector2d> result(
      p_left.size(), Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  if (in.empty()) return result;
  std::vector<cv::Point2d> out;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  cv::projectPoints(in, s == 0 ? zero : m.rvec_right, s == 0 ? zero : m.tvec_right, m.K[s], m.D[s],
                    out);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (in_front[i]) result[i] = {out[i].x, out[i].y};
  return result;
}

std::optional<Eigen::Vector2d> StereoGeometry::project(Side side,
                                                       const Eigen::Vector3d& p_left) const {
  const Eigen::Vector2d p = project(side, std::vector<Eigen::Vector3d>{p_left})[0];
  if (!p.allFinite()) return std::nullopt;
  return p;
}

double StereoGeometry::disparity_at(double z) const { return impl_->f * impl_->baseline / z; }

}  // namespace hubot::vision
