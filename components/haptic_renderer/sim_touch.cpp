// sim_touch: a simulated Geomagic Touch pair as a haptic device driver. Each stylus is held by
// a simulated hand: a spring (hand stiffness) between where the hand wants the stylus and
// where it is, so the rendered force pushes the stylus off the hand's aim by force/stiffness
// — the hand feels it and yields. The stylus follows with a small lag, stays inside the
// device's workspace, and the force is saturated at the device's peak. Buttons and the handle
// come from the hand. Parameters (key=value): hand_stiffness [N/m], lag [s], max_force [N],
// workspace [m] (half-extents x,y,z of the box around the device origin).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "hubot/haptics/device.hpp"

namespace {

using namespace hubot::haptics;

double number(const std::string& key, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument("sim_touch: " + key + " must be a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got '" + text + "'");
  return v;
}

class SimTouch final : public HapticDevice {
 public:
  explicit SimTouch(const DeviceParams& params) {
    for (const auto& [key, value] : params) {
      if (key == "hand_stiffness") {
        stiffness_ = number(key, value, 10, 5000);
      } else if (key == "lag") {
        lag_ = number(key, value, 1e-4, 1);
      } else if (key == "max_force") {
        max_force_ = number(key, value, 0, 10);
      } else if (key == "workspace") {
        double x, y, z;
        char tail;
        if (std::sscanf(value.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !(x > 0) || !(y > 0) || !(z > 0))
          throw std::invalid_argument("sim_touch: workspace must be three positive half-extents 'x,y,z' [m], got '" + value + "'");
        half_ = Eigen::Vector3d(x, y, z);
      } else {
        throw std::invalid_argument("sim_touch: unknown parameter '" + key +
                                    "' (known: hand_stiffness, lag, max_force, workspace)");
      }
    }
  }

  DeviceReading read() noexcept override {
    DeviceReading r;
    r.valid = true;
    for (std::size_t a = 0; a < 2; ++a) {
      r.masters[a] = hand_.hands[a];
      r.masters[a].position = stylus_[a];
      r.masters[a].orientation = orientation_[a];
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
  double stiffness_ = 150.0;  // a relaxed grip: 2 N moves the stylus 13 mm
  double lag_ = 0.01;
  double max_force_ = 3.3;    // the Touch's peak
  Eigen::Vector3d half_{0.08, 0.06, 0.035};
  HandInput hand_;
  std::array<Eigen::Vector3d, 2> stylus_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Quaterniond, 2> orientation_{Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  std::array<Eigen::Vector3d, 2> force_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

}  // namespace

extern "C" __attribute__((visibility("default"))) int hubot_haptic_abi_version() { return kDeviceAbiVersion; }

extern "C" __attribute__((visibility("default"))) HapticDevice* hubot_haptic_create(const DeviceParams* params, char* error,
                                                                                     std::size_t error_size) {
  try {
    return new SimTouch(params ? *params : DeviceParams{});
  } catch (const std::exception& e) {
    if (error && error_size > 0) {
      std::strncpy(error, e.what(), error_size - 1);
      error[error_size - 1] = '\0';
    }
    return nullptr;
  }
}

extern "C" __attribute__((visibility("default"))) void hubot_haptic_destroy(HapticDevice* device) { delete device; }
