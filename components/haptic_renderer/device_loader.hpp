// Loads a haptic device driver (libhubot_haptic_<name>.so) from the component search path.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hubot/haptics/device.hpp"

namespace hubot::haptics {

/// The device and the library it came from, closed in the right order.
class LoadedDevice {
 public:
  /// Throws std::runtime_error naming the driver, the folders searched and what went wrong.
  LoadedDevice(const std::string& name, const DeviceParams& params, const std::vector<std::string>& dirs);
  ~LoadedDevice();
  LoadedDevice(const LoadedDevice&) = delete;
  LoadedDevice& operator=(const LoadedDevice&) = delete;
  HapticDevice& operator*() const { return *device_; }
  HapticDevice* operator->() const { return device_; }
  const std::string& path() const { return path_; }

 private:
  void* handle_ = nullptr;
  HapticDevice* device_ = nullptr;
  void (*destroy_)(HapticDevice*) = nullptr;
  std::string path_;
};

}  // namespace hubot::haptics
