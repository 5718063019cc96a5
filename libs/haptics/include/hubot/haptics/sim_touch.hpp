// A simulated Geomagic Touch pair. Each stylus is held by a simulated hand: a spring (the
// hand's stiffness) between where the hand wants the stylus and where it is, so a rendered
// force pushes the stylus off the hand's aim by force / stiffness — the hand feels it and
// yields. The stylus follows with a small lag, stays inside the device's workspace, and the
// force is saturated at the device's peak. Buttons and the handle come from the hand.
#pragma once

#include <array>

#include "hubot/haptics/device.hpp"

namespace hubot::haptics {

class SimTouch final : public HapticDevice, public SimulatedDevice {
 public:
  struct Options {
    double hand_stiffness = 150.0;  ///< [N/m] the hand's grip
    double lag_s = 0.01;            ///< how long the stylus takes to follow the hand
    double max_force_n = 3.3;       ///< the device's peak force: larger ones are saturated
    Eigen::Vector3d half_extent{0.08, 0.06,
                                0.035};  ///< [m] the stylus's box around the device origin
  };
  /// Throws std::invalid_argument for a stiffness, lag or extent that is not positive.
  explicit SimTouch(const Options& o);

  SimulatedDevice* simulation() noexcept override { return this; }
  DeviceReading read() noexcept override;
  void write_forces(const std::array<Eigen::Vector3d, 2>& forces) noexcept override;
  void step(double dt) noexcept override;
  /// A hand with no sensible aim (not finite) keeps its last one.
  void hands(const HandInput& in) override;

 private:
  Options o_;
  HandInput hand_;
  std::array<Eigen::Vector3d, 2> stylus_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Quaterniond, 2> orientation_{Eigen::Quaterniond::Identity(),
                                                 Eigen::Quaterniond::Identity()};
  std::array<Eigen::Vector3d, 2> force_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

}  // namespace hubot::haptics
