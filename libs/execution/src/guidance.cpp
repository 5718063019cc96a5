#include "hubot/execution/guidance.hpp"
#include "hubot/execution/teleop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace hubot::execution {

double search_distance(const PathPoint& p, const Eigen::Vector3d& tool, double grasp, double w) {
  const double dg = w * (p.grasp - grasp);
  return std::sqrt((p.position - tool).squaredNorm() + dg * dg);
}

std::size_t PathTracker::update(const ArmPath& path, const Eigen::Vector3d& tool, double grasp) {
  if (path.empty()) return index_ = 0;
  index_ = std::min(index_, path.size() - 1);
  if (!tool.allFinite() || !std::isfinite(grasp)) return index_;
  const std::size_t last = std::min(path.size() - 1, index_ + o_.window);
  std::size_t best = index_;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = index_; i <= last; ++i) {
    const double d = search_distance(path[i], tool, grasp, o_.grasp_weight);
    if (d < best_d) {  // the first of equals: no needless skipping ahead
      best_d = d;
      best = i;
    }
  }
  return index_ = best;
}

std::size_t track_both(const std::array<ArmPath, 2>& paths, std::size_t here, const std::array<Eigen::Vector3d, 2>& tools,
                       const std::array<double, 2>& grasps, const SearchOptions& o, double still_m, double leave_m) {
  if (paths[0].empty() || paths[1].empty()) return 0;
  here = std::min({here, paths[0].size() - 1, paths[1].size() - 1});
  std::array<std::size_t, 2> proposed{}, window_end{};
  std::array<bool, 2> moving{}, left{};
  for (std::size_t a = 0; a < 2; ++a) {
    const ArmPath& p = paths[a];
    PathTracker t(o);
    t.reset(here);
    proposed[a] = t.update(p, tools[a], grasps[a]);
    window_end[a] = std::min(p.size() - 1, here + o.window);
    double span = 0;  // how far the tool's path goes within the window (a jaw alone does not say where the task is)
    for (std::size_t i = here; i <= window_end[a]; ++i) span = std::max(span, (p[i].position - p[here].position).norm());
    // A moving path tells where the task is only while its tool is near it.
    moving[a] = span > still_m && (p[proposed[a]].position - tools[a]).norm() < 2 * leave_m;
    left[a] = tools[a].allFinite() && (tools[a] - p[here].position).norm() > leave_m;
  }
  if (moving[0] && moving[1]) return std::min(proposed[0], proposed[1]);
  if (moving[0]) return proposed[0];
  if (moving[1]) return proposed[1];
  if (left[0] && left[1]) return std::min(window_end[0], window_end[1]);
  return here;
}

RegionShape region_shape(const ForceLaw& law, const Eigen::Matrix3d& covariance) {
  const double r = law.radius_m;
  RegionShape shape;
  shape.half_axes = Eigen::Vector3d::Constant(r);
  if (!law.ellipsoid || !covariance.allFinite()) return shape;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  if (eig.info() != Eigen::Success || !eig.eigenvalues().allFinite()) return shape;
  shape.axes = eig.eigenvectors();
  if (shape.axes.determinant() < 0) shape.axes.col(2) = -shape.axes.col(2);  // a rotation, not a reflection
  for (int i = 0; i < 3; ++i) shape.half_axes[i] = std::max(law.sigmas * std::sqrt(std::max(0.0, eig.eigenvalues()[i])), r);
  return shape;
}

double region_excess(const Eigen::Vector3d& delta, const ForceLaw& law, const Eigen::Matrix3d& covariance) {
  // As (‖Δ‖ − S_rd)/S_rd for a sphere of radius S_rd: the normalized distance to the boundary.
  const RegionShape shape = region_shape(law, covariance);
  const Eigen::Vector3d local = shape.axes.transpose() * delta;
  return local.cwiseQuotient(shape.half_axes).norm() - 1.0;
}

Eigen::Vector3d region_force(const Eigen::Vector3d& delta, const Eigen::Vector3d& to_target_mm, const ForceLaw& law,
                             const Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (!delta.allFinite() || !to_target_mm.allFinite() || !covariance.allFinite()) return zero;
  // A law that is not a finite, positive configuration renders nothing.
  if (!(law.radius_m > 0) || !(law.k > 0) || !(law.max_force_n >= 0) || !std::isfinite(law.radius_m) ||
      !std::isfinite(law.k) || !std::isfinite(law.max_force_n) || (law.ellipsoid && !std::isfinite(law.sigmas)))
    return zero;
  const double excess = region_excess(delta, law, covariance);
  if (!(excess > 0)) return zero;
  Eigen::Vector3d f = (excess / law.k) * to_target_mm;
  const double n = f.norm();
  if (!std::isfinite(n)) return zero;
  if (n > law.max_force_n) f *= law.max_force_n / n;
  return f;
}

Eigen::Vector3d ForceRamp::next(const Eigen::Vector3d& wanted_in, double dt) {
  if (!(max_ >= 0) || !std::isfinite(max_) || !(rate_ >= 0) || !std::isfinite(rate_)) return last_.setZero();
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
      ramps_{ForceRamp(o.law.max_force_n, o.max_rate_n_per_s), ForceRamp(o.law.max_force_n, o.max_rate_n_per_s)} {}

const std::array<Eigen::Vector3d, 2>& HapticGuide::cycle(bool guide, const std::array<ArmInput, 2>& in, double dt) {
  for (std::size_t a = 0; a < 2; ++a) {
    Eigen::Vector3d wanted = Eigen::Vector3d::Zero();
    if (guide && o_.scale > 0) {
      // Δ in the ITP frame; the stylus-to-target vector in the touch frame, in mm.
      const Eigen::Vector3d delta_itp = itp_to_robot_[a].transpose() * (in[a].target - in[a].tool);
      const Eigen::Vector3d to_target_mm = touch_to_itp().transpose() * delta_itp * (1000.0 / o_.scale);
      const Eigen::Matrix3d cov_itp = itp_to_robot_[a].transpose() * in[a].covariance * itp_to_robot_[a];
      wanted = region_force(delta_itp, to_target_mm, o_.law, cov_itp);
    }
    out_[a] = ramps_[a].next(wanted, dt);
  }
  return out_;
}

}  // namespace hubot::execution
