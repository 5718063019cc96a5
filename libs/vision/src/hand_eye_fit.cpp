#include "hubot/vision/hand_eye_fit.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

namespace {

/// The least-squares rigid transform over the pairs `use` (Kabsch: the SVD of the
/// cross-covariance, its determinant's sign kept so the result is a rotation, not a mirror).
Eigen::Isometry3d fit_on(const std::vector<PointPair>& pairs, const std::vector<int>& use) {
  Eigen::Vector3d cam_mean = Eigen::Vector3d::Zero(), rob_mean = Eigen::Vector3d::Zero();
  for (int i : use)
    cam_mean += pairs[static_cast<std::size_t>(i)].camera,
        rob_mean += pairs[static_cast<std::size_t>(i)].robot;
  cam_mean /= static_cast<double>(use.size());
  rob_mean /= static_cast<double>(use.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int i : use)
    h += (pairs[static_cast<std::size_t>(i)].camera - cam_mean) *
         (pairs[static_cast<std::size_t>(i)].robot - rob_mean).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  t.translation() = rob_mean - t.linear() * cam_mean;
  return t;
}

double residual(const Eigen::Isometry3d& t, const PointPair& p) {
  return (t * p.camera - p.robot).norm();
}

/// The second-largest spread of points about their mean: ~0 when they lie on one line.
double spread(const std::vector<PointPair>& pairs) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pairs) mean += p.camera;
  mean /= static_cast<double>(pairs.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pairs) cov += (p.camera - mean) * (p.camera - mean).transpose();
  const Eigen::Vector3d s =
      Eigen::JacobiSVD<Eigen::Matrix3d>(cov / static_cast<double>(pairs.size())).singularValues();
  return std::sqrt(s(1));
}

}  // namespace

RigidFit fit_rigid(const std::vector<PointPair>& pairs, const RigidFitOptions& o) {
  const int n = static_cast<int>(pairs.size());
  if (n < 4)
    throw VisionError("hand-eye: " + std::to_string(n) +
                      " pairs; at least 4 are needed (better 20 or more, spread out)");
  for (int i = 0; i < n; ++i)
    if (!pairs[static_cast<std::size_t>(i)].robot.allFinite() ||
        !pairs[static_cast<std::size_t>(i)].camera.allFinite())
      throw VisionError("hand-eye: pair " + std::to_string(i + 1) + " is not finite");
  if (spread(pairs) < 1e-3)
    throw VisionError(
        "hand-eye: the marker positions lie on one line (spread < 1 mm across it): move the tool "
        "in more than one direction");
  // Consensus: the 3-point fit that most pairs agree with.
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best_inliers;
  for (int trial = 0; trial < o.samples; ++trial) {
    std::vector<int> s{pick(rng), pick(rng), pick(rng)};
    if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) continue;
    const Eigen::Vector3d a =
        pairs[static_cast<std::size_t>(s[1])].camera - pairs[static_cast<std::size_t>(s[0])].camera;
    const Eigen::Vector3d b =
        pairs[static_cast<std::size_t>(s[2])].camera - pairs[static_cast<std::size_t>(s[0])].camera;
    if (a.cross(b).norm() < 1e-6) continue;  // nearly collinear sample
    const Eigen::Isometry3d t = fit_on(pairs, s);
    std::vector<int> in;
    for (int i = 0; i < n; ++i)
      if (residual(t, pairs[static_cast<std::size_t>(i)]) < o.inlier_m) in.push_back(i);
    if (in.size() > best_inliers.size()) best_inliers = std::move(in);
  }
  if (static_cast<int>(best_inliers.size()) * 2 < n || best_inliers.size() < 4)
    throw VisionError("hand-eye: no transform fits half of the " + std::to_string(n) +
                      " pairs within " + std::to_string(o.inlier_m * 1000) +
                      " mm (best: " + std::to_string(best_inliers.size()) +
                      "); are the robot and camera columns of the same arm and in metres?");
  // Refine: least squares on the inliers, the inliers again from that fit, until they settle.
  RigidFit fit;
  std::vector<int> use = best_inliers;
  for (int round = 0; round < 10; ++round) {
    fit.camera_to_robot = fit_on(pairs, use);
    std::vector<int> next;
    for (int i = 0; i < n; ++i)
      if (residual(fit.camera_to_robot, pairs[static_cast<std::size_t>(i)]) < o.inlier_m)
        next.push_back(i);
    if (next.size() < 4) break;
    const bool same = next == use;
    use = std::move(next);
    if (same) break;
  }
  fit.camera_to_robot = fit_on(pairs, use);
  fit.inlier.assign(static_cast<std::size_t>(n), false);
  double sum = 0;
  for (int i : use) {
    fit.inlier[static_cast<std::size_t>(i)] = true;
    const double r = residual(fit.camera_to_robot, pairs[static_cast<std::size_t>(i)]);
    sum += r * r;
  }
  fit.inliers = static_cast<int>(use.size());
  fit.rms = std::sqrt(sum / static_cast<double>(use.size()));
  return fit;
}

}  // namespace hubot::vision
