// The haptic device interface: how the haptic_renderer owns the two masters. A driver is a
// shared library `libhubot_haptic_<name>.so` on the component search path that exports the
// three C functions below; the renderer loads it by name (parameter `device`), so a driver for
// real Geomagic Touch devices (OpenHaptics, not in Debian) plugs in without touching the
// renderer. Plain C++ and Eigen; no DDS.
//
// Contract: read() and write_forces() are called once per renderer cycle (1 kHz) from one
// thread and must not block or allocate; a driver with its own servo loop (the OpenHaptics
// scheduler) exchanges with it through its own lock-free buffer. write_forces() is the
// renderer's last word: the driver clamps again to what its device can do.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hubot::haptics {

inline constexpr int kDeviceAbiVersion = 1;

struct MasterReading {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< stylus tip [m], touch frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;                                    ///< handle opening [rad]
  bool button1 = false, button2 = false;
};

struct DeviceReading {
  std::array<MasterReading, 2> masters;  ///< 0 left, 1 right
  bool valid = false;                    ///< both devices calibrated and answering
};

/// What the simulated hands do (simulated devices only; real drivers ignore it).
struct HandInput {
  std::array<MasterReading, 2> hands;  ///< where each hand holds its stylus, grasp, buttons
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  virtual DeviceReading read() noexcept = 0;
  /// Forces [N] in the touch frame, per master.
  virtual void write_forces(const std::array<Eigen::Vector3d, 2>& forces) noexcept = 0;
  /// A simulated device advances by `dt` [s]; a real one runs on its own and ignores this.
  virtual void step(double /*dt*/) noexcept {}
  virtual void hands(const HandInput& /*in*/) {}
};

using DeviceParams = std::vector<std::pair<std::string, std::string>>;

}  // namespace hubot::haptics

extern "C" {
/// The driver's ABI version (kDeviceAbiVersion).
int hubot_haptic_abi_version();
/// A device from "key=value" parameters; nullptr with `error` filled (NUL-terminated) on failure.
hubot::haptics::HapticDevice* hubot_haptic_create(const hubot::haptics::DeviceParams* params, char* error,
                                                  std::size_t error_size);
void hubot_haptic_destroy(hubot::haptics::HapticDevice* device);
}
