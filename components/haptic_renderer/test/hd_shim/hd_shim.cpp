// TEST ONLY: a stand-in for the OpenHaptics HD library (HD/hd.h here says what it is and is
// not), holding named devices whose state a test sets (hd_shim.hpp).
#include "hd_shim.hpp"

#include <HD/hd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace {

struct Device {
  std::string name;
  bool plugged = true, disabled = false, force_output = false;
  double transform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  int buttons = 0;
  unsigned calibration = HD_CALIBRATION_OK;
  double temperature = 0, nominal_max_force = 3.3;
  std::array<double, 3> force{0, 0, 0}, pending_force{0, 0, 0};
  std::vector<unsigned> raised;
  int updates = 0, frames = 0;
  bool initialised = false;
};

struct Shim {
  std::recursive_mutex mutex;
  std::vector<Device> devices;  // a handle is an index
  HHD current = HD_INVALID_HANDLE;
  std::vector<HDErrorInfo> errors;
  HDSchedulerCallback callback = nullptr;
  void* data = nullptr;
  bool running = false, thread_mode = false;
  std::atomic<bool> stop{false};
  std::thread thread;
};

Shim& shim() {
  static Shim s;
  return s;
}

Device* by_name(const std::string& name) {
  for (auto& d : shim().devices)
    if (d.name == name) return &d;
  return nullptr;
}

Device* by_handle(HHD h) { return h < shim().devices.size() ? &shim().devices[h] : nullptr; }

void error(unsigned code, HHD h) { shim().errors.push_back(HDErrorInfo{code, 0, h}); }

void run_callback() {
  HDSchedulerCallback cb;
  void* data;
  {
    std::lock_guard<std::recursive_mutex> lock(shim().mutex);
    cb = shim().callback;
    data = shim().data;
  }
  if (cb && cb(data) == HD_CALLBACK_DONE) {
    std::lock_guard<std::recursive_mutex> lock(shim().mutex);
    shim().callback = nullptr;
  }
}

}  // namespace

namespace hd_shim {

void reset() {
  use_thread(false);
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().devices.clear();
  shim().errors.clear();
  shim().callback = nullptr;
  shim().running = false;
  shim().current = HD_INVALID_HANDLE;
}
void plug(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device d;
  d.name = name;
  shim().devices.push_back(d);
}
void unplug(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->plugged = false;
}
void replug(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->plugged = true;
}
void set_pose(const std::string& name, const std::array<double, 3>& mm,
              const std::array<double, 9>& r) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  double* t = by_name(name)->transform;  // column-major 4x4, as the HD API gives it
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) t[col * 4 + row] = r[static_cast<std::size_t>(row * 3 + col)];
  t[12] = mm[0];
  t[13] = mm[1];
  t[14] = mm[2];
}
void set_buttons(const std::string& name, int buttons) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->buttons = buttons;
}
void set_calibration(const std::string& name, unsigned c) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->calibration = c;
}
void set_temperature(const std::string& name, double t) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->temperature = t;
}
void raise_error(const std::string& name, unsigned code) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->raised.push_back(code);
}
void set_nominal_max_force(const std::string& name, double n) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  by_name(name)->nominal_max_force = n;
}
void tick(int n) {
  for (int i = 0; i < n; ++i) {
    {
      std::lock_guard<std::recursive_mutex> lock(shim().mutex);
      if (!shim().running) return;
    }
    run_callback();
  }
}
void use_thread(bool on) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().thread_mode = on;
}
std::array<double, 3> last_force(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return by_name(name)->force;
}
bool force_output(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return by_name(name)->force_output;
}
int calibration_updates(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return by_name(name)->updates;
}
bool disabled(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return by_name(name)->disabled;
}
bool scheduler_running() {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return shim().running;
}
int frames(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  return by_name(name)->frames;
}

}  // namespace hd_shim

extern "C" {

HHD hdInitDevice(HDstring name) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  for (HHD h = 0; h < shim().devices.size(); ++h) {
    Device& d = shim().devices[h];
    if ((name == HD_DEFAULT_DEVICE || d.name == name) && d.plugged) {
      if (d.initialised) {
        error(HD_DEVICE_ALREADY_INITIATED, h);
        return HD_INVALID_HANDLE;
      }
      d.initialised = true;
      d.disabled = false;
      shim().current = h;
      return h;
    }
  }
  error(HD_DEVICE_NOT_FOUND_SHIM, HD_INVALID_HANDLE);
  return HD_INVALID_HANDLE;
}

