#include "device_loader.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>

namespace hubot::haptics {

LoadedDevice::LoadedDevice(const std::string& name, const DeviceParams& params, const std::vector<std::string>& dirs) {
  const std::string file = "libhubot_haptic_" + name + ".so";
  std::string searched;
  for (const auto& d : dirs) {
    const std::filesystem::path p = std::filesystem::path(d) / file;
    searched += (searched.empty() ? "" : ", ") + d;
    if (std::filesystem::exists(p)) {
      path_ = p.string();
      break;
    }
  }
  if (path_.empty()) throw std::runtime_error("haptic device '" + name + "': no " + file + " in " + (searched.empty() ? "(no folders)" : searched));
  handle_ = dlopen(path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* err = dlerror();
    throw std::runtime_error("haptic device '" + name + "': cannot load " + path_ + ": " + (err ? err : "?"));
  }
  auto version = reinterpret_cast<int (*)()>(dlsym(handle_, "hubot_haptic_abi_version"));
  auto create = reinterpret_cast<HapticDevice* (*)(const DeviceParams*, char*, std::size_t)>(dlsym(handle_, "hubot_haptic_create"));
  destroy_ = reinterpret_cast<void (*)(HapticDevice*)>(dlsym(handle_, "hubot_haptic_destroy"));
  std::string why;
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
    throw std::runtime_error("haptic device '" + name + "' (" + path_ + "): " + why);
  }
}

LoadedDevice::~LoadedDevice() {
  if (device_ && destroy_) destroy_(device_);
  if (handle_) dlclose(handle_);
}

}  // namespace hubot::haptics
