#include "hubot/execution/guidance.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hubot/core/realtime.hpp"
#include "hubot/execution/teleop.hpp"

namespace hubot::execution {

double search_distance(const PathPoint& p, const Eigen::Vector3d& tool, double grasp, double w) {
  const double dg = w * (p.grasp - grasp);
  return std::sqrt((p.position - tool).squaredNorm() + dg * dg);
}

RegionShape region_shape(const ForceLaw& law, const Eigen::Matrix3d& covariance) {
  const double r = law.radius_m;
  RegionShape shape;
  shape.half_axes = Eigen::Vector3d::Constant(r);
  if (!law.ellipsoid || !covariance.allFinite()) return shape;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  if (eig.info() != Eigen::Success || !eig.eigenvalues().allFinite()) return shape;
  shape.axes = eig.eigenvectors();
  if (shape.axes.determinant() < 0)
    shape.axes.col(2) = -shape.axes.col(2);  // a rotation, not a reflection
  for (int i = 0; i < 3; ++i)
    shape.half_axes[i] = std::max(law.sigmas * std::sqrt(std::max(0.0, eig.eigenvalues()[i])), r);
  return shape;
}

double region_excess(const Eigen::Vector3d& delta, const ForceLaw& law,
                     const Eigen::Matrix3d& covariance) {
  // As (‖Δ‖ − S_rd)/S_rd for a sphere of radius S_rd: the normalized distance to the boundary.
  const RegionShape shape = region_shape(law, covariance);
  const Eigen::Vector3d local = shape.axes.transpose() * delta;
  return local.cwiseQuotient(shape.half_axes).norm() - 1.0;
}

Eigen::Vector3d region_force(const Eigen::Vector3d& delta, const Eigen::Vector3d& to_target_mm,
                             const ForceLaw& law, const Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (!delta.allFinite() || !to_target_mm.allFinite() || !covariance.allFinite()) return zero;
  // A law that is not a finite, positive configuration renders nothing.
  if (!(law.radius_m > 0) || !(law.k > 0) || !(law.max_force_n >= 0) ||
      !std::isfinite(law.radius_m) || !std::isfinite(law.k) || !std::isfinite(law.max_force_n) ||
      (law.ellipsoid && !std::isfinite(law.sigmas)))
    return zero;
  const double excess = region_excess(delta, law, covariance);
  if (!(excess > 0)) return zero;
  Eigen::Vector3d f = (excess / law.k) * to_target_mm;
  const double n = f.norm();
  if (!std::isfinite(n)) return zero;
  if (n > law.max_force_n) f *= law.max_force_n / n;
  // Far from the point, the pull fades (a law without a finite, ordered fade has none).
  const double far = delta.norm();
  if (std::isfinite(law.fade_from_m) && std::isfinite(law.fade_to_m) &&
      law.fade_to_m > law.fade_from_m && far > law.fade_from_m)
    f *= std::max(0.0, (law.fade_to_m - far) / (law.fade_to_m - law.fade_from_m));
  return f;
}

Eigen::Vector3d ForceRamp::next(const Eigen::Vector3d& wanted_in, double dt) {
  if (!(max_ >= 0) || !std::isfinite(max_) || !(rate_ >= 0) || !std::isfinite(rate_))
    return last_.setZero();
  Eigen::Vector3d wanted = wanted_in.allFinite() ? wanted_in : Eigen::Vector3d::Zero();
  const double n = wanted.norm();
  if (n > max_) wanted *= max_ / n;
  const Eigen::Vector3d change = wanted - last_;
  const double most = rate_ * std::max(0.0, dt);
  const double c = change.norm();
  last_ += c > most ? change * (most / c) : change;
  if (!last_.allFinite()) last_.setZero();
  if (const double l = last_.norm(); l > max_) last_ *= max_ / l;  // the bound was just lowered
  return last_;
}

}  // namespace hubot::execution

namespace hubot::execution {

HapticGuide::HapticGuide(const Options& o, const std::array<Eigen::Matrix3d, 2>& itp_to_robot)
    : o_(o),
      itp_to_robot_(itp_to_robot),
      ramps_{ForceRamp(o.law.max_force_n, o.max_rate_n_per_s),
             ForceRamp(o.law.max_force_n, o.max_rate_n_per_s)} {}

const std::array<Eigen::Vector3d, 2>& HapticGuide::cycle(bool guide,
                                                         const std::array<ArmInput, 2>& in,
                                                         double dt) {
  const RealtimeSection section("haptic guide");
  for (std::size_t a = 0; a < 2; ++a) {
    Eigen::Vector3d wanted = Eigen::Vector3d::Zero();
    if (guide && o_.scale > 0) {
      // Δ in the ITP frame; the stylus-to-target vector in the touch frame, in mm.
      const Eigen::Vector3d delta_itp = itp_to_robot_[a].transpose() * (in[a].target - in[a].tool);
      const Eigen::Vector3d to_target_mm =
          touch_to_itp().transpose() * delta_itp * (1000.0 / o_.scale);
      const Eigen::Matrix3d cov_itp =
          itp_to_robot_[a].transpose() * in[a].covariance * itp_to_robot_[a];
      wanted = region_force(delta_itp, to_target_mm, o_.law, cov_itp);
    }
    out_[a] = ramps_[a].next(wanted, dt);
  }
  return out_;
}

}  // namespace hubot::execution
