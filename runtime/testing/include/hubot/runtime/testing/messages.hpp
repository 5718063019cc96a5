// Messages the component tests make again and again.
#pragma once

#include <Eigen/Core>

#include "hubot/idl/msgs.hpp"

namespace hubot::testing {

/// A valid robot state with each arm's tool at its position (task frame), no rotation, the jaw
/// at `grasp`.
inline msg::RobotState robot_at(const Eigen::Vector3d& left, const Eigen::Vector3d& right,
                                double grasp = 0.0) {
  msg::RobotState s;
  s.valid(true);
  const Eigen::Vector3d at[2] = {left, right};
  for (std::size_t a = 0; a < 2; ++a) {
    s.arms()[a].tip().position().x(at[a].x());
    s.arms()[a].tip().position().y(at[a].y());
    s.arms()[a].tip().position().z(at[a].z());
    s.arms()[a].tip().orientation().w(1);
    s.arms()[a].grasp(grasp);
  }
  return s;
}

}  // namespace hubot::testing