void hdDisableDevice(HHD h) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  if (Device* d = by_handle(h)) {
    d->disabled = true;
    d->initialised = false;
    d->force_output = false;
  }
}

void hdMakeCurrentDevice(HHD h) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().current = h;
}

void hdBeginFrame(HHD h) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().current = h;
  if (Device* d = by_handle(h)) d->pending_force = {0, 0, 0};
}

void hdEndFrame(HHD h) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device* d = by_handle(h);
  if (!d) return;
  ++d->frames;
  if (!d->plugged) {
    d->force = {0, 0, 0};
    error(HD_COMM_ERROR, h);
    return;
  }
  for (unsigned code : d->raised) {
    error(code, h);
    // The device's own safety: a force or velocity fault cuts its force output.
    if (code == HD_EXCEEDED_MAX_FORCE || code == HD_EXCEEDED_MAX_FORCE_IMPULSE ||
        code == HD_EXCEEDED_MAX_VELOCITY || code == HD_FORCE_ERROR)
      d->force_output = false;
  }
  d->raised.clear();
  d->force = d->force_output ? d->pending_force : std::array<double, 3>{0, 0, 0};
}

HDErrorInfo hdGetError(void) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  if (shim().errors.empty()) return HDErrorInfo{HD_SUCCESS, 0, HD_INVALID_HANDLE};
  const HDErrorInfo e = shim().errors.back();
  shim().errors.pop_back();
  return e;
}

HDstring hdGetErrorString(HDerror code) {
  switch (code) {
    case HD_SUCCESS:
      return "no error";
    case HD_DEVICE_NOT_FOUND_SHIM:
      return "device not found";
    case HD_COMM_ERROR:
      return "communication error";
    case HD_DEVICE_ALREADY_INITIATED:
      return "device already initiated";
    case HD_EXCEEDED_MAX_VELOCITY:
      return "exceeded max velocity";
    case HD_EXCEEDED_MAX_FORCE:
      return "exceeded max force";
    case HD_WARM_MOTORS:
      return "warm motors";
    default:
      return "stand-in error";
  }
}

void hdEnable(HDenum capability) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  if (Device* d = by_handle(shim().current); d && capability == HD_FORCE_OUTPUT)
    d->force_output = true;
}

void hdGetIntegerv(HDenum name, HDint* v) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device* d = by_handle(shim().current);
  if (d && name == HD_CURRENT_BUTTONS) *v = d->plugged ? d->buttons : 0;
}

void hdGetDoublev(HDenum name, HDdouble* v) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device* d = by_handle(shim().current);
  if (!d) return;
  if (name == HD_CURRENT_TRANSFORM)
    for (int i = 0; i < 16; ++i) v[i] = d->plugged ? d->transform[i] : 0.0;
  else if (name == HD_NOMINAL_MAX_FORCE)
    *v = d->nominal_max_force;
  else if (name == HD_MOTOR_TEMPERATURE)
    for (int i = 0; i < 3; ++i) v[i] = d->temperature;  // the Touch's three motors
}

void hdSetDoublev(HDenum name, const HDdouble* v) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device* d = by_handle(shim().current);
  if (d && name == HD_CURRENT_FORCE) d->pending_force = {v[0], v[1], v[2]};
}

HDenum hdCheckCalibration(void) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  Device* d = by_handle(shim().current);
  return d ? d->calibration : HD_CALIBRATION_NEEDS_MANUAL_INPUT;
}

void hdUpdateCalibration(HDenum) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  if (Device* d = by_handle(shim().current); d && d->calibration == HD_CALIBRATION_NEEDS_UPDATE) {
    d->calibration = HD_CALIBRATION_OK;
    ++d->updates;
  }
}

void hdStartScheduler(void) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().running = true;
  if (shim().thread_mode && !shim().thread.joinable()) {
    shim().stop = false;
    shim().thread = std::thread([] {
      auto next = std::chrono::steady_clock::now();
      while (!shim().stop) {
        run_callback();
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
      }
    });
  }
}

void hdStopScheduler(void) {
  std::thread t;
  {
    std::lock_guard<std::recursive_mutex> lock(shim().mutex);
    shim().running = false;
    shim().stop = true;
    t = std::move(shim().thread);
  }
  if (t.joinable()) t.join();
}

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback cb, void* data, HDushort) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().callback = cb;
  shim().data = data;
  return 1;
}

void hdUnschedule(HDSchedulerHandle) {
  std::lock_guard<std::recursive_mutex> lock(shim().mutex);
  shim().callback = nullptr;
}

}  // extern "C"
