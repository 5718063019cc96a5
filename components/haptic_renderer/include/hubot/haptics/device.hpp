// The haptic device interface: how the haptic_renderer owns the two masters. A driver is a
// shared library `libhubot_haptic_<name>.so` on the component search path (a driver of kind
// "haptic", hubot/runtime/driver.hpp) that exports the C functions below; the renderer loads it
// by name (parameter `device`) with the settings of `device_params`, checked against the
// driver's own declaration (`hubot_driver_spec`), so a driver for real Geomagic Touch devices
// (OpenHaptics, not in Debian) plugs in without touching the renderer. Plain C++ and Eigen.
//
// Contract: read() and write_forces() are called once per renderer cycle (1 kHz) from one
// thread and must not block or allocate; a driver with its own servo loop (the OpenHaptics
// scheduler) exchanges with it through its own lock-free buffer. write_forces() is the
// renderer's last word: the driver clamps again to what its device can do, and sends no force
// to a master that is not valid.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hubot/component.hpp"

namespace hubot::haptics {

inline constexpr int kDeviceAbiVersion = 2;

/// Why a master is not valid (each master on its own). The values are those of the
/// hubot::msg::MasterFault the master state carries (told the surgeon by
/// hubot::execution::master_fault_text).
enum class MasterFault : std::uint8_t {
  kNone = 0,
  kNotAnswering = 1,   ///< unplugged, or its link failed (a communication error)
  kNotCalibrated = 2,  ///< it needs its calibration (the stylus into its inkwell)
  kOverheated = 3,     ///< its motors are too warm: no force until they cool
  kSafetyCutout = 4,   ///< the device cut its force (too large a force or velocity)
  kOutOfReach = 5,     ///< a reading where no stylus can be (set by the renderer)
};
struct MasterReading {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< stylus tip [m], touch frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;                                    ///< handle opening [rad]
  bool button1 = false, button2 = false;
  bool valid = false;                                  ///< calibrated, answering, cool
  MasterFault fault = MasterFault::kNotAnswering;      ///< why not, when not valid
};

struct DeviceReading {
  std::array<MasterReading, 2> masters;  ///< 0 left, 1 right
  bool valid() const { return masters[0].valid && masters[1].valid; }
};

/// What a simulated surgeon's hands do (simulated devices only).
struct HandInput {
  std::array<MasterReading, 2> hands;  ///< where each hand holds its stylus, grasp, buttons
};

/// The part of a simulated device that real ones do not have: it is moved by simulated hands
/// and advanced by the graph's clock. Off the production interface: a real driver has none.
class SimulatedDevice {
 public:
  virtual ~SimulatedDevice() = default;
  /// Advances the simulation by `dt` [s].
  virtual void step(double dt) noexcept = 0;
  virtual void hands(const HandInput& in) = 0;
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  virtual DeviceReading read() noexcept = 0;
  /// Forces [N] in the touch frame, per master.
  virtual void write_forces(const std::array<Eigen::Vector3d, 2>& forces) noexcept = 0;
  /// A simulated device's simulation; null for a real one.
  virtual SimulatedDevice* simulation() noexcept { return nullptr; }
};

}  // namespace hubot::haptics

extern "C" {
/// The driver's ABI version (kDeviceAbiVersion).
int hubot_haptic_abi_version();
/// A device from its parameters (its declaration's, checked; defaults filled in); nullptr with
/// `error` filled (NUL-terminated) on failure.
hubot::haptics::HapticDevice* hubot_haptic_create(const hubot::ParamMap* params, char* error, std::size_t error_size);
void hubot_haptic_destroy(hubot::haptics::HapticDevice* device);
}

/// Registers `Class` (a constructor taking the checked `const hubot::ParamMap&`, throwing
/// std::exception to refuse) and `spec_of()` (its name and parameters, a hubot::ComponentSpec)
/// as the haptic device of this shared library: the four entry points above.
#define HUBOT_REGISTER_HAPTIC_DEVICE(Class, spec_of)                                                                                \
  extern "C" __attribute__((visibility("default"))) void hubot_driver_spec(::hubot::ComponentSpec* spec) { *spec = spec_of(); } \
  extern "C" __attribute__((visibility("default"))) int hubot_haptic_abi_version() { return ::hubot::haptics::kDeviceAbiVersion; } \
  extern "C" __attribute__((visibility("default"))) ::hubot::haptics::HapticDevice* hubot_haptic_create(                     \
      const ::hubot::ParamMap* params, char* error, std::size_t error_size) {                                                \
    try {                                                                                                                   \
      if (!params) throw std::invalid_argument("no parameters");                                                             \
      return new Class(*params);                                                                                             \
    } catch (const std::exception& e) {                                                                                      \
      if (error && error_size > 0) {                                                                                         \
        std::strncpy(error, e.what(), error_size - 1);                                                                       \
        error[error_size - 1] = '\0';                                                                                        \
      }                                                                                                                      \
      return nullptr;                                                                                                        \
    }                                                                                                                        \
  }                                                                                                                          \
  extern "C" __attribute__((visibility("default"))) void hubot_haptic_destroy(::hubot::haptics::HapticDevice* device) { delete device; }
