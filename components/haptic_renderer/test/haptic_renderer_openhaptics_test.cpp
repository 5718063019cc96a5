// The Geomagic Touch driver (openhaptics/touch_driver.cpp) loaded as the renderer loads it, built
// against the test stand-in for the HD library (test/hd_shim). What it shows is the driver's own
// logic: each master opened by name, its validity on its own (unplugged, not calibrated,
// overheated, a safety cut-out, a servo loop that stopped), the force clamp, the mounting
// rotation, and the lock-free exchange with a real servo thread. It is not a test against the
// vendor's library.
#include <HD/hd.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "../device_loader.hpp"
#include "hd_shim.hpp"

namespace {

using namespace hubot::haptics;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::array<double, 9> kIdentity{1, 0, 0, 0, 1, 0, 0, 0, 1};

struct OpenHaptics : ::testing::Test {
  void SetUp() override {
    hd_shim::reset();
    hd_shim::plug("Left Device");
    hd_shim::plug("Right Device");
  }
  void TearDown() override { hd_shim::reset(); }
  static std::unique_ptr<LoadedDevice> touch(const std::vector<std::string>& p = {
                                                 "recover_after=0.05", "stale=1"}) {
    return std::make_unique<LoadedDevice>("openhaptics", p,
                                          std::vector<std::string>{HUBOT_TEST_DRIVER_DIR});
  }
  static double norm(const std::array<double, 3>& f) {
    return std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  }
};

TEST_F(OpenHaptics, OpensEachMasterByNameAndReadsItInTheTouchFrame) {
  auto d =
      touch({"left_rotation=[0, -1, 0, 1, 0, 0, 0, 0, 1]"});  // the left Touch turned a quarter
  hd_shim::set_pose("Left Device", {10, 20, -30}, kIdentity);
  hd_shim::set_pose("Right Device", {-5, 0, 40}, kIdentity);
  hd_shim::set_buttons("Right Device", HD_DEVICE_BUTTON_2);
  hd_shim::tick();
  const DeviceReading r = (*d)->read();
  ASSERT_TRUE(r.valid());
  EXPECT_TRUE(r.masters[0].position.isApprox(Eigen::Vector3d(-0.020, 0.010, -0.030), 1e-12))
      << "mm into m, turned by the mount";
  EXPECT_TRUE(r.masters[1].position.isApprox(Eigen::Vector3d(-0.005, 0, 0.040), 1e-12));
  EXPECT_FALSE(r.masters[1].button1);
  EXPECT_TRUE(r.masters[1].button2);
  EXPECT_EQ(r.masters[0].fault, MasterFault::kNone);
  EXPECT_EQ((*d)->simulation(), nullptr) << "a real device has no simulated hands";
}

TEST_F(OpenHaptics, AMissingMasterOrABadSettingStopsItByName) {
  hd_shim::reset();
  hd_shim::plug("Left Device");
  EXPECT_THAT([] { touch(); }, ThrowsMessage<std::runtime_error>(HasSubstr(
                                   "cannot open the right Touch 'Right Device': device not found "
                                   "(is it plugged in, and named so in Touch Setup?)")));
  EXPECT_FALSE(hd_shim::scheduler_running());
  EXPECT_TRUE(hd_shim::disabled("Left Device")) << "the one it had opened is closed again";
  EXPECT_THAT([] { touch({"right=Left Device"}); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("left and right name the same device 'Left Device'")));
  EXPECT_THAT([] { touch({"max_force=5"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr(
                  "openhaptics parameter 'max_force' is 5, outside the allowed range [0, 3.3] N")));
  EXPECT_THAT([] { touch({"left_rotation=[1, 0, 0, 0, 1, 0, 0, 0, -1]"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("left_rotation is not a rotation")));
}

TEST_F(OpenHaptics, AnUnpluggedMasterIsInvalidAloneAndGetsNoForce) {
  auto d = touch();
  hd_shim::unplug("Right Device");
  (*d)->write_forces({Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)});
  hd_shim::tick();
  DeviceReading r = (*d)->read();
  EXPECT_TRUE(r.masters[0].valid);
  EXPECT_FALSE(r.masters[1].valid);
  EXPECT_EQ(r.masters[1].fault, MasterFault::kNotAnswering);
  EXPECT_FALSE(r.valid());
  EXPECT_DOUBLE_EQ(hd_shim::last_force("Left Device")[0], 1.0);
  EXPECT_EQ(norm(hd_shim::last_force("Right Device")), 0.0);
  // Plugged in again: valid once it has answered for recover_after (0.05 s) without a fault.
  hd_shim::replug("Right Device");
  hd_shim::tick();
  EXPECT_FALSE((*d)->read().masters[1].valid) << "not at once";
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  hd_shim::tick();
  r = (*d)->read();
  EXPECT_TRUE(r.masters[1].valid);
  EXPECT_DOUBLE_EQ(hd_shim::last_force("Right Device")[1], 1.0);
}

TEST_F(OpenHaptics, AMasterThatNeedsCalibrationIsInvalidUntilItsStylusIsInTheInkwell) {
  auto d = touch();
  hd_shim::set_calibration("Left Device", HD_CALIBRATION_NEEDS_MANUAL_INPUT);
  (*d)->write_forces({Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0)});
  hd_shim::tick();
  DeviceReading r = (*d)->read();
  EXPECT_FALSE(r.masters[0].valid);
  EXPECT_EQ(r.masters[0].fault, MasterFault::kNotCalibrated);
  EXPECT_TRUE(r.masters[1].valid);
  EXPECT_EQ(norm(hd_shim::last_force("Left Device")), 0.0);
  // In the inkwell the device asks for an update; the driver makes it, and the master is valid.
  hd_shim::set_calibration("Left Device", HD_CALIBRATION_NEEDS_UPDATE);
  hd_shim::tick(2);
  EXPECT_EQ(hd_shim::calibration_updates("Left Device"), 1);
  EXPECT_TRUE((*d)->read().masters[0].valid);
}

TEST_F(OpenHaptics, AnOverheatedMasterRendersNothingUntilItHasCooled) {
  auto d = touch({"overheat=0.9"});
  (*d)->write_forces({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero()});
  hd_shim::set_temperature("Left Device", 0.95);
  hd_shim::tick();
  EXPECT_EQ((*d)->read().masters[0].fault, MasterFault::kOverheated);
  EXPECT_EQ(norm(hd_shim::last_force("Left Device")), 0.0);
  hd_shim::set_temperature("Left Device", 0.85);
  hd_shim::tick();
  EXPECT_FALSE((*d)->read().masters[0].valid) << "cool again only 0.1 below the limit";
  hd_shim::set_temperature("Left Device", 0.7);
  hd_shim::tick();
  EXPECT_TRUE((*d)->read().masters[0].valid);
  EXPECT_DOUBLE_EQ(hd_shim::last_force("Left Device")[2], 1.0);
  // The device's own warning counts too (some units read no temperature).
  hd_shim::raise_error("Left Device", HD_WARM_MOTORS);
  hd_shim::tick(2);
  EXPECT_EQ((*d)->read().masters[0].fault, MasterFault::kOverheated);
}

TEST_F(OpenHaptics, ASafetyCutOutHoldsThatMasterThenGivesItsForceBackFromZero) {
  auto d = touch();
  (*d)->write_forces({Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0.5, 0, 0)});
  hd_shim::raise_error("Right Device", HD_EXCEEDED_MAX_VELOCITY);
  hd_shim::tick(2);
  DeviceReading r = (*d)->read();
  EXPECT_EQ(r.masters[1].fault, MasterFault::kSafetyCutout);
  EXPECT_TRUE(r.masters[0].valid);
  EXPECT_FALSE(hd_shim::force_output("Right Device")) << "the device cut it";
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  hd_shim::tick(2);
  EXPECT_TRUE(hd_shim::force_output("Right Device")) << "the driver gives it back";
  EXPECT_TRUE((*d)->read().masters[1].valid);
}

TEST_F(OpenHaptics, ClampsEachForceToItsLimitAndTheDevicesPeak) {
  hd_shim::set_nominal_max_force("Right Device", 1.5);
  auto d = touch({"max_force=2.0"});
  (*d)->write_forces({Eigen::Vector3d(30, 40, 0), Eigen::Vector3d(0, 0, -9)});
  hd_shim::tick();
  EXPECT_NEAR(norm(hd_shim::last_force("Left Device")), 2.0, 1e-12);
  EXPECT_NEAR(hd_shim::last_force("Left Device")[0] / hd_shim::last_force("Left Device")[1], 0.75,
              1e-12)
      << "its direction kept";
  EXPECT_NEAR(hd_shim::last_force("Right Device")[2], -1.5, 1e-12)
      << "never above what the device can do";
  (*d)->write_forces({Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d(INFINITY, 0, 0)});
  hd_shim::tick();
  EXPECT_EQ(norm(hd_shim::last_force("Left Device")), 0.0);
  EXPECT_EQ(norm(hd_shim::last_force("Right Device")), 0.0);
}

TEST_F(OpenHaptics, AServoLoopThatStopsMakesBothMastersInvalid) {
  auto d = touch({"stale=0.01"});
  hd_shim::tick();
  EXPECT_TRUE((*d)->read().valid());
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // no tick: the loop is gone
  const DeviceReading r = (*d)->read();
  EXPECT_FALSE(r.masters[0].valid);
  EXPECT_FALSE(r.masters[1].valid);
  EXPECT_EQ(r.masters[0].fault, MasterFault::kNotAnswering);
}

TEST_F(OpenHaptics, ExchangesWithARealServoThreadWithoutTearingAndClosesCleanly) {
  hd_shim::use_thread(true);
  auto d = touch({"stale=0.1"});
  // The renderer's side at its own pace, the servo thread at 1 kHz: every force the device gets
  // is one the renderer sent whole (its three components equal), and every reading is whole.
  for (int i = 1; i <= 300; ++i) {
    const double k = 0.001 * i;
    (*d)->write_forces({Eigen::Vector3d(k, k, k), Eigen::Vector3d(-k, -k, -k)});
    hd_shim::set_pose("Left Device", {double(i), double(i), double(i)}, kIdentity);
    const DeviceReading r = (*d)->read();
    const auto& p = r.masters[0].position;
    ASSERT_TRUE(p.x() == p.y() && p.y() == p.z()) << i;
    const auto f = hd_shim::last_force("Left Device");
    ASSERT_TRUE(f[0] == f[1] && f[1] == f[2]) << i;
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_NEAR(hd_shim::last_force("Left Device")[0], 0.3, 1e-12) << "the last force arrived";
  EXPECT_GT(hd_shim::frames("Left Device"), 50);
  d.reset();
  EXPECT_FALSE(hd_shim::scheduler_running());
  EXPECT_TRUE(hd_shim::disabled("Left Device"));
  EXPECT_TRUE(hd_shim::disabled("Right Device"));
}

}  // namespace
