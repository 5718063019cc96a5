// The sim_touch driver loaded as the renderer loads it (through the plugin catalog): its
// settings reach the device, it says it is a simulation, bad parameters and missing drivers
// are named. The physics itself is the haptics library's (libs/haptics/test/sim_touch_test.cpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../device_loader.hpp"

namespace {

using namespace hubot::haptics;

LoadedDevice touch(const std::vector<std::string>& p = {}) {
  return LoadedDevice("sim_touch", p, {HUBOT_DRIVER_DIR});
}

void settle(HapticDevice& d, int ms = 300) {
  for (int i = 0; i < ms; ++i) d.simulation()->step(0.001);
}

TEST(SimTouchDriver, ItsSettingsReachTheDevice) {
  LoadedDevice d = touch({"hand_stiffness=200"});
  HandInput h;
  h.hands[0].position = Eigen::Vector3d(0.01, 0.02, -0.01);
  h.hands[1].button1 = true;
  h.hands[1].grasp = 0.4;
  d->simulation()->hands(h);
  settle(*d);
  DeviceReading r = d->read();
  EXPECT_TRUE(r.valid());
  EXPECT_TRUE(r.masters[0].position.isApprox(h.hands[0].position, 1e-6));
  EXPECT_TRUE(r.masters[1].button1);
  EXPECT_DOUBLE_EQ(r.masters[1].grasp, 0.4);
  d->write_forces({Eigen::Vector3d(1.0, 0, 0), Eigen::Vector3d::Zero()});
  settle(*d);
  r = d->read();
  EXPECT_NEAR(r.masters[0].position.x(), 0.01 + 1.0 / 200.0, 1e-6);  // 5 mm toward the force
}

TEST(SimTouchDriver, BadParametersAndMissingDriversAreNamed) {
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  EXPECT_THAT([] { touch({"lag=fast"}); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("haptic device 'sim_touch': device_params: sim_touch parameter 'lag' "
                            "must be a number, got 'fast'")));
  EXPECT_THAT([] { touch({"workspace=[1, 2]"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("'workspace'")));
  EXPECT_THAT([] { touch({"stiffness=3"}); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("sim_touch has no parameter 'stiffness' (parameters: hand_stiffness, "
                            "lag, max_force, workspace)")));
  EXPECT_THAT([] { touch({"lag"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("'lag' is not key=value")));
  EXPECT_THAT([] { LoadedDevice("nosuch", {}, {HUBOT_DRIVER_DIR}); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("no libhubot_haptic_nosuch.so in " HUBOT_DRIVER_DIR)));
}

TEST(SimTouchDriver, ItIsASimulationAndSaysSo) {
  LoadedDevice d = touch();
  EXPECT_NE(d->simulation(), nullptr) << "simulated hands move it";
}

}  // namespace
