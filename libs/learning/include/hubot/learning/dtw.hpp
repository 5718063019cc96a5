// Multi-dimensional (dependent) dynamic time warping: one warping path for all dimensions,
// Euclidean local cost. Exact, with a Sakoe-Chiba band, and multiscale (coarse-to-fine) for speed.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace hubot::learning {

struct DtwResult {
  double cost = 0;  ///< sum of local costs along the path
  /// Index pairs (i into a, j into b), monotone, from (0, 0) to (n-1, m-1).
  std::vector<std::pair<Eigen::Index, Eigen::Index>> path;
};

/// Rows are time steps, columns dimensions (same count in both).
/// `band` < 0: exact DTW; otherwise cells with |i·m/n − j| > band are excluded.
DtwResult dtw(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index band = -1);

/// Multiscale DTW: solves on sequences halved in length, projects the path one level finer,
/// widens it by `radius` cells and solves again inside it. Cost ≥ the exact cost.
DtwResult dtw_multiscale(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                         Eigen::Index radius = 10);

/// `b` resampled onto the time of `a` along a warping path: row i of the result is the mean
/// of the rows of b matched to row i of a.
Eigen::MatrixXd warp_to(const DtwResult& r, const Eigen::MatrixXd& b, Eigen::Index rows_of_a);

}  // namespace hubot::learning
