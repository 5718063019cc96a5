// The haptic masters as plain C++ and Eigen (no DDS, no plugin machinery): what a master reads
// (MasterReading, the one reading of a stylus the renderer, the arbiter and teleoperation
// share), why a master is not valid, and the device interface a driver implements. The driver
// ABI through which the haptic_renderer loads a device by name is the renderer's
// (hubot/haptic_renderer/driver.hpp).
//
// Contract: read() and write_forces() are called once per renderer cycle (1 kHz) from one
// thread and must not block or allocate; a driver with its own servo loop (the OpenHaptics
// scheduler) exchanges with it through its own lock-free buffer. write_forces() is the
// renderer's last word: the driver clamps again to what its device can do, and sends no force
// to a master that is not valid.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

#include "hubot/core/pose.hpp"

namespace hubot::haptics {

/// Why a master is not valid (each master on its own). The values are those of the
/// hubot::msg::MasterFault the master state carries.
enum class MasterFault : std::uint8_t {
  kNone = 0,
  kNotAnswering = 1,   ///< unplugged, or its link failed (a communication error)
  kNotCalibrated = 2,  ///< it needs its calibration (the stylus into its inkwell)
  kOverheated = 3,     ///< its motors are too warm: no force until they cool
  kSafetyCutout = 4,   ///< the device cut its force (too large a force or velocity)
  kOutOfReach = 5,     ///< a reading where no stylus can be (set by the renderer)
};

/// What is wrong with a master, by its fault's value, as the surgeon is told; "" for 0 or a
/// value not known.
std::string_view master_fault_text(int fault);

/// One master's stylus: as the device reports it (position, orientation, handle, buttons,
/// validity), and as the master state carries it to the arbiter (with the clutch).
struct MasterReading {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< stylus tip [m], touch frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double grasp = 0;  ///< handle opening [rad]
  bool button1 = false, button2 = false;
  /// Held: the master moves without the robot. Not the device's: the renderer sets it from
  /// the button its graph names (clutch_button).
  bool clutch = false;
  bool valid = false;                              ///< calibrated, answering, cool
  MasterFault fault = MasterFault::kNotAnswering;  ///< why not, when not valid
};

/// Every number finite and an orientation that can be one (hubot::finite of its pose).
inline bool finite(const MasterReading& m) {
  return hubot::finite(ArmPose{m.position, m.orientation, m.grasp});
}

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
