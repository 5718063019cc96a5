// One arm's pose and one step of it: the vocabulary every library that moves the robot shares
// (the execution phase, the Raven link). Plain Eigen.
#pragma once

#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hubot {

/// The robot frame of states, paths and landmarks (both arms' frames are taken as one).
inline constexpr std::string_view kRobotFrame = "raven_base";

/// Whether positions stamped with `frame_id` are robot-frame positions: the robot frame, or no
/// frame given. Landmarks in a camera's frame (before hand-eye calibration) are not.
inline bool in_robot_frame(std::string_view frame_id) { return frame_id.empty() || frame_id == kRobotFrame; }

/// One arm's tool in the arm's frame: position [m], orientation, jaw opening [rad].
struct ArmPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;
};

/// One step of an arm in its frame: position step [m], rotation step applied as `Q = dq · Q`,
/// jaw step [rad].
struct ArmStep {
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  double dgrasp = 0;
};

}  // namespace hubot
