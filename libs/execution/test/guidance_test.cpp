// The windowed search and the forbidden-region force law.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hubot/execution/guidance.hpp"

namespace {

using namespace hubot::execution;

/// Points along x every millimetre, jaw closed.
ArmPath line(int n) {
  ArmPath p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)].position = Eigen::Vector3d(0.001 * i, 0, 0);
  return p;
}

TEST(WindowedSearch, FindsTheNearestPointInTheWindow) {
  const ArmPath path = line(100);
  PathTracker t;
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.0121, 0.002, 0), 0), 12u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.0207, 0, 0), 0), 21u);
}

TEST(WindowedSearch, NeverLooksBeyondTheWindow) {
  const ArmPath path = line(100);
  PathTracker t(SearchOptions{30, 2.0});
  // The tool is at point 80, but only points 0..30 are searched: it moves to the edge.
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.080, 0, 0), 0), 30u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.080, 0, 0), 0), 60u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.080, 0, 0), 0), 80u);
  // And stops at the end of the path.
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.5, 0, 0), 0), 99u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.5, 0, 0), 0), 99u);
}

TEST(WindowedSearch, NeverMovesBackward) {
  const ArmPath path = line(100);
  PathTracker t;
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.020, 0, 0), 0), 20u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.005, 0, 0), 0), 20u);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(std::nan(""), 0, 0), 0), 20u) << "a NaN tool moves nothing";
  t.reset(3);
  EXPECT_EQ(t.update(path, Eigen::Vector3d(0.005, 0, 0), 0), 5u);
}

TEST(WindowedSearch, WeighsTheGraspTwice) {
  // Two candidates: point 1 is 3 mm away with the right jaw, point 2 is 1 mm away with the jaw
  // 2 mrad off. Weight 2: 1 mm vs √(1 + 16) mm → point 2? No: √(1² + (2·2)²) ≈ 4.1 > 3, point 1.
  ArmPath path(3);
  path[0].position = Eigen::Vector3d(-1, 0, 0);
  path[1].position = Eigen::Vector3d(0.003, 0, 0);
  path[1].grasp = 0.5;
  path[2].position = Eigen::Vector3d(0.001, 0, 0);
  path[2].grasp = 0.502;
  PathTracker weighted(SearchOptions{30, 2.0}), unweighted(SearchOptions{30, 1.0});
  EXPECT_EQ(weighted.update(path, Eigen::Vector3d::Zero(), 0.5), 1u);
  EXPECT_EQ(unweighted.update(path, Eigen::Vector3d::Zero(), 0.5), 2u);  // √(1 + 4) ≈ 2.2 < 3
  EXPECT_NEAR(search_distance(path[2], Eigen::Vector3d::Zero(), 0.5, 2.0), std::sqrt(1e-6 + 16e-6), 1e-12);
}

TEST(ForceLaw, ZeroInsideTheRegion) {
  const ForceLaw law;  // S_rd 5 mm
  for (double d : {0.0, 0.001, 0.0049, 0.005})
    EXPECT_EQ(region_force(Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(100, 0, 0), law), Eigen::Vector3d::Zero()) << d;
}

TEST(ForceLaw, ContinuousAtTheBoundaryWithTheSlopeSetByK) {
  ForceLaw law;
  law.max_force_n = 100;
  const Eigen::Vector3d v(-30, 40, 0);  // 50 mm to the target in the touch frame
  const auto at = [&](double d) { return region_force(Eigen::Vector3d(0, d, 0), v, law).norm(); };
  EXPECT_LT(at(0.005 + 1e-9), 1e-6);
  // (‖Δ‖ − S_rd) / (k S_rd) · ‖v‖: at 1 mm outside, 1/300 · 50 N.
  EXPECT_NEAR(at(0.006), 50.0 / 300.0, 1e-12);
  EXPECT_NEAR(at(0.010), 50.0 * 5.0 / 300.0, 1e-12);
  law.k = 30;
  EXPECT_NEAR(at(0.006), 50.0 / 150.0, 1e-12);
  // Direction: along the vector to the target.
  const Eigen::Vector3d f = region_force(Eigen::Vector3d(0, 0.01, 0), v, law);
  EXPECT_NEAR(f.normalized().dot(v.normalized()), 1.0, 1e-12);
}

