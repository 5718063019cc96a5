// Loads a haptic device driver (libhubot_haptic_<name>.so, a driver of kind "haptic") from the
// component search path, with its settings checked against the driver's own declaration.
#pragma once

#include <string>
#include <vector>

#include "hubot/haptics/device.hpp"

namespace hubot::haptics {

/// The device and the library it came from, closed in the right order.
class LoadedDevice {
 public:
  /// `settings`: "key=value" (the renderer's device_params). Throws std::runtime_error naming
  /// the driver, the folders searched, the setting or what else went wrong.
  LoadedDevice(const std::string& name, const std::vector<std::string>& settings, const std::vector<std::string>& dirs);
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
