// Calibration files through cv::FileStorage, every node checked before it is used.
#include "hubot/vision/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <optional>

#include "hubot/core/files.hpp"

namespace hubot::vision {

namespace {

constexpr std::size_t kMaxCalibrationBytes = 1u << 20;

/// An opened file's nodes, each read with its place named on failure.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    if (const std::string why = files::refuse_input(path, kMaxCalibrationBytes); !why.empty())
      throw VisionError(why);
    try {
      fs_.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_AUTO);
    } catch (const cv::Exception& e) {
      throw VisionError(path + ": not an OpenCV FileStorage file (" + std::string(e.msg) + ")");
    }
    if (!fs_.isOpened()) throw VisionError(path + ": cannot be read as an OpenCV FileStorage file");
  }

  [[noreturn]] void fail(const std::string& node, const std::string& why) const {
    throw VisionError(path_ + ": node '" + node + "' " + why);
  }

  cv::FileNode need(const std::string& node) const {
    cv::FileNode n = fs_[node];
    if (n.empty() || n.isNone()) fail(node, "is missing");
    return n;
  }

  int integer(const std::string& node, int lo, int hi) const {
    const cv::FileNode n = need(node);
    if (!n.isInt()) fail(node, "must be an integer");
    const int v = static_cast<int>(n);
    if (v < lo || v > hi)
      fail(node, "is " + std::to_string(v) + ", outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
    return v;
  }

  std::optional<double> optional_real(const std::string& node) const {
    const cv::FileNode n = fs_[node];
    if (n.empty() || n.isNone()) return std::nullopt;
    if (!n.isReal() && !n.isInt()) fail(node, "must be a number");
    return static_cast<double>(n);
  }

  /// A matrix of `rows`×`cols` (0: any count), every element finite.
  Eigen::MatrixXd matrix(const std::string& node, int rows, int cols) const {
    const cv::FileNode n = need(node);
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      fail(node, "is not an opencv-matrix");
    }
    if (m.empty()) fail(node, "is not an opencv-matrix (give rows, cols, dt and data)");
    // dt u (8-bit) would truncate 320.5 to 255: a calibration is in floating point.
    if (m.depth() != CV_64F && m.depth() != CV_32F)
      fail(node, "has dt '" + n["dt"].string() +
                     "': a calibration's numbers are floating point (dt: d, or f)");
    if (m.channels() != 1) fail(node, "must have one channel");
    if ((rows && m.rows != rows) || (cols && m.cols != cols))
      fail(node, "is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", must be " +
                     (rows ? std::to_string(rows) : std::string("N")) + "x" +
                     (cols ? std::to_string(cols) : std::string("N")));
    m.convertTo(m, CV_64F);
    Eigen::MatrixXd e;
    cv::cv2eigen(m, e);
    if (!e.allFinite()) fail(node, "has an element that is not finite");
    return e;
  }

  /// A vector given as 1×N or N×1.
  Eigen::VectorXd vector(const std::string& node) const {
    Eigen::MatrixXd m = matrix(node, 0, 0);
    if (m.rows() != 1 && m.cols() != 1)
      fail(node,
           "must be 1xN or Nx1, is " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
    return Eigen::Map<Eigen::VectorXd>(m.data(), m.size());
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  cv::FileStorage fs_;
};

bool is_rotation(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-4 &&
         std::abs(R.determinant() - 1.0) < 1e-4;
}

void check_camera(const Camera& c, int width, int height, const std::string& what) {
  const Eigen::Matrix3d& K = c.K;
  if (!K.allFinite() || !(K(0, 0) > 0) || !(K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 ||
      K(2, 1) != 0 || K(2, 2) != 1)
    throw VisionError(what + " is not a camera matrix [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  if (K(0, 2) < 0 || K(0, 2) > width || K(1, 2) < 0 || K(1, 2) > height)
    throw VisionError(what + ": the principal point lies outside the " + std::to_string(width) +
                      "x" + std::to_string(height) + " image");
  const auto n = c.D.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    throw VisionError(what + ": " + std::to_string(n) +
                      " distortion coefficients (OpenCV takes 4, 5, 8, 12 or 14)");
  if (!c.D.allFinite()) throw VisionError(what + ": a distortion coefficient is not finite");
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

/// Writes through a temporary file beside `path` (a failure leaves what was there).
template <class Fill>
void write_storage(const std::string& path, Fill fill) {
  const std::string tmp = files::writing_path(path);
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw VisionError(path + ": cannot be written");
    fill(fs);
    fs.release();
  } catch (const cv::Exception& e) {
    std::remove(tmp.c_str());
    throw VisionError(path + ": cannot be written (" + std::string(e.msg) + ")");
  }
  if (tmp != path) {
    std::string why;
    if (!files::put_in_place(tmp, path, &why)) throw VisionError(path + ": " + why);
  }
}

Eigen::Isometry3d rigid(const Reader& r, const std::string& node) {
  const Eigen::Matrix4d m = r.matrix(node, 4, 4);
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    r.fail(node, "must end with the row [0, 0, 0, 1]");
  if (!is_rotation(m.topLeftCorner<3, 3>()))
    r.fail(node, "has a top-left 3x3 that is not a rotation");
  if (m.topRightCorner<3, 1>().norm() > 2.0)
    r.fail(node, "moves points by more than 2 m: is it in millimetres? (metres)");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

}  // namespace

void check_stereo_calibration(const StereoCalibration& c, const std::string& what) {
  if (c.width < 16 || c.height < 16 || c.width > 16384 || c.height > 16384)
    throw VisionError(what + ": image size " + std::to_string(c.width) + "x" +
                      std::to_string(c.height) + " is not plausible");
  check_camera(c.left, c.width, c.height, what + ": K1/D1");
  check_camera(c.right, c.width, c.height, what + ": K2/D2");
  if (!is_rotation(c.R)) throw VisionError(what + ": R is not a rotation");
  if (!c.T.allFinite()) throw VisionError(what + ": T is not finite");
  if (c.T.norm() < 5e-4 || c.T.norm() > 1.0)
    throw VisionError(what + ": T is " + std::to_string(c.T.norm()) +
                      " m long (the baseline, in metres, must be 0.5 mm to 1 m" +
                      (c.T.norm() < 5e-4 ? "; the same views on both sides?)" : ")"));
  // x_right = R x_left + T: the right camera's centre, in the left camera's frame, is -Rᵀ T,
  // and lies to the right (+x). Else the views are swapped, and triangulation is refused.
  const Eigen::Vector3d right_centre = -c.R.transpose() * c.T;
  if (!(right_centre.x() > 0))
    throw VisionError(
        what + ": the right camera is not to the right of the left one (its centre is at x = " +
        std::to_string(right_centre.x()) +
        " m in the left camera's frame): are the left and right views swapped?");
}

StereoCalibration load_stereo_calibration(const std::string& path) {
  const Reader r(path);
  StereoCalibration c;
  c.width = r.integer("image_width", 16, 16384);
  c.height = r.integer("image_height", 16, 16384);
  c.left.K = r.matrix("K1", 3, 3);
  c.left.D = r.vector("D1");
  c.right.K = r.matrix("K2", 3, 3);
  c.right.D = r.vector("D2");
  c.R = r.matrix("R", 3, 3);
  const Eigen::VectorXd T = r.vector("T");
  if (T.size() != 3) r.fail("T", "must hold 3 numbers, holds " + std::to_string(T.size()));
  c.T = T;
  if (const auto rms = r.optional_real("rms")) c.rms = *rms;
  check_stereo_calibration(c, path);
  return c;
}

void save_stereo_calibration(const StereoCalibration& c, const std::string& path) {
  check_stereo_calibration(c, path);
  write_storage(path, [&](cv::FileStorage& fs) {
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "K1" << to_cv(c.left.K) << "D1" << to_cv(c.left.D.transpose());
    fs << "K2" << to_cv(c.right.K) << "D2" << to_cv(c.right.D.transpose());
    fs << "R" << to_cv(c.R) << "T" << to_cv(c.T);
    if (c.rms >= 0) fs << "rms" << c.rms;
  });
}

HandEye load_hand_eye(const std::string& path) {
  const Reader r(path);
  HandEye h;
  h.camera_to_arm[0] = rigid(r, "T_left_camera");
  h.camera_to_arm[1] = rigid(r, "T_right_camera");
  if (const auto v = r.optional_real("residual_rms_left")) h.residual_rms[0] = *v;
  if (const auto v = r.optional_real("residual_rms_right")) h.residual_rms[1] = *v;
  if (const auto v = r.optional_real("pairs_left")) h.pairs[0] = static_cast<int>(*v);
  if (const auto v = r.optional_real("pairs_right")) h.pairs[1] = static_cast<int>(*v);
  return h;
}

void save_hand_eye(const HandEye& h, const std::string& path) {
  write_storage(path, [&](cv::FileStorage& fs) {
    fs << "T_left_camera" << to_cv(h.camera_to_arm[0].matrix()) << "T_right_camera"
       << to_cv(h.camera_to_arm[1].matrix());
    fs << "residual_rms_left" << h.residual_rms[0] << "residual_rms_right" << h.residual_rms[1];
    fs << "pairs_left" << h.pairs[0] << "pairs_right" << h.pairs[1];
  });
}

}  // namespace hubot::vision

namespace hubot::vision {

CameraPlacement place_camera(const HandEye& h, const Rig& rig) {
  CameraPlacement c;
  for (std::size_t a = 0; a < 2; ++a) c.through_arm[a] = rig.arms[a].base * h.camera_to_arm[a];
  const Eigen::Quaterniond q0(c.through_arm[0].linear()), q1(c.through_arm[1].linear());
  c.camera_to_task = Eigen::Isometry3d::Identity();
  c.camera_to_task.linear() = q0.slerp(0.5, q1).normalized().toRotationMatrix();
  c.camera_to_task.translation() =
      0.5 * (c.through_arm[0].translation() + c.through_arm[1].translation());
  const Eigen::Vector3d ahead(0, 0, 0.1);  // where the tools work, 10 cm along the view
  c.apart_m = (c.through_arm[0] * ahead - c.through_arm[1] * ahead).norm();
  c.apart_rad = q0.angularDistance(q1);
  return c;
}

Eigen::Isometry3d camera_to_task(const HandEye& h, const Rig& rig, const std::string& what) {
  const CameraPlacement c = place_camera(h, rig);
  if (!(c.apart_m <= kCameraApart_m) || !(c.apart_rad <= kCameraApart_rad)) {
    char msg[160];
    std::snprintf(
        msg, sizeof msg,
        "the gold and green arms place the camera %.1f mm and %.1f° apart (at most %.0f mm, %.0f°)",
        c.apart_m * 1e3, c.apart_rad * 180 / M_PI, kCameraApart_m * 1e3,
        kCameraApart_rad * 180 / M_PI);
    throw VisionError(
        what + ": " + msg + " on the rig '" + rig.name +
        "': the hand-eye file is not of this rig, or the rig file's arm frames are not the robot's "
        "(hubot calibrate hand-eye --rig prints the green base the fits measure)");
  }
  return c.camera_to_task;
}

Eigen::Isometry3d green_base_from_fits(const HandEye& h, const Rig& rig) {
  return rig.arms[0].base * h.camera_to_arm[0] * h.camera_to_arm[1].inverse();
}

}  // namespace hubot::vision
