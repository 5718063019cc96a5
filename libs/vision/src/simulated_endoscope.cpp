#include "hubot/vision/simulated_endoscope.hpp"

#include <cmath>
#include <numbers>

namespace hubot::vision {

StereoCalibration simulated_stereo_calibration() {
  StereoCalibration c;
  c.width = kSimulatedWidth;
  c.height = kSimulatedHeight;
  c.left.K << 310, 0, 321.5, 0, 310.5, 238.0, 0, 0, 1;
  c.right.K << 311.5, 0, 318.0, 0, 311.5, 241.5, 0, 0, 1;
  c.left.D.resize(5);
  c.left.D << -0.16, 0.035, 0.0004, -0.0003, 0.0;
  c.right.D.resize(5);
  c.right.D << -0.155, 0.032, -0.0002, 0.0003, 0.0;
  const double deg = std::numbers::pi / 180;
  c.R = (Eigen::AngleAxisd(0.4 * deg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(-0.3 * deg, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.2 * deg, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
  c.T = Eigen::Vector3d(-0.006, 0.00005, 0.0001);
  return c;
}

HandEye simulated_hand_eye() {
  // The camera's axes in the task frame: image right along task +y, image down along task +x,
  // the view down (task -z); tilted 8° about its x axis; its lens at (0.035, 0.01, 0.024).
  Eigen::Matrix3d axes;
  axes.col(0) = Eigen::Vector3d(0, 1, 0);
  axes.col(1) = Eigen::Vector3d(1, 0, 0);
  axes.col(2) = Eigen::Vector3d(0, 0, -1);
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(8 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = axes * tilt;
  t.translation() = Eigen::Vector3d(0.035, 0.01, 0.024);
  // Each arm's transform is into its own base frame (the simulated Raven's, mirrored): two
  // different transforms that place the camera at one place of the task frame.
  const Rig rig = simulated_rig();
  HandEye h;
  for (std::size_t a = 0; a < 2; ++a) h.camera_to_arm[a] = rig.arms[a].base.inverse() * t;
  h.residual_rms[0] = h.residual_rms[1] = 0;
  return h;
}

}  // namespace hubot::vision
