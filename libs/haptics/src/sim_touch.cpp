#include "hubot/haptics/sim_touch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hubot::haptics {

SimTouch::SimTouch(const Options& o) : o_(o) {
  if (!(o.hand_stiffness > 0) || !(o.lag_s > 0) || !(o.max_force_n >= 0) ||
      !(o.half_extent.minCoeff() > 0))
    throw std::invalid_argument(
        "sim_touch: the hand's stiffness, the lag and the workspace must be positive");
}

DeviceReading SimTouch::read() noexcept {
  DeviceReading r;
  for (std::size_t a = 0; a < 2; ++a) {
    r.masters[a] = hand_.hands[a];
    r.masters[a].position = stylus_[a];
    r.masters[a].orientation = orientation_[a];
    r.masters[a].valid = true;
    r.masters[a].fault = MasterFault::kNone;
  }
  return r;
}

void SimTouch::write_forces(const std::array<Eigen::Vector3d, 2>& f) noexcept {
  for (std::size_t a = 0; a < 2; ++a) {
    Eigen::Vector3d v = f[a].allFinite() ? f[a] : Eigen::Vector3d::Zero();
    if (v.norm() > o_.max_force_n) v *= o_.max_force_n / v.norm();
    force_[a] = v;
  }
}

void SimTouch::step(double dt) noexcept {
  const double k = 1.0 - std::exp(-std::max(0.0, dt) / o_.lag_s);
  for (std::size_t a = 0; a < 2; ++a) {
    const Eigen::Vector3d aim = hand_.hands[a].position + force_[a] / o_.hand_stiffness;
    stylus_[a] += k * (aim - stylus_[a]);
    stylus_[a] = stylus_[a].cwiseMax(-o_.half_extent).cwiseMin(o_.half_extent);
    orientation_[a] = orientation_[a].slerp(k, hand_.hands[a].orientation).normalized();
  }
}

void SimTouch::hands(const HandInput& in) {
  for (std::size_t a = 0; a < 2; ++a) {
    const MasterReading& h = in.hands[a];
    if (!finite(h)) continue;
    hand_.hands[a] = h;
    hand_.hands[a].orientation.normalize();
  }
}

}  // namespace hubot::haptics
