// One arm's pose and one step of it: the vocabulary every library that moves the robot shares
// (the execution phase, the Raven link). Plain Eigen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hubot {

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
