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
// in the left camera frame into that arm's own base frame [m] (gold, green: mirrored on the
// Raven, so the two differ), and residual_rms_left/right [m], pairs_left/right (the pairs the
// fit kept) for the record. Through the rig's arm frames (hubot/core/rig.hpp) both place the camera
// in the task frame; camera_in_task checks that they agree.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

#include "hubot/core/rig.hpp"

namespace hubot::vision {

/// The left camera's frame (x right, y down, z along the view): images, and landmarks without
/// hand–eye transforms (with them, hubot::kTaskFrame).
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
  double rms = -1;  ///< reprojection RMS of the calibration [px]; < 0 unknown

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

/// The camera → arm transforms of both arms (index 0 gold/left, 1 green/right), each into the
/// arm's own base frame.
struct HandEye {
  Eigen::Isometry3d camera_to_arm[2] = {Eigen::Isometry3d::Identity(),
                                        Eigen::Isometry3d::Identity()};
  double residual_rms[2] = {-1, -1};  ///< [m]; < 0 unknown
  int pairs[2] = {0, 0};              ///< pairs the fit kept
};

HandEye load_hand_eye(const std::string& path);
void save_hand_eye(const HandEye& h, const std::string& path);

/// Where each arm's hand–eye transform and base frame put the camera in the task frame, and
/// how far the two are apart: at a point 10 cm along the view [m], and in rotation [rad].
struct CameraPlacement {
  Eigen::Isometry3d through_arm[2];
  Eigen::Isometry3d camera_to_task;  ///< the two averaged (position; rotation half-way)
  double apart_m = 0, apart_rad = 0;
};
CameraPlacement place_camera(const HandEye& h, const Rig& rig);
/// The most two arms may disagree on where the camera is: their hand–eye fits and the rig's
/// arm frames belong together.
inline constexpr double kCameraApart_m = 0.005;
inline constexpr double kCameraApart_rad = 3.0 * 3.14159265358979323846 / 180.0;
/// The camera → task-frame transform of a hand-eye file on `rig`; throws VisionError naming
/// `what` when the two arms place the camera further apart than the bounds above (the
/// hand-eye file is not of this rig, or the rig file's arm frames are not the robot's).
Eigen::Isometry3d camera_to_task(const HandEye& h, const Rig& rig, const std::string& what);
/// The green arm's base in the task frame that puts the camera where the gold arm does: the
/// arm-to-arm transform the two hand–eye fits measure (for the rig file).
Eigen::Isometry3d green_base_from_fits(const HandEye& h, const Rig& rig);

}  // namespace hubot::vision
