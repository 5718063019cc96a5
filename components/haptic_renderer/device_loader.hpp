// Loads a haptic device driver (libhubot_haptic_<name>.so, a driver of kind "haptic" in the
// plugin catalog) from a search path, with its settings checked against the driver's own
// declaration.
#pragma once

#include <string>
#include <vector>

#include "hubot/haptic_renderer/driver.hpp"

namespace hubot::haptics {

/// The device, destroyed by the library that made it.
class LoadedDevice {
 public:
  /// `settings`: "key=value" (the renderer's device_params). Throws std::runtime_error naming
  /// the driver, the folders searched, the setting or what else went wrong.
  LoadedDevice(const std::string& name, const std::vector<std::string>& settings,
               const std::vector<std::string>& dirs);
  ~LoadedDevice();
  LoadedDevice(const LoadedDevice&) = delete;
  LoadedDevice& operator=(const LoadedDevice&) = delete;
  HapticDevice& operator*() const { return *device_; }
  HapticDevice* operator->() const { return device_; }
  const std::string& path() const { return path_; }

 private:
  HapticDevice* device_ = nullptr;
  void (*destroy_)(HapticDevice*) = nullptr;
  std::string path_;
};

}  // namespace hubot::haptics
