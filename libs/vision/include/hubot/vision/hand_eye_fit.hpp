// Hand–eye calibration from point pairs: where the robot says a tool is (its arm's frame) and
// where the camera sees its marker (left camera frame). The rigid transform camera → arm is the
// least-squares fit (Umeyama, no scale) over the pairs that agree: a random-sample consensus
// finds them, then the fit is repeated on the inliers until they settle. Plain Eigen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace hubot::vision {

struct PointPair {
  Eigen::Vector3d robot;   ///< [m], the arm's frame
  Eigen::Vector3d camera;  ///< [m], left camera frame
};

struct RigidFitOptions {
  double inlier_m = 0.003;  ///< a pair this far off the consensus fit is an outlier [m]
  int samples = 300;        ///< consensus trials
  std::uint64_t seed = 1;   ///< the trials' random choice (a fit is repeatable)
};

struct RigidFit {
  Eigen::Isometry3d camera_to_robot = Eigen::Isometry3d::Identity();
  double rms = 0;            ///< over the inliers [m]
  std::vector<bool> inlier;  ///< per pair
  int inliers = 0;
};

/// Throws VisionError for fewer than 4 pairs, pairs that are not finite, points that span no
/// plane (all on one line), or fewer than half the pairs agreeing on one transform.
RigidFit fit_rigid(const std::vector<PointPair>& pairs, const RigidFitOptions& options = {});

}  // namespace hubot::vision
