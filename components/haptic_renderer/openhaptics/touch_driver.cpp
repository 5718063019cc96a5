// openhaptics: two Geomagic Touch masters through the OpenHaptics HD API, as a haptic device
// driver (libhubot_haptic_openhaptics.so). Each master is opened by its name in Touch Setup
// (hdInitDevice). The HD scheduler's servo loop (1 kHz, its own thread) reads both styluses
// and buttons, checks each master (answering, calibrated, cool, no safety cut-out) and sends
// the latest force, clamped here to what the device can do and zero for a master that is not
// valid; it exchanges with the renderer through two wait-free triple buffers, so neither side
// waits for the other or allocates. A servo loop that stops (the scheduler died) makes both
// masters invalid after `stale`.
//
// The same source is built against the vendor's <HD/hd.h> and libHD (HUBOT_WITH_OPENHAPTICS)
// and, for its tests, against a stand-in (test/hd_shim): not a test against the vendor's library.
#include <HD/hd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "hubot/core/triple_buffer.hpp"
#include "hubot/haptic_renderer/driver.hpp"

namespace {

using namespace hubot::haptics;

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// One servo tick's reading of one master, as plain values (the exchange copies them).
struct RawMaster {
  double position[3] = {0, 0, 0};                    // [m], touch frame
  double rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, touch frame
  int buttons = 0;
  bool valid = false;
  MasterFault fault = MasterFault::kNotAnswering;
};
struct RawReading {
  RawMaster masters[2];
  double time_s = -1;  // steady clock, when the servo loop took it
};
struct ForceCommand {
  double force[2][3] = {{0, 0, 0}, {0, 0, 0}};
};

/// What the servo loop knows of one master across ticks: its faults, and when each clears.
struct MasterHealth {
  bool comm_error = false;   // this tick
  double comm_until = -1;    // not answering until then (no error for `recover` s)
  double cutout_until = -1;  // force cut by the device until then
  bool hot = false;          // hysteresis: hot above `overheat`, cool again 0.1 below
  double warm_until = -1;    // the device warned of warm motors: hot until then
  bool calibrated = false;
  bool finite = true;
};

class TouchPair final : public HapticDevice {
 public:
  explicit TouchPair(const hubot::ParamMap& p)
      : max_force_(std::get<double>(p.at("max_force"))),
        overheat_(std::get<double>(p.at("overheat"))),
        recover_(std::get<double>(p.at("recover_after"))),
        stale_(std::get<double>(p.at("stale"))) {
    names_ = {std::get<std::string>(p.at("left")), std::get<std::string>(p.at("right"))};
    if (names_[0] == names_[1])
      throw std::invalid_argument("openhaptics: left and right name the same device '" + names_[0] +
                                  "'");
    const char* keys[2] = {"left_rotation", "right_rotation"};
    for (std::size_t a = 0; a < 2; ++a) {
      const auto& r = std::get<std::vector<double>>(p.at(keys[a]));
      Eigen::Matrix3d m;
      for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = r.at(static_cast<std::size_t>(i));
      if (!(m * m.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
          std::abs(m.determinant() - 1.0) > 1e-6)
        throw std::invalid_argument(std::string("openhaptics: ") + keys[a] + " is not a rotation");
      mount_[a] = m;
    }
    for (std::size_t a = 0; a < 2; ++a) {
      handle_[a] = hdInitDevice(names_[a].c_str());
      const HDErrorInfo e = hdGetError();
      if (HD_DEVICE_ERROR(e) || handle_[a] == HD_INVALID_HANDLE) {
        close_devices();
        throw std::runtime_error("openhaptics: cannot open the " +
                                 std::string(a == 0 ? "left" : "right") + " Touch '" + names_[a] +
                                 "': " + hdGetErrorString(e.errorCode) +
                                 " (is it plugged in, and named so in Touch Setup?)");
      }
      hdMakeCurrentDevice(handle_[a]);
      hdEnable(HD_FORCE_OUTPUT);
      HDdouble nominal = 0;
      hdGetDoublev(HD_NOMINAL_MAX_FORCE, &nominal);
      clamp_[a] = nominal > 0 ? std::min(max_force_, nominal) : max_force_;
      drain_errors();
    }
    servo_ = hdScheduleAsynchronous(&TouchPair::servo_callback, this, HD_MAX_SCHEDULER_PRIORITY);
    hdStartScheduler();
    const HDErrorInfo e = hdGetError();
    if (HD_DEVICE_ERROR(e)) {
      hdUnschedule(servo_);
      close_devices();
      throw std::runtime_error(std::string("openhaptics: the servo loop does not start: ") +
                               hdGetErrorString(e.errorCode));
    }
  }

  ~TouchPair() override {
    hdStopScheduler();
    hdUnschedule(servo_);
    close_devices();
  }

  DeviceReading read() noexcept override {
    const RawReading& raw = readings_.read();
    // No servo tick for `stale`: the loop has stopped, and with it every master.
    const bool alive = raw.time_s >= 0 && steady_s() - raw.time_s <= stale_;
    DeviceReading r;
    for (std::size_t a = 0; a < 2; ++a) {
      const RawMaster& m = raw.masters[a];
      MasterReading& out = r.masters[a];
      out.position = Eigen::Vector3d(m.position[0], m.position[1], m.position[2]);
      Eigen::Matrix3d rot;
      for (int i = 0; i < 9; ++i) rot(i / 3, i % 3) = m.rotation[i];
      out.orientation = Eigen::Quaterniond(rot).normalized();
      out.button1 = (m.buttons & HD_DEVICE_BUTTON_1) != 0;
      out.button2 = (m.buttons & HD_DEVICE_BUTTON_2) != 0;
      out.grasp = 0;  // the Touch has no handle: the renderer emulates one (its parameter `jaw`)
      out.valid = alive && m.valid;
      out.fault = !alive ? MasterFault::kNotAnswering : m.fault;
    }
    return r;
  }

  void write_forces(const std::array<Eigen::Vector3d, 2>& f) noexcept override {
    ForceCommand c;
    for (std::size_t a = 0; a < 2; ++a) {
      Eigen::Vector3d v = f[a].allFinite() ? f[a] : Eigen::Vector3d::Zero();
      if (v.norm() > clamp_[a]) v *= clamp_[a] / v.norm();
      const Eigen::Vector3d device =
          mount_[a].transpose() * v;  // the touch frame into the device's
      for (int i = 0; i < 3; ++i) c.force[a][i] = device[i];
    }
    forces_.write(c);
  }

 private:
  static HDCallbackCode HDCALLBACK servo_callback(void* self) {
    static_cast<TouchPair*>(self)->servo();
    return HD_CALLBACK_CONTINUE;
  }

  /// One servo tick, on the HD scheduler's thread.
  void servo() noexcept {
    const double now = steady_s();
    const ForceCommand& cmd = forces_.read();
    RawReading out;
    out.time_s = now;
    for (std::size_t a = 0; a < 2; ++a) {
      MasterHealth& h = health_[a];
      RawMaster& m = out.masters[a];
      hdMakeCurrentDevice(handle_[a]);
      hdBeginFrame(handle_[a]);
      HDdouble t[16] = {0};
      hdGetDoublev(HD_CURRENT_TRANSFORM, t);
      hdGetIntegerv(HD_CURRENT_BUTTONS, &m.buttons);
      HDdouble temperature[6] = {0, 0, 0, 0, 0, 0};
      hdGetDoublev(HD_MOTOR_TEMPERATURE, temperature);
      const HDenum calibration = hdCheckCalibration();
      if (calibration == HD_CALIBRATION_NEEDS_UPDATE) hdUpdateCalibration(HD_CALIBRATION_INKWELL);
      h.calibrated = calibration == HD_CALIBRATION_OK;
      const double hottest = *std::max_element(temperature, temperature + 6);
      h.hot = h.hot ? hottest > overheat_ - 0.1 : hottest >= overheat_;
      // The device cut its force: it comes back, from zero, once the cut-out is over.
      if (h.cutout_until >= 0 && now >= h.cutout_until) {
        h.cutout_until = -1;
        hdEnable(HD_FORCE_OUTPUT);
      }
      // The stylus: the transform is column-major, its translation in mm; into the touch frame.
      Eigen::Matrix3d r;
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) r(row, col) = t[col * 4 + row];
      const Eigen::Vector3d p = mount_[a] * Eigen::Vector3d(t[12], t[13], t[14]) * 1e-3;
      const Eigen::Matrix3d rt = mount_[a] * r;
      for (int i = 0; i < 3; ++i) m.position[i] = p[i];
      for (int i = 0; i < 9; ++i) m.rotation[i] = rt(i / 3, i % 3);
      h.finite = p.allFinite() && rt.allFinite();
      // The force: the renderer's, clamped again; none to a master that is not valid (as far as
      // this tick knows: the frame's own errors come at its end).
      HDdouble f[3] = {0, 0, 0};
      if (fault(h, now) == MasterFault::kNone)
        for (int i = 0; i < 3; ++i) f[i] = cmd.force[a][i];
      hdSetDoublev(HD_CURRENT_FORCE, f);
      hdEndFrame(handle_[a]);
    }
    drain_errors(now);
    for (std::size_t a = 0; a < 2; ++a) {
      out.masters[a].fault = fault(health_[a], now);
      out.masters[a].valid = out.masters[a].fault == MasterFault::kNone;
    }
    readings_.write(out);
  }

