// The simulated Raven: receive rules counted by reason, the pedal as a clutch, clamps, the
// lag, the 5 s disengage, the state packet. (The closed loop with the bridge: bridge_test.)
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "hubot/raven/sim.hpp"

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
  EXPECT_TRUE(r.pose()[kGold].position.isApprox(o.home[kGold].position));
  EXPECT_EQ(r.run_level(), RunLevel::kPedalUp);
  for (std::uint32_t s = 2; s < 12; ++s) r.receive(move(s, 1, 1000, 10), t);  // 10 × 1 mm along ITP X
  settle(r, t, 0.1);
  EXPECT_EQ(r.run_level(), RunLevel::kPedalDown);
  // ITP X is −Y for the gold arm and +Y for the green arm.
  EXPECT_NEAR(r.pose()[kGold].position.y() - o.home[kGold].position.y(), -0.010, 1e-6);
  EXPECT_NEAR(r.pose()[kGreen].position.y() - o.home[kGreen].position.y(), 0.010, 1e-6);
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
  EXPECT_LT((r.pose()[kGold].position - o.home[kGold].position).norm(), 0.003);
  EXPECT_TRUE(r.desired()[kGold].position.isApprox(r.pose()[kGold].position, 1e-3));
  // The jaw and the workspace are clamped.
  for (std::uint32_t s = 3; s < 400; ++s) r.receive(move(s, 1, 3000, 100), t);
  settle(r, t, 0.1);
  EXPECT_NEAR(r.pose()[kGold].grasp, o.grasp_max, 1e-6);
  EXPECT_GE(r.pose()[kGold].position.minCoeff(), -0.2 - 1e-9);
  EXPECT_TRUE((r.desired()[kGold].position.array() <= o.workspace_max.array() + 1e-12).all());
  EXPECT_TRUE((r.desired()[kGold].position.array() >= o.workspace_min.array() - 1e-12).all());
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
  EXPECT_EQ(a.delx[kGold], 50000);   // 0.05 m in µm
  EXPECT_EQ(a.delz[kGreen], -100000);
  EXPECT_EQ(a.grasp[kGold], 200);    // 0.2 rad in mrad
  EXPECT_GT(a.qw[kGold], 0.0);       // a valid state
  EXPECT_EQ(a.surgeon_mode, static_cast<int>(RunLevel::kPedalUp));
  EXPECT_EQ(a.checksum, checksum(a));
  r.set_estop(true);
  EXPECT_EQ(r.state_packet().surgeon_mode, static_cast<int>(RunLevel::kEStop));
}

}  // namespace
