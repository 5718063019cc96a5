// The haptic driver ABI: how the haptic_renderer loads its two masters by name. A driver is a
// shared library `libhubot_haptic_<name>.so` on the component search path (a plugin of kind
// "haptic" in the catalog, hubot/runtime/catalog.hpp) that exports the C functions below; the
// renderer loads it by name (parameter `device`) with the settings of `device_params`, checked
// against the driver's own declaration (`hubot_driver_spec`), so a driver for real Geomagic
// Touch devices (OpenHaptics, not in Debian) plugs in without touching the renderer. The device
// itself is plain C++ (hubot/haptics/device.hpp).
#pragma once

#include <cstddef>
#include <cstring>
#include <stdexcept>

#include "hubot/haptics/device.hpp"
#include "hubot/runtime/component.hpp"

namespace hubot::haptics {
inline constexpr int kDeviceAbiVersion = 3;
}  // namespace hubot::haptics

extern "C" {
/// The driver's ABI version (kDeviceAbiVersion).
int hubot_haptic_abi_version();
/// A device from its parameters (its declaration's, checked; defaults filled in); nullptr with
/// `error` filled (NUL-terminated) on failure.
hubot::haptics::HapticDevice* hubot_haptic_create(const hubot::ParamMap* params, char* error,
                                                  std::size_t error_size);
void hubot_haptic_destroy(hubot::haptics::HapticDevice* device);
}

/// Registers `make` (a function from the checked `const hubot::ParamMap&` to a new device,
/// throwing std::exception to refuse) and `spec_of()` (its name and parameters, a
/// hubot::ComponentSpec) as the haptic device of this shared library: the entry points above.
#define HUBOT_REGISTER_HAPTIC_DEVICE(make, spec_of)                                           \
  extern "C" __attribute__((visibility("default"))) void hubot_driver_spec(                   \
      ::hubot::ComponentSpec* spec) {                                                         \
    *spec = spec_of();                                                                        \
  }                                                                                           \
  extern "C" __attribute__((visibility("default"))) int hubot_haptic_abi_version() {          \
    return ::hubot::haptics::kDeviceAbiVersion;                                               \
  }                                                                                           \
  extern "C" __attribute__((visibility("default"))) ::hubot::haptics::HapticDevice*           \
  hubot_haptic_create(const ::hubot::ParamMap* params, char* error, std::size_t error_size) { \
    try {                                                                                     \
      if (!params) throw std::invalid_argument("no parameters");                              \
      return make(*params);                                                                   \
    } catch (const std::exception& e) {                                                       \
      if (error && error_size > 0) {                                                          \
        std::strncpy(error, e.what(), error_size - 1);                                        \
        error[error_size - 1] = '\0';                                                         \
      }                                                                                       \
      return nullptr;                                                                         \
    }                                                                                         \
  }                                                                                           \
  extern "C" __attribute__((visibility("default"))) void hubot_haptic_destroy(                \
      ::hubot::haptics::HapticDevice* device) {                                               \
    delete device;                                                                            \
  }