  static MasterFault fault(const MasterHealth& h, double now) noexcept {
    if ((h.comm_until >= 0 && now < h.comm_until) || !h.finite) return MasterFault::kNotAnswering;
    if (!h.calibrated) return MasterFault::kNotCalibrated;
    if (h.hot || now < h.warm_until) return MasterFault::kOverheated;
    if (h.cutout_until >= 0) return MasterFault::kSafetyCutout;
    return MasterFault::kNone;
  }

  /// Reads every error the HD API holds and marks the master it names.
  void drain_errors(double now = steady_s()) noexcept {
    for (int guard = 0; guard < 64; ++guard) {
      const HDErrorInfo e = hdGetError();
      if (!HD_DEVICE_ERROR(e)) return;
      for (std::size_t a = 0; a < 2; ++a) {
        if (e.hHD != handle_[a] && e.hHD != HD_INVALID_HANDLE) continue;
        switch (e.errorCode) {
          case HD_COMM_ERROR:
          case HD_COMM_CONFIG_ERROR:
          case HD_DEVICE_FAULT:
          case HD_TIMER_ERROR:
            health_[a].comm_until = now + recover_;
            break;
          case HD_EXCEEDED_MAX_FORCE:
          case HD_EXCEEDED_MAX_FORCE_IMPULSE:
          case HD_EXCEEDED_MAX_VELOCITY:
          case HD_FORCE_ERROR:
            health_[a].cutout_until = now + recover_;
            break;
          case HD_WARM_MOTORS:
            health_[a].warm_until = now + recover_;
            break;
          default:
            break;
        }
      }
    }
  }

