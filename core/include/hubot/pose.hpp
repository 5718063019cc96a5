// One arm's pose and one step of it: the vocabulary every library that moves the robot shares
// (the execution phase, the Raven link). Plain Eigen.
#pragma once

#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hubot {

/// The task frame: of robot states and commands above the Raven bridge, paths, landmarks and
/// the scene. Each arm has its own base frame; the bridge maps between the two (hubot/rig.hpp).
inline constexpr std::string_view kTaskFrame = "task";

/// Whether positions stamped with `frame_id` are task-frame positions: the task frame, or no
/// frame given. Landmarks in a camera's frame (before hand-eye calibration) are not.
inline bool in_task_frame(std::string_view frame_id) { return frame_id.empty() || frame_id == kTaskFrame; }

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

}  // namespace hubot
