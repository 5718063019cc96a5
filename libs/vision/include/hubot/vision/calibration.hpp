// The stereo endoscope's calibration and the hand–eye transforms, in OpenCV's file format
// (cv::FileStorage YAML), so OpenCV users' tools read and write the same files. Plain Eigen in
// the interface; OpenCV only inside.
//
// Stereo file nodes: image_width, image_height, K1, D1, K2, D2, R, T (and optionally rms):
// K 3×3 camera matrices [px], D distortion coefficients in OpenCV's order (k1 k2 p1 p2 [k3
// [k4 k5 k6 [s1 s2 s3 s4 [τx τy]]]]), and x_right = R·x_left + T with T in metres — exactly what
// cv::stereoCalibrate returns.
//
// Hand–eye file nodes: T_left_camera and T_right_camera, 4×4 rigid transforms that map a point
// in the left camera frame into that arm's robot frame [m], and residual_rms_left/right [m],
// pairs_left/right (the pairs the fit kept) for the record.
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hubot::vision {

/// The left camera's frame (x right, y down, z along the view): images, and landmarks without
/// hand–eye transforms (with them, hubot::kRobotFrame).
inline constexpr const char* kCameraFrame = "left_camera";

/// A calibration or image that cannot be used; the message names the file and the node.
class VisionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One pinhole camera with lens distortion.
struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< [fx 0 cx; 0 fy cy; 0 0 1] [px]
  Eigen::VectorXd D = Eigen::VectorXd::Zero(5);     ///< OpenCV's distortion coefficients
};

struct StereoCalibration {
  int width = 0, height = 0;  ///< image size [px]
  Camera left, right;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< x_right = R·x_left + T
  Eigen::Vector3d T = Eigen::Vector3d::Zero();      ///< [m]
  double rms = -1;                                   ///< reprojection RMS of the calibration [px]; < 0 unknown

  double baseline() const { return T.norm(); }
};

/// Throws VisionError naming `what` and the fault: sizes, focal lengths, principal points,
/// distortion count, R a rotation, T finite and between 0.5 mm and 1 m long.
void check_stereo_calibration(const StereoCalibration& c, const std::string& what);

/// Reads a stereo calibration file; throws VisionError naming the file and the node (missing,
/// wrong matrix shape, not finite, implausible).
StereoCalibration load_stereo_calibration(const std::string& path);
/// Writes it (under a temporary name, renamed into place); throws VisionError.
void save_stereo_calibration(const StereoCalibration& c, const std::string& path);

/// The camera → robot transforms of both arms (index 0 left, 1 right).
struct HandEye {
  Eigen::Isometry3d camera_to_arm[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  double residual_rms[2] = {-1, -1};  ///< [m]; < 0 unknown
  int pairs[2] = {0, 0};              ///< pairs the fit kept

  /// A site (seen by both arms' frames, which Hubot treats as one robot frame): the mean of
  /// its place through each arm's transform.
  Eigen::Vector3d site_to_robot(const Eigen::Vector3d& p_camera) const {
    return 0.5 * (camera_to_arm[0] * p_camera + camera_to_arm[1] * p_camera);
  }
};

HandEye load_hand_eye(const std::string& path);
void save_hand_eye(const HandEye& h, const std::string& path);

}  // namespace hubot::vision
