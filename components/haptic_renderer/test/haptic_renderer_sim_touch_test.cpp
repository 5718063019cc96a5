// The sim_touch driver loaded as the renderer loads it: the hand's aim, yielding to the force
// by force / stiffness, the workspace, force saturation, buttons, and bad parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../device_loader.hpp"

namespace {

using namespace hubot::haptics;

LoadedDevice touch(const std::vector<std::string>& p = {}) { return LoadedDevice("sim_touch", p, {HUBOT_DRIVER_DIR}); }

void settle(HapticDevice& d, int ms = 300) {
  for (int i = 0; i < ms; ++i) d.simulation()->step(0.001);
}

TEST(SimTouch, TheStylusFollowsTheHandAndYieldsToTheForce) {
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

TEST(SimTouch, SaturatesTheForceAndStaysInItsWorkspace) {
  LoadedDevice d = touch({"max_force=3.3", "hand_stiffness=100", "workspace=[0.08, 0.06, 0.035]"});
  d->write_forces({Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(std::nan(""), 0, 0)});
  settle(*d);
  const DeviceReading r = d->read();
  EXPECT_NEAR(r.masters[0].position.x(), 0.033, 1e-6) << "3.3 N at most: 33 mm at 100 N/m";
  EXPECT_EQ(r.masters[1].position, Eigen::Vector3d::Zero()) << "a NaN force is no force";
  HandInput h;
  h.hands[0].position = Eigen::Vector3d(0.5, -0.5, 0.5);
  d->write_forces({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  d->simulation()->hands(h);
  settle(*d);
  EXPECT_TRUE(d->read().masters[0].position.isApprox(Eigen::Vector3d(0.08, -0.06, 0.035), 1e-9));
}

TEST(SimTouch, BadParametersAndMissingDriversAreNamed) {
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  EXPECT_THAT([] { touch({"lag=fast"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("haptic device 'sim_touch': device_params: sim_touch parameter 'lag' must be a number, got 'fast'")));
  EXPECT_THAT([] { touch({"workspace=[1, 2]"}); }, ThrowsMessage<std::runtime_error>(HasSubstr("'workspace'")));
  EXPECT_THAT([] { touch({"stiffness=3"}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("sim_touch has no parameter 'stiffness' (parameters: hand_stiffness, lag, max_force, workspace)")));
  EXPECT_THAT([] { touch({"lag"}); }, ThrowsMessage<std::runtime_error>(HasSubstr("'lag' is not key=value")));
  EXPECT_THAT([] { LoadedDevice("nosuch", {}, {HUBOT_DRIVER_DIR}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("no libhubot_haptic_nosuch.so in " HUBOT_DRIVER_DIR)));
}

TEST(SimTouch, ItIsASimulationAndSaysSo) {
  LoadedDevice d = touch();
  EXPECT_NE(d->simulation(), nullptr) << "simulated hands move it";
}

}  // namespace
