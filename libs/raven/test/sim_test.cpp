// The simulated Raven: receive rules counted by reason, the pedal as a clutch, clamps, the
// lag, the 5 s disengage, the state packet. (The closed loop with the bridge: bridge_test.)
#include "hubot/raven/sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {

using namespace hubot::raven;

Bytes move(std::uint32_t seq, int mode, std::int32_t dx_um = 0, std::int32_t grasp_mrad = 0) {
  Packet p;
  p.sequence = seq;
  p.surgeon_mode = mode;
  p.delx = {dx_um, dx_um};
  p.grasp = {grasp_mrad, grasp_mrad};
  p.qw = {1, 1};
  return encode(sealed(p));
}

void settle(SimulatedRaven& r, double& t, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) r.step(0.001, t += 0.001);
}

TEST(SimRaven, CountsEveryRejectedDatagramByReason) {
  SimulatedRaven r;
  const Bytes ok = move(1, 1);
  r.receive(std::span(ok).first(100), 0);
  r.receive(move(0, 1), 0);
  r.receive(move(1, 1), 0);
  r.receive(move(1, 1), 0);
  r.receive(move(4, 1), 0);
  r.receive(move(3, 1), 0);
  Bytes nan = move(5, 1);
  const double bad = std::nan("");
  std::memcpy(nan.data() + offset::qx, &bad, 8);
  r.receive(nan, 0);
  const auto& c = r.counters();
  EXPECT_EQ(c.received, 7u);
  EXPECT_EQ(c.applied, 1u);
  EXPECT_EQ(c.rejected.at("wrong size"), 1u);
  EXPECT_EQ(c.rejected.at("sequence 0"), 1u);
  EXPECT_EQ(c.rejected.at("duplicate"), 1u);
  EXPECT_EQ(c.rejected.at("sequence gap"), 1u);
  EXPECT_EQ(c.rejected.at("out of order"), 1u);
  EXPECT_EQ(c.rejected.at("non-finite quaternion"), 1u);
}

TEST(SimRaven, IncrementsMoveOnlyWhilePedalDownInTheArmFrames) {
  SimOptions o;
  SimulatedRaven r(o);
  double t = 0;
  r.receive(move(1, 0, 1000), t);  // pedal up: not applied
  settle(r, t, 0.05);
  // The home is given in the task frame; each arm holds it in its own base frame.
  const Eigen::Vector3d gold_home = o.rig.to_arm(kGold, o.home[kGold].position);
  const Eigen::Vector3d green_home = o.rig.to_arm(kGreen, o.home[kGreen].position);
  EXPECT_GT((gold_home - o.home[kGold].position).norm(), 0.05)
      << "the simulated arms' frames are not the task frame";
  EXPECT_TRUE(r.pose()[kGold].position.isApprox(gold_home));
  EXPECT_TRUE(r.pose_in_task(kGold).position.isApprox(o.home[kGold].position));
  EXPECT_EQ(r.run_level(), RunLevel::kPedalUp);
  for (std::uint32_t s = 2; s < 12; ++s)
    r.receive(move(s, 1, 1000, 10), t);  // 10 × 1 mm along ITP X
  settle(r, t, 0.1);
  EXPECT_EQ(r.run_level(), RunLevel::kPedalDown);
  // ITP X is −Y for the gold arm and +Y for the green arm.
  EXPECT_NEAR(r.pose()[kGold].position.y() - gold_home.y(), -0.010, 1e-6);
  EXPECT_NEAR(r.pose()[kGreen].position.y() - green_home.y(), 0.010, 1e-6);
  // In the task frame of the simulated rig the two arms moved the same way (+x): the same
  // ITP motion, mirrored once by the Raven and back by the arms' mounting.
  EXPECT_NEAR(r.pose_in_task(kGold).position.x() - o.home[kGold].position.x(), 0.010, 1e-6);
  EXPECT_NEAR(r.pose_in_task(kGreen).position.x() - o.home[kGreen].position.x(), 0.010, 1e-6);
  EXPECT_NEAR(r.pose()[kGold].grasp, o.home[kGold].grasp + 0.1, 1e-6);
}

TEST(SimRaven, PedalUpIsAClutchAndClampsHold) {
  SimOptions o;
  SimulatedRaven r(o);
  double t = 0;
  r.receive(move(1, 1, 5000), t);
  r.step(0.001, t += 0.001);  // barely started toward +5 mm
  r.receive(move(2, 0), t);   // pedal up: the desired pose becomes where the arm is
  settle(r, t, 0.1);
  EXPECT_LT((r.pose_in_task(kGold).position - o.home[kGold].position).norm(), 0.003);
  EXPECT_TRUE(r.desired()[kGold].position.isApprox(r.pose()[kGold].position, 1e-3));
  // The jaw and the workspace are clamped.
  for (std::uint32_t s = 3; s < 400; ++s) r.receive(move(s, 1, 3000, 100), t);
  settle(r, t, 0.1);
  const hubot::ArmLimits& gold = o.rig.arms[kGold];
  EXPECT_NEAR(r.pose()[kGold].grasp, gold.jaw_max, 1e-6);
  // Clamped to the gold arm's own box, in its own frame.
  EXPECT_TRUE((r.desired()[kGold].position.array() <=
               Eigen::Vector3d::Map(gold.workspace.max.data()).array() + 1e-12)
                  .all());
  EXPECT_TRUE((r.desired()[kGold].position.array() >=
               Eigen::Vector3d::Map(gold.workspace.min.data()).array() - 1e-12)
                  .all());
  EXPECT_TRUE(o.rig.tool_inside(kGold, r.pose_in_task(kGold).position));
}

TEST(SimRaven, DisengagesAfterFiveSecondsWithoutPackets) {
  SimulatedRaven r;
  double t = 0;
  r.receive(move(1, 1), t);
  settle(r, t, 4.9);
  EXPECT_EQ(r.run_level(), RunLevel::kPedalDown);
  settle(r, t, 0.2);
  EXPECT_EQ(r.run_level(), RunLevel::kPedalUp);
}

TEST(SimRaven, TheStatePacketCarriesTheAbsolutePoseAndRunLevel) {
  SimOptions o;
  SimulatedRaven r(o);
  const Packet a = r.state_packet(), b = r.state_packet();
  EXPECT_EQ(a.sequence, 1u);
  EXPECT_EQ(b.sequence, 2u);
  // The gold home, (0.05, 0, −0.10) m in the task frame, is (0.13, 0, −0.12) m in the gold
  // arm's own frame: the packet carries that, in µm. The green home too, through its own frame.
  EXPECT_EQ(a.delx[kGold], 130000);
  EXPECT_EQ(a.dely[kGold], 0);
  EXPECT_EQ(a.delz[kGold], -120000);
  EXPECT_EQ(a.delx[kGreen], 130000);
  EXPECT_EQ(a.delz[kGreen], -120000);
  EXPECT_EQ(a.grasp[kGold], 200);  // 0.2 rad in mrad
  EXPECT_GT(a.qw[kGold], 0.0);     // a valid state
  EXPECT_EQ(a.surgeon_mode, static_cast<int>(RunLevel::kPedalUp));
  EXPECT_EQ(a.checksum, checksum(a));
  r.set_estop(true);
  EXPECT_EQ(r.state_packet().surgeon_mode, static_cast<int>(RunLevel::kEStop));
}

}  // namespace
