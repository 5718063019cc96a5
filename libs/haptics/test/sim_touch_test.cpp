// The simulated Touch pair's physics: the stylus follows the hand and yields to the force by
// force / stiffness, the force saturates at the device's peak, the stylus stays in its
// workspace, a hand with no sensible aim keeps its last one, and bad options are refused.
#include "hubot/haptics/sim_touch.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace hubot::haptics;

void settle(SimTouch& d, int ms = 300) {
  for (int i = 0; i < ms; ++i) d.step(0.001);
}

TEST(SimTouch, TheStylusFollowsTheHandAndYieldsToTheForce) {
  SimTouch::Options o;
  o.hand_stiffness = 200;
  SimTouch d(o);
  HandInput h;
  h.hands[0].position = Eigen::Vector3d(0.01, 0.02, -0.01);
  h.hands[1].button2 = true;
  h.hands[1].grasp = 0.4;
  d.hands(h);
  settle(d);
  DeviceReading r = d.read();
  EXPECT_TRUE(r.valid());
  EXPECT_TRUE(r.masters[0].position.isApprox(h.hands[0].position, 1e-6));
  EXPECT_TRUE(r.masters[1].button2);
  EXPECT_DOUBLE_EQ(r.masters[1].grasp, 0.4);
  d.write_forces({Eigen::Vector3d(0, -1.0, 0), Eigen::Vector3d::Zero()});
  settle(d);
  r = d.read();
  EXPECT_NEAR(r.masters[0].position.y(), 0.02 - 1.0 / 200.0, 1e-6);  // 5 mm toward the force
}

TEST(SimTouch, SaturatesTheForceAndStaysInItsWorkspace) {
  SimTouch::Options o;
  o.hand_stiffness = 100;
  o.max_force_n = 3.3;
  SimTouch d(o);
  d.write_forces({Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(std::nan(""), 0, 0)});
  settle(d);
  const DeviceReading r = d.read();
  EXPECT_NEAR(r.masters[0].position.x(), 0.033, 1e-6) << "3.3 N at most: 33 mm at 100 N/m";
  EXPECT_EQ(r.masters[1].position, Eigen::Vector3d::Zero()) << "a NaN force is no force";
  HandInput h;
  h.hands[0].position = Eigen::Vector3d(0.5, -0.5, 0.5);
  d.write_forces({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  d.hands(h);
  settle(d);
  EXPECT_TRUE(d.read().masters[0].position.isApprox(Eigen::Vector3d(0.08, -0.06, 0.035), 1e-9));
}

TEST(SimTouch, AHandWithNoSensibleAimKeepsItsLastOne) {
  SimTouch d(SimTouch::Options{});
  HandInput h;
  h.hands[0].position = Eigen::Vector3d(0.01, 0, 0);
  d.hands(h);
  HandInput bad = h;
  bad.hands[0].position.x() = std::nan("");
  bad.hands[1].orientation = Eigen::Quaterniond(0, 0, 0, 0);  // no rotation at all
  d.hands(bad);
  settle(d);
  const DeviceReading r = d.read();
  EXPECT_NEAR(r.masters[0].position.x(), 0.01, 1e-6);
  EXPECT_TRUE(r.masters[1].orientation.isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_TRUE(finite(r.masters[0]) && finite(r.masters[1]));
}

TEST(SimTouch, OptionsThatAreNotPositiveAreRefused) {
  SimTouch::Options o;
  o.lag_s = 0;
  EXPECT_THROW(SimTouch{o}, std::invalid_argument);
  o = {};
  o.half_extent.y() = -1;
  EXPECT_THROW(SimTouch{o}, std::invalid_argument);
}

TEST(MasterFault, EachFaultIsToldTheSurgeonAndAnUnknownOneIsNot) {
  EXPECT_EQ(master_fault_text(2), "not calibrated (put its stylus in the inkwell)");
  EXPECT_EQ(master_fault_text(5), "a reading out of its reach");
  EXPECT_EQ(master_fault_text(0), "");
  EXPECT_EQ(master_fault_text(9), "");
}

}  // namespace
