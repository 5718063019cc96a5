// The execution phase's geometry as plain C++/Eigen (no DDS): the guiding path of one arm,
// the search distance along it (the search itself: progress.hpp), and the forbidden-region
// force law with its safety limits. The arbiter and haptic_renderer components are thin adapters on
// it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <vector>

#include "hubot/core/pose.hpp"

namespace hubot::execution {

using hubot::ArmPath;  // hubot/core/pose.hpp: one guiding path point for every layer
using hubot::PathPoint;

/// Weighted distance of the search, on (x, y, z, grasp).
double search_distance(const PathPoint& p, const Eigen::Vector3d& tool, double grasp,
                       double grasp_weight);

struct ForceLaw {
  double radius_m = 0.005;   ///< S_rd: free motion within this distance of the path point
  double k = 60.0;           ///< profile coefficient: the larger, the softer the wall
  double max_force_n = 2.0;  ///< the force is never larger
  /// Beyond the paper: an ellipsoid shaped by the path's position covariance instead of the
  /// sphere, `sigmas` standard deviations wide along each principal axis (never narrower
  /// than `radius_m`'s sphere).
  bool ellipsoid = false;
  double sigmas = 2.0;
  /// Beyond the paper: a tool far from its path point is not on its way along the path (the
  /// surgeon chose another way, or reaches for something else), and a pull at the maximum
  /// toward the point would fight it. From `fade_from_m` of ‖Δ‖ the force fades linearly to
  /// zero at `fade_to_m` [m]; nearer, the law is the paper's.
  double fade_from_m = 0.02;
  double fade_to_m = 0.04;
};

/// The forbidden-region force (equation 8, as we read it; docs/execution.md).
///   delta: path point − tool [m], in the ITP frame;
///   to_target_mm: from the stylus to the haptic target, in the touch frame [mm]
///                 (tch_T_ITP · Δ / U_scl);
///   covariance: the path point's position covariance in the ITP frame (ellipsoid only).
/// Zero inside the region; outside, (‖Δ‖ − S_rd) / (k · S_rd) · to_target_mm, with the
/// normalized distance in place of ‖Δ‖ / S_rd for the ellipsoid; then limited to the maximum,
/// and faded from fade_from_m to zero at fade_to_m. Always finite: any non-finite input gives zero.
Eigen::Vector3d region_force(const Eigen::Vector3d& delta, const Eigen::Vector3d& to_target_mm,
                             const ForceLaw& law,
                             const Eigen::Matrix3d& covariance = Eigen::Matrix3d::Zero());

/// The forbidden region's boundary around its path point: its principal axes (the columns of
/// a rotation) and its half-axes [m]. The sphere of S_rd, or for the ellipsoid law each
/// half-axis max(sigmas·σ, S_rd) along the covariance's principal axes. What the force law
/// measures against, and what the scene draws.
struct RegionShape {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half_axes = Eigen::Vector3d::Zero();
};
RegionShape region_shape(const ForceLaw& law, const Eigen::Matrix3d& covariance);

/// How far outside the region `delta` is, as (‖Δ‖ − S_rd) / S_rd for the sphere, or the
/// matching normalized distance for the ellipsoid; ≤ 0 inside.
double region_excess(const Eigen::Vector3d& delta, const ForceLaw& law,
                     const Eigen::Matrix3d& covariance);

/// Limits how fast a force may change (no kick when guidance starts or stops) and clamps its
/// magnitude; a non-finite request counts as zero.
class ForceRamp {
 public:
  ForceRamp(double max_force_n, double max_rate_n_per_s)
      : max_(max_force_n), rate_(max_rate_n_per_s) {}
  Eigen::Vector3d next(const Eigen::Vector3d& wanted, double dt);
  void reset() { last_.setZero(); }
  const Eigen::Vector3d& last() const { return last_; }
  /// A new bound: from the next step on no force is larger, even one ramping down from above.
  void set_max(double max_force_n) { max_ = max_force_n; }

 private:
  double max_, rate_;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

}  // namespace hubot::execution

namespace hubot::execution {

/// The renderer's per-cycle force for both masters: in HAPTIC_GUIDANCE with fresh, finite
/// inputs, the forbidden-region force of each arm toward its path point, in the touch frame;
/// otherwise zero. Ramped either way, so guidance never starts or stops with a kick.
/// Allocates nothing after construction.
class HapticGuide {
 public:
  struct Options {
    ForceLaw law;
    double scale = 0.3;              ///< U_scl: robot motion per master motion
    double max_rate_n_per_s = 40.0;  ///< how fast a force may change
  };
  HapticGuide(const Options& options, const std::array<Eigen::Matrix3d, 2>& itp_to_robot);

  /// One arm's inputs this cycle, task frame.
  struct ArmInput {
    Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< path point
    Eigen::Vector3d tool = Eigen::Vector3d::Zero();    ///< robot tool tip
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  };
  /// `guide`: in HAPTIC_GUIDANCE with every input fresh and valid. Returns the forces [N].
  const std::array<Eigen::Vector3d, 2>& cycle(bool guide, const std::array<ArmInput, 2>& in,
                                              double dt);
  const std::array<Eigen::Vector3d, 2>& forces() const { return out_; }
  /// The bound on each force from the next cycle on [N]; a lower bound takes effect at once.
  void set_max_force(double n) {
    o_.law.max_force_n = n;
    for (auto& r : ramps_) r.set_max(n);
  }

 private:
  Options o_;
  std::array<Eigen::Matrix3d, 2> itp_to_robot_;
  std::array<ForceRamp, 2> ramps_;
  std::array<Eigen::Vector3d, 2> out_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

}  // namespace hubot::execution
