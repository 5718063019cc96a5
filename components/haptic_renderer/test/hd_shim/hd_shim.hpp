// TEST ONLY: what a test does to the stand-in Geomagic Touch devices of libhubot_hd_shim.so
// (HD/hd.h here says what it is and is not). Devices are plugged in by name; their scheduler
// runs the driver's servo callback when the test ticks it, or on a 1 kHz thread of its own.
#pragma once

#include <array>
#include <string>

namespace hd_shim {

void reset();                          ///< no devices, no scheduler, no errors
void plug(const std::string& name);    ///< a device of this name (calibrated, cool)
void unplug(const std::string& name);  ///< its frames now fail with HD_COMM_ERROR
void replug(const std::string& name);
/// Where its stylus is: position [mm], rotation row-major (the device frame).
void set_pose(const std::string& name, const std::array<double, 3>& mm,
              const std::array<double, 9>& rotation);
void set_buttons(const std::string& name, int buttons);
void set_calibration(const std::string& name, unsigned calibration);  ///< HD_CALIBRATION_*
void set_temperature(const std::string& name, double normalised);     ///< 0 cool .. 1 hot
void raise_error(const std::string& name, unsigned code);             ///< at its next frame
void set_nominal_max_force(const std::string& name, double newton);

/// Runs the scheduled callbacks `n` times, as the servo loop would (the scheduler must be started).
void tick(int n = 1);
/// The scheduler runs its own thread at 1 kHz from hdStartScheduler instead of tick().
void use_thread(bool on);

std::array<double, 3> last_force(const std::string& name);  ///< sent at its last frame [N]
bool force_output(const std::string& name);                 ///< HD_FORCE_OUTPUT enabled
int calibration_updates(const std::string& name);
bool disabled(const std::string& name);  ///< hdDisableDevice called
bool scheduler_running();
int frames(const std::string& name);  ///< frames begun and ended

}  // namespace hd_shim