TEST(ForceLaw, SaturatesAtTheMaximum) {
  const ForceLaw law;  // 2 N
  EXPECT_NEAR(region_force(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(500, 0, 0), law).norm(), 2.0, 1e-12);
  ForceLaw soft = law;
  soft.max_force_n = 0.5;
  EXPECT_NEAR(region_force(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(500, 0, 0), soft).norm(), 0.5, 1e-12);
}

TEST(ForceLaw, AlwaysFiniteAndBoundedOverRandomInputs) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 9);
  const double special[] = {std::nan(""), INFINITY, -INFINITY, 1e308, -1e308, 0.0, 1e-320};
  for (int i = 0; i < 200000; ++i) {
    auto value = [&](double scale) { return pick(rng) == 0 ? special[static_cast<std::size_t>(i) % 7] : scale * u(rng); };
    ForceLaw law;
    law.radius_m = std::abs(value(0.02));
    law.k = value(100);
    law.max_force_n = std::abs(value(3));
    law.ellipsoid = i % 2;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov(r, c) = value(1e-4);
    const Eigen::Vector3d f = region_force(Eigen::Vector3d(value(0.1), value(0.1), value(0.1)),
                                           Eigen::Vector3d(value(1e3), value(1e3), value(1e3)), law, cov);
    ASSERT_TRUE(f.allFinite()) << i;
    ASSERT_LE(f.norm(), std::isfinite(law.max_force_n) ? law.max_force_n * (1 + 1e-12) : 0.0) << i;
  }
}

TEST(ForceLaw, TheEllipsoidFollowsTheCovariance) {
  ForceLaw law;
  law.ellipsoid = true;
  law.sigmas = 2;
  // σ = 10 mm along x, 1 mm along y and z: the region is 20 mm long in x, at least S_rd (5 mm) across.
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-4, 1e-6, 1e-6).asDiagonal();
  const Eigen::Vector3d v(10, 0, 0);
  EXPECT_EQ(region_force(Eigen::Vector3d(0.015, 0, 0), v, law, cov), Eigen::Vector3d::Zero());
  EXPECT_GT(region_force(Eigen::Vector3d(0, 0.007, 0), v, law, cov).norm(), 0.0);
  EXPECT_GT(region_force(Eigen::Vector3d(0.025, 0, 0), v, law, cov).norm(), 0.0);
  EXPECT_NEAR(region_excess(Eigen::Vector3d(0.03, 0, 0), law, cov), 0.5, 1e-9);
  // A zero covariance is the sphere.
  EXPECT_NEAR(region_excess(Eigen::Vector3d(0, 0, 0.0075), law, Eigen::Matrix3d::Zero()), 0.5, 1e-9);
}

