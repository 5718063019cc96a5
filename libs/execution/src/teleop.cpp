#include "hubot/execution/teleop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hubot::execution {

double ButtonJaw::update(bool held, double dt) noexcept {
  const double step = speed_ * std::clamp(dt, 0.0, 0.1);
  grasp_ = held ? std::max(0.0, grasp_ - step) : std::min(open_, grasp_ + step);
  return grasp_;
}

const Eigen::Matrix3d& touch_to_itp() {
  // ITP x (away) = −touch z, ITP y (right) = touch x, ITP z (down) = −touch y.
  static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 0, 0, -1, 1, 0, 0, 0, -1, 0).finished();
  return m;
}

Eigen::Matrix3d rotation_from_row_major(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 9)
    throw std::invalid_argument(what + " needs 9 numbers (a 3×3 rotation, row-major)");
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
  if (!m.allFinite() || (m * m.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      m.determinant() < 0)
    throw std::invalid_argument(what + " is not a rotation");
  return m;
}

Eigen::Vector3d ArmFrames::robot_to_touch(const Eigen::Vector3d& v) const {
  return touch_to_itp().transpose() * (itp_to_robot.transpose() * v);
}

Eigen::Vector3d ArmFrames::touch_to_robot(const Eigen::Vector3d& v) const {
  return itp_to_robot * (touch_to_itp() * v);
}

std::optional<ArmStep> Teleoperation::step(const MasterReading& s) {
  if (!haptics::finite(s)) {
    last_.reset();
    return std::nullopt;
  }
  if (s.clutch) {
    last_.reset();
    return std::nullopt;
  }
  if (!last_) {
    last_ = s;
    clutch_origin_ = s.position;
    return std::nullopt;
  }
  ArmStep out;
  out.dp = scale_ * frames_.touch_to_robot(s.position - last_->position);
  // The stylus rotation since the last reading, expressed in the task frame.
  const Eigen::Quaterniond d_touch =
      (s.orientation.normalized() * last_->orientation.normalized().conjugate()).normalized();
  const Eigen::Matrix3d m = frames_.itp_to_robot * touch_to_itp();
  out.dq = Eigen::Quaterniond(m * d_touch.toRotationMatrix() * m.transpose()).normalized();
  out.dgrasp = s.grasp - last_->grasp;
  last_ = s;
  return out;
}

}  // namespace hubot::execution
