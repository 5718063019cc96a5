#include "device_loader.hpp"

#include <dlfcn.h>

#include <stdexcept>

#include "hubot/runtime/driver.hpp"

namespace hubot::haptics {

LoadedDevice::LoadedDevice(const std::string& name, const std::vector<std::string>& settings,
                           const std::vector<std::string>& dirs) {
  const std::string who = "haptic device '" + name + "'";
  std::string why;
  path_ = find_driver("haptic", name, dirs, why);
  if (path_.empty()) throw std::runtime_error(who + ": " + why);
  const auto driver = describe_driver("haptic", path_, why);
  if (!driver) throw std::runtime_error(who + " (" + path_ + "): " + why);
  std::vector<std::string> problems;
  const ParamMap params = driver_params(driver->spec, settings, problems);
  if (!problems.empty()) throw std::runtime_error(who + ": device_params: " + problems.front());
  handle_ = dlopen(path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* err = dlerror();
    throw std::runtime_error(who + ": cannot load " + path_ + ": " + (err ? err : "?"));
  }
  auto version = reinterpret_cast<int (*)()>(dlsym(handle_, "hubot_haptic_abi_version"));
  auto create = reinterpret_cast<HapticDevice* (*)(const ParamMap*, char*, std::size_t)>(dlsym(handle_, "hubot_haptic_create"));
  destroy_ = reinterpret_cast<void (*)(HapticDevice*)>(dlsym(handle_, "hubot_haptic_destroy"));
  if (!version || !create || !destroy_)
    why = "it does not export hubot_haptic_abi_version, hubot_haptic_create and hubot_haptic_destroy";
  else if (version() != kDeviceAbiVersion)
    why = "driver ABI version " + std::to_string(version()) + ", the renderer needs " + std::to_string(kDeviceAbiVersion);
  if (why.empty()) {
    char error[512] = "";
    device_ = create(&params, error, sizeof error);
    if (!device_) why = error[0] ? error : "the driver refused to start";
  }
  if (!why.empty()) {
    dlclose(handle_);
    throw std::runtime_error(who + " (" + path_ + "): " + why);
  }
}

LoadedDevice::~LoadedDevice() {
  if (device_ && destroy_) destroy_(device_);
  if (handle_) dlclose(handle_);
}

}  // namespace hubot::haptics
