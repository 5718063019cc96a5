#include "device_loader.hpp"

#include <stdexcept>

#include "hubot/runtime/catalog.hpp"

namespace hubot::haptics {

LoadedDevice::LoadedDevice(const std::string& name, const std::vector<std::string>& settings,
                           const std::vector<std::string>& dirs) {
  const std::string who = "haptic device '" + name + "'";
  std::string why;
  const auto driver = Catalog::driver("haptic", name, dirs, why);
  if (!driver) throw std::runtime_error(who + ": " + why);
  path_ = driver->path;
  std::vector<std::string> problems;
  const ParamMap params = driver_params(driver->spec, settings, problems);
  if (!problems.empty()) throw std::runtime_error(who + ": device_params: " + problems.front());
  const PluginLibrary& lib = *driver->library;
  auto version = lib.function<int()>("hubot_haptic_abi_version");
  auto create =
      lib.function<HapticDevice*(const ParamMap*, char*, std::size_t)>("hubot_haptic_create");
  destroy_ = lib.function<void(HapticDevice*)>("hubot_haptic_destroy");
  if (!version || !create || !destroy_)
    why =
        "it does not export hubot_haptic_abi_version, hubot_haptic_create and hubot_haptic_destroy";
  else if (version() != kDeviceAbiVersion)
    why = "driver ABI version " + std::to_string(version()) + ", the renderer needs " +
          std::to_string(kDeviceAbiVersion);
  if (why.empty()) {
    char error[512] = "";
    device_ = create(&params, error, sizeof error);
    if (!device_) why = error[0] ? error : "the driver refused to start";
  }
  if (!why.empty()) throw std::runtime_error(who + " (" + path_ + "): " + why);
}

LoadedDevice::~LoadedDevice() {
  if (device_ && destroy_) destroy_(device_);
}

}  // namespace hubot::haptics
