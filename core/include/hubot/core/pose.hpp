// One arm's pose, one step of it and one point of its guiding path: the vocabulary every
// library that moves the robot shares (the execution phase, the Raven link, the views of the
// path). Plain Eigen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string_view>
#include <vector>

namespace hubot {

/// The task frame: of robot states and commands above the Raven bridge, paths, landmarks and
/// the scene. Each arm has its own base frame; the bridge maps between the two
/// (hubot/core/rig.hpp).
inline constexpr std::string_view kTaskFrame = "task";

/// Whether positions stamped with `frame_id` are task-frame positions: the task frame, or no
/// frame given. Landmarks in a camera's frame (before hand-eye calibration) are not.
inline bool in_task_frame(std::string_view frame_id) {
  return frame_id.empty() || frame_id == kTaskFrame;
}

/// One arm's tool in a frame (the task frame, or the arm's own base frame at the Raven link):
/// position [m], orientation, jaw opening [rad].
struct ArmPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;
};

/// One step of an arm in a frame: position step [m], rotation step applied as `Q = dq · Q`,
/// jaw step [rad].
struct ArmStep {
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  double dgrasp = 0;
};

/// A pose every number of which is finite, with an orientation that can be one (a quaternion
/// of about unit length: near zero it is no rotation). An input that is not is invalid.
inline bool finite(const ArmPose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite() && std::isfinite(p.grasp) &&
         p.orientation.coeffs().norm() > 0.5;
}

/// The same of a step.
inline bool finite(const ArmStep& s) {
  return s.dp.allFinite() && s.dq.coeffs().allFinite() && std::isfinite(s.dgrasp) &&
         s.dq.coeffs().norm() > 0.5;
}

/// The pose a fraction `f` of the way from `a` to `b`: position and jaw linear, orientation by
/// slerp (of unit length).
inline ArmPose interpolate(const ArmPose& a, const ArmPose& b, double f) {
  ArmPose p;
  p.position = a.position + f * (b.position - a.position);
  p.orientation = a.orientation.slerp(f, b.orientation).normalized();
  p.grasp = a.grasp + f * (b.grasp - a.grasp);
  return p;
}

/// One point of one arm's guiding path, task frame (the learner's regression; the arbiter, the
/// renderer and the views read it from the topic with hubot::from_msg, hubot/idl/msg_eigen.hpp).
struct PathPoint {
  double t = 0;                                        ///< time from the start of its surgeme [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;  ///< [rad]
  unsigned surgeme = 0;
  bool automated = false;                                ///< AUTOMATED surgeme (else MANUAL)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of the position [m²]
};
using ArmPath = std::vector<PathPoint>;

}  // namespace hubot