  void close_devices() noexcept {
    for (auto& h : handle_)
      if (h != HD_INVALID_HANDLE) {
        hdDisableDevice(h);
        h = HD_INVALID_HANDLE;
      }
  }

  double max_force_, overheat_, recover_, stale_;
  std::array<std::string, 2> names_;
  std::array<Eigen::Matrix3d, 2> mount_{Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
  std::array<double, 2> clamp_{0, 0};
  std::array<HHD, 2> handle_{HD_INVALID_HANDLE, HD_INVALID_HANDLE};
  HDSchedulerHandle servo_ = 0;
  std::array<MasterHealth, 2> health_{};      // the servo thread's
  hubot::TripleBuffer<RawReading> readings_;  // servo -> renderer
  hubot::TripleBuffer<ForceCommand> forces_;  // renderer -> servo
};

hubot::ComponentSpec driver_spec() {
  return hubot::ComponentSpec("openhaptics",
                              "two Geomagic Touch masters through the OpenHaptics HD API")
      .param_string("left", "Left Device", "the left Touch's name in Touch Setup")
      .param_string("right", "Right Device", "the right Touch's name in Touch Setup")
      .param_double("max_force", 3.3, "N", {0, 3.3},
                    "the driver's clamp on each force (and never above the device's nominal peak)")
      .param_double(
          "overheat", 0.9, "", {0.1, 1.0},
          "a motor temperature (0 cool, 1 the device's limit) this high: no force until 0.1 below")
      .param_double("recover_after", 0.5, "s", {0.01, 10.0},
                    "a master that failed (link, safety cut-out) is valid again after this long "
                    "without a fault")
      .param_double("stale", 0.01, "s", {0.002, 1.0},
                    "no servo tick for this long: both masters not answering")
      .param_doubles("left_rotation", {1, 0, 0, 0, 1, 0, 0, 0, 1}, "", {-1, 1},
                     "how the left Touch is mounted: its frame into the touch frame (row-major; "
                     "identity: upright, facing the surgeon)",
                     9)
      .param_doubles("right_rotation", {1, 0, 0, 0, 1, 0, 0, 0, 1}, "", {-1, 1},
                     "the same for the right Touch", 9);
}

HapticDevice* make(const hubot::ParamMap& p) { return new TouchPair(p); }

}  // namespace

HUBOT_REGISTER_HAPTIC_DEVICE(make, driver_spec)