TEST(ForceLaw, TheRegionsShapeIsTheBoundaryTheForceStartsAt) {
  ForceLaw law;
  law.ellipsoid = true;
  law.sigmas = 2;
  // σ of 10, 4 and 1 mm along axes turned 30° about z.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d cov = turn * Eigen::Vector3d(1e-4, 1.6e-5, 1e-6).asDiagonal() * turn.transpose();
  const RegionShape shape = region_shape(law, cov);
  EXPECT_NEAR(shape.axes.determinant(), 1.0, 1e-12);
  // Half-axes: 2σ, never below S_rd (5 mm): 20, 8 and 5 mm, each along its principal axis.
  std::vector<std::pair<double, Eigen::Vector3d>> axes;
  for (int i = 0; i < 3; ++i) axes.emplace_back(shape.half_axes[i], shape.axes.col(i));
  std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  EXPECT_NEAR(axes[0].first, 0.005, 1e-12);
  EXPECT_NEAR(axes[1].first, 0.008, 1e-12);
  EXPECT_NEAR(axes[2].first, 0.020, 1e-12);
  EXPECT_NEAR(std::abs(axes[2].second.dot(turn.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(axes[1].second.dot(turn.col(1))), 1.0, 1e-9);
  // On the shape's boundary the excess is zero, so the force starts there.
  for (const auto& [half, axis] : axes) EXPECT_NEAR(region_excess(half * axis, law, cov), 0.0, 1e-9);
  // The sphere law, or an unusable covariance: S_rd in every direction.
  law.ellipsoid = false;
  EXPECT_EQ(region_shape(law, cov).half_axes, Eigen::Vector3d::Constant(0.005));
  law.ellipsoid = true;
  EXPECT_EQ(region_shape(law, Eigen::Matrix3d::Constant(std::nan(""))).half_axes, Eigen::Vector3d::Constant(0.005));
}

TEST(ForceRamp, LimitsTheRateOfChangeAndTheMagnitude) {
  ForceRamp ramp(2.0, 100.0);  // 100 N/s: 0.1 N per millisecond
  Eigen::Vector3d f = ramp.next(Eigen::Vector3d(1.5, 0, 0), 0.001);
  EXPECT_NEAR(f.x(), 0.1, 1e-12);
  for (int i = 0; i < 30; ++i) f = ramp.next(Eigen::Vector3d(5, 0, 0), 0.001);
  EXPECT_NEAR(f.norm(), 2.0, 1e-12);
  // Guidance stops: the force goes to zero at the same rate, not at once.
  f = ramp.next(Eigen::Vector3d::Zero(), 0.001);
  EXPECT_NEAR(f.norm(), 1.9, 1e-12);
  f = ramp.next(Eigen::Vector3d(std::nan(""), 0, 0), 0.001);
  EXPECT_NEAR(f.norm(), 1.8, 1e-12);
  ramp.reset();
  EXPECT_EQ(ramp.last(), Eigen::Vector3d::Zero());
}

}  // namespace


namespace {

using namespace hubot::execution;

/// Left moves along x for 100 points; right waits at one place for the first 60, then moves.
std::array<ArmPath, 2> bimanual() {
  std::array<ArmPath, 2> p;
  for (int i = 0; i < 100; ++i) {
    PathPoint l, r;
    l.position = Eigen::Vector3d(0.001 * i, 0, 0);
    r.position = Eigen::Vector3d(0, 0.05 + (i < 60 ? 0.0 : 0.001 * (i - 60)), 0);
    p[0].push_back(l);
    p[1].push_back(r);
  }
  return p;
}

TEST(TrackBoth, AnArmWaitingOnAStillPathDoesNotDecide) {
  const auto p = bimanual();
  // The left tool at point 20, the right one waiting: the left decides (the right's window is
  // all equal points and would keep it at 0 — or race ahead).
  EXPECT_EQ(track_both(p, 0, {Eigen::Vector3d(0.020, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0, 0}, SearchOptions{}), 20u);
  // Both paths move: the one behind decides.
  EXPECT_EQ(track_both(p, 60, {Eigen::Vector3d(0.080, 0, 0), Eigen::Vector3d(0, 0.055, 0)}, {0, 0}, SearchOptions{}), 65u);
}

TEST(TrackBoth, AToolOffItsPathDoesNotDecide) {
  const auto p = bimanual();
  // The left tool 5 cm off its path: only the right one (moving from 60) can tell.
  EXPECT_EQ(track_both(p, 60, {Eigen::Vector3d(0.070, 0.05, 0.05), Eigen::Vector3d(0, 0.058, 0)}, {0, 0}, SearchOptions{}), 68u);
}

TEST(TrackBoth, AWaitEndsWhenBothToolsLeave) {
  std::array<ArmPath, 2> p;
  for (int i = 0; i < 100; ++i) {  // both wait at their places for the whole window
    PathPoint l, r;
    r.position = Eigen::Vector3d(0, 0.05, 0);
    p[0].push_back(l);
    p[1].push_back(r);
  }
  const SearchOptions o;
  EXPECT_EQ(track_both(p, 10, {Eigen::Vector3d(0.002, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0, 0}, o), 10u) << "still at the spot";
  EXPECT_EQ(track_both(p, 10, {Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(0, 0.05, 0)}, {0, 0}, o), 10u) << "one left";
  EXPECT_EQ(track_both(p, 10, {Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(0, 0.08, 0)}, {0, 0}, o), 40u) << "both left";
  EXPECT_EQ(track_both(p, 90, {Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(0, 0.08, 0)}, {0, 0}, o), 99u);
}

}  // namespace
