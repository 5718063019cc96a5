// The forbidden-region force law and its ramp (the search: progress_test.cpp).
#include "hubot/execution/guidance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using namespace hubot::execution;

TEST(ForceLaw, ZeroInsideTheRegion) {
  const ForceLaw law;  // S_rd 5 mm
  for (double d : {0.0, 0.001, 0.0049, 0.005})
    EXPECT_EQ(region_force(Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(100, 0, 0), law),
              Eigen::Vector3d::Zero())
        << d;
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
  EXPECT_NEAR(region_force(Eigen::Vector3d(0.015, 0, 0), Eigen::Vector3d(500, 0, 0), law).norm(),
              2.0, 1e-12);
  ForceLaw soft = law;
  soft.max_force_n = 0.5;
  EXPECT_NEAR(region_force(Eigen::Vector3d(0.015, 0, 0), Eigen::Vector3d(500, 0, 0), soft).norm(),
              0.5, 1e-12);
}

TEST(ForceLaw, AlwaysFiniteAndBoundedOverRandomInputs) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 9);
  const double special[] = {std::nan(""), INFINITY, -INFINITY, 1e308, -1e308, 0.0, 1e-320};
  for (int i = 0; i < 200000; ++i) {
    auto value = [&](double scale) {
      return pick(rng) == 0 ? special[static_cast<std::size_t>(i) % 7] : scale * u(rng);
    };
    ForceLaw law;
    law.radius_m = std::abs(value(0.02));
    law.k = value(100);
    law.max_force_n = std::abs(value(3));
    law.ellipsoid = i % 2;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov(r, c) = value(1e-4);
    const Eigen::Vector3d f =
        region_force(Eigen::Vector3d(value(0.1), value(0.1), value(0.1)),
                     Eigen::Vector3d(value(1e3), value(1e3), value(1e3)), law, cov);
    ASSERT_TRUE(f.allFinite()) << i;
    ASSERT_LE(f.norm(), std::isfinite(law.max_force_n) ? law.max_force_n * (1 + 1e-12) : 0.0) << i;
  }
}

TEST(ForceLaw, FarFromItsPointThePullFadesToZero) {
  ForceLaw law;  // saturates at 2 N from about 16 mm; fades from 20 mm to 0 at 40 mm
  const auto at = [&](double d) {
    return region_force(Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(d * 1e3 / 0.3, 0, 0), law).norm();
  };
  EXPECT_NEAR(at(0.018), 2.0, 1e-12);
  EXPECT_NEAR(at(0.020), 2.0, 1e-12) << "the paper's law up to fade_from";
  EXPECT_NEAR(at(0.030), 1.0, 1e-12) << "halfway";
  EXPECT_NEAR(at(0.0399), 0.01, 1e-9);
  EXPECT_EQ(at(0.040), 0.0);
  EXPECT_EQ(at(0.2), 0.0);
  // Continuous on the way: no step larger than the law's own steepest slope (0.3 N/mm near
  // 16 mm here; the fade's is 0.1 N/mm).
  double worst = 0;
  for (double d = 0.0; d < 0.05; d += 1e-5) worst = std::max(worst, std::abs(at(d + 1e-5) - at(d)));
  EXPECT_LT(worst, 3.5e-3);
}

TEST(ForceLaw, TheEllipsoidFollowsTheCovariance) {
  ForceLaw law;
  law.ellipsoid = true;
  law.sigmas = 2;
  // σ = 10 mm along x, 1 mm along y and z: the region is 20 mm long in x, at least S_rd (5 mm)
  // across.
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-4, 1e-6, 1e-6).asDiagonal();
  const Eigen::Vector3d v(10, 0, 0);
  EXPECT_EQ(region_force(Eigen::Vector3d(0.015, 0, 0), v, law, cov), Eigen::Vector3d::Zero());
  EXPECT_GT(region_force(Eigen::Vector3d(0, 0.007, 0), v, law, cov).norm(), 0.0);
  EXPECT_GT(region_force(Eigen::Vector3d(0.025, 0, 0), v, law, cov).norm(), 0.0);
  EXPECT_NEAR(region_excess(Eigen::Vector3d(0.03, 0, 0), law, cov), 0.5, 1e-9);
  // A zero covariance is the sphere.
  EXPECT_NEAR(region_excess(Eigen::Vector3d(0, 0, 0.0075), law, Eigen::Matrix3d::Zero()), 0.5,
              1e-9);
}

TEST(ForceLaw, TheRegionsShapeIsTheBoundaryTheForceStartsAt) {
  ForceLaw law;
  law.ellipsoid = true;
  law.sigmas = 2;
  // σ of 10, 4 and 1 mm along axes turned 30° about z.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d cov =
      turn * Eigen::Vector3d(1e-4, 1.6e-5, 1e-6).asDiagonal() * turn.transpose();
  const RegionShape shape = region_shape(law, cov);
  EXPECT_NEAR(shape.axes.determinant(), 1.0, 1e-12);
  // Half-axes: 2σ, never below S_rd (5 mm): 20, 8 and 5 mm, each along its principal axis.
  std::vector<std::pair<double, Eigen::Vector3d>> axes;
  for (int i = 0; i < 3; ++i) axes.emplace_back(shape.half_axes[i], shape.axes.col(i));
  std::sort(axes.begin(), axes.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  EXPECT_NEAR(axes[0].first, 0.005, 1e-12);
  EXPECT_NEAR(axes[1].first, 0.008, 1e-12);
  EXPECT_NEAR(axes[2].first, 0.020, 1e-12);
  EXPECT_NEAR(std::abs(axes[2].second.dot(turn.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(axes[1].second.dot(turn.col(1))), 1.0, 1e-9);
  // On the shape's boundary the excess is zero, so the force starts there.
  for (const auto& [half, axis] : axes)
    EXPECT_NEAR(region_excess(half * axis, law, cov), 0.0, 1e-9);
  // The sphere law, or an unusable covariance: S_rd in every direction.
  law.ellipsoid = false;
  EXPECT_EQ(region_shape(law, cov).half_axes, Eigen::Vector3d::Constant(0.005));
  law.ellipsoid = true;
  EXPECT_EQ(region_shape(law, Eigen::Matrix3d::Constant(std::nan(""))).half_axes,
            Eigen::Vector3d::Constant(0.005));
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
