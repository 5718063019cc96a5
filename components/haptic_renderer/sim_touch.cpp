// sim_touch: a simulated Geomagic Touch pair as a haptic device driver. Each stylus is held by
// a simulated hand: a spring (hand stiffness) between where the hand wants the stylus and
// where it is, so the rendered force pushes the stylus off the hand's aim by force/stiffness
// — the hand feels it and yields. The stylus follows with a small lag, stays inside the
// device's workspace, and the force is saturated at the device's peak. Buttons and the handle
// come from the hand. Its parameters are declared in hubot_driver_spec.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "hubot/haptics/device.hpp"

namespace {

using namespace hubot::haptics;

class SimTouch final : public HapticDevice, public SimulatedDevice {
 public:
  explicit SimTouch(const hubot::ParamMap& p)
      : stiffness_(std::get<double>(p.at("hand_stiffness"))),
        lag_(std::get<double>(p.at("lag"))),
        max_force_(std::get<double>(p.at("max_force"))) {
    const auto& w = std::get<std::vector<double>>(p.at("workspace"));
    half_ = Eigen::Vector3d(w.at(0), w.at(1), w.at(2));
  }

  SimulatedDevice* simulation() noexcept override { return this; }

  DeviceReading read() noexcept override {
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
  void write_forces(const std::array<Eigen::Vector3d, 2>& f) noexcept override {
    for (std::size_t a = 0; a < 2; ++a) {
      Eigen::Vector3d v = f[a].allFinite() ? f[a] : Eigen::Vector3d::Zero();
      if (v.norm() > max_force_) v *= max_force_ / v.norm();
      force_[a] = v;
    }
  }

  void step(double dt) noexcept override {
    const double k = 1.0 - std::exp(-std::max(0.0, dt) / lag_);
    for (std::size_t a = 0; a < 2; ++a) {
      const Eigen::Vector3d aim = hand_.hands[a].position + force_[a] / stiffness_;
      stylus_[a] += k * (aim - stylus_[a]);
      stylus_[a] = stylus_[a].cwiseMax(-half_).cwiseMin(half_);
      orientation_[a] = orientation_[a].slerp(k, hand_.hands[a].orientation).normalized();
    }
  }

  void hands(const HandInput& in) override {
    for (std::size_t a = 0; a < 2; ++a) {
      const MasterReading& h = in.hands[a];
      if (!h.position.allFinite() || !h.orientation.coeffs().allFinite() || !std::isfinite(h.grasp) ||
          h.orientation.coeffs().norm() < 0.5)
        continue;  // a hand with no sensible aim keeps its last one
      hand_.hands[a] = h;
      hand_.hands[a].orientation.normalize();
    }
  }

 private:
  double stiffness_;
  double lag_;
  double max_force_;
  Eigen::Vector3d half_{0.08, 0.06, 0.035};
  HandInput hand_;
  std::array<Eigen::Vector3d, 2> stylus_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Quaterniond, 2> orientation_{Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  std::array<Eigen::Vector3d, 2> force_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};


hubot::ComponentSpec driver_spec() {
  return hubot::ComponentSpec("sim_touch", "two simulated Geomagic Touch masters, each held by a simulated hand (topic sim/hands)")
      .param_double("hand_stiffness", 150.0, "N/m", {10, 5000}, "the hand's grip: 2 N moves a stylus held at 150 N/m by 13 mm")
      .param_double("lag", 0.01, "s", {1e-4, 1}, "how long the stylus takes to follow the hand")
      .param_double("max_force", 3.3, "N", {0, 10}, "the device's peak force: larger ones are saturated")
      .param_doubles("workspace", {0.08, 0.06, 0.035}, "m", {1e-3, 1}, "half-extents x, y, z of the stylus's box around the device origin", 3);
}
}  // namespace

HUBOT_REGISTER_HAPTIC_DEVICE(SimTouch, driver_spec)
