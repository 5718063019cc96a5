// The renderer's per-cycle guide: direction and size of the force, the ramp, and that a cycle
// allocates, frees and locks nothing (the real-time guard).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hubot/core/testing/allocations.hpp"
#include "hubot/execution/guidance.hpp"

namespace {

using namespace hubot::execution;

HapticGuide guide(double rate = 1e9) {
  HapticGuide::Options o;
  o.max_rate_n_per_s = rate;
  return HapticGuide(o, {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()});
}

TEST(HapticGuide, PushesTheStylusTowardThePathInTheTouchFrame) {
  HapticGuide g = guide();
  std::array<HapticGuide::ArmInput, 2> in;
  in[0].target = Eigen::Vector3d(
      0, 0.010, 0);  // the path 10 mm along ITP +Y (= robot Y here): the user's right
  const auto& f = g.cycle(true, in, 0.001);
  // (10 − 5) / (60 · 5) · (10 mm / 0.3) along touch +X.
  EXPECT_NEAR(f[0].x(), 5.0 / 300.0 * 10.0 / 0.3, 1e-9);
  EXPECT_NEAR(f[0].y(), 0, 1e-12);
  EXPECT_NEAR(f[0].z(), 0, 1e-12);
  EXPECT_EQ(f[1], Eigen::Vector3d::Zero());
  // Not guiding: zero (ramped, here at once).
  EXPECT_EQ(g.cycle(false, in, 0.001)[0], Eigen::Vector3d::Zero());
}

TEST(HapticGuide, NoKickWhenGuidanceStartsAndNeverAboveTheMaximum) {
  HapticGuide g = guide(40.0);  // 40 N/s: 0.04 N a millisecond
  std::array<HapticGuide::ArmInput, 2> in;
  in[0].target = Eigen::Vector3d(0.018, 0, 0);  // 18 mm: saturated at 2 N (and not yet fading)
  double previous = 0;
  for (int i = 0; i < 100; ++i) {
    const double n = g.cycle(true, in, 0.001)[0].norm();
    EXPECT_LE(n - previous, 0.04 + 1e-12);
    EXPECT_LE(n, 2.0 + 1e-12);
    previous = n;
  }
  EXPECT_NEAR(previous, 2.0, 1e-9);
  in[0].tool.x() = std::nan("");
  EXPECT_NEAR(g.cycle(true, in, 0.001)[0].norm(), 1.96, 1e-9)
      << "a NaN input ramps down, never jumps";
}

// `hubot param set haptic_renderer max_force` while guiding: the new bound holds from the
// next cycle, even for a force that was ramping down from above it; a higher one is ramped to.
TEST(HapticGuide, ALoweredMaximumHoldsFromTheNextCycle) {
  HapticGuide g = guide(40.0);
  std::array<HapticGuide::ArmInput, 2> in;
  in[0].target = Eigen::Vector3d(0.018, 0, 0);  // saturated, not yet fading
  for (int i = 0; i < 100; ++i) g.cycle(true, in, 0.001);
  ASSERT_NEAR(g.forces()[0].norm(), 2.0, 1e-9);
  g.set_max_force(0.5);
  EXPECT_NEAR(g.cycle(true, in, 0.001)[0].norm(), 0.5, 1e-9);
  g.set_max_force(1.0);
  EXPECT_NEAR(g.cycle(true, in, 0.001)[0].norm(), 0.54, 1e-9) << "raised: ramped up, no kick";
}

TEST(HapticGuide, TheCycleAllocatesNothing) {
  HapticGuide g = guide(40.0);
  std::array<HapticGuide::ArmInput, 2> in;
  in[0].target = Eigen::Vector3d(0.02, 0.01, 0);
  in[1].covariance = Eigen::Vector3d(1e-4, 1e-5, 1e-6).asDiagonal();
  hubot::testing::RealtimeGuard guard;
  double sum = 0;
  for (int i = 0; i < 10000; ++i)
    sum += g.cycle(i % 3 != 0, in, 0.001)[0].norm();  // from the first
  EXPECT_EQ(guard.allocations() + guard.frees() + guard.locks(), 0) << guard.report();
  EXPECT_GT(sum, 0);
}

}  // namespace
