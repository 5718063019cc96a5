// Gaussian Mixture Regression: the conditional mean and covariance of the output dimensions
// given the input dimension (time), from a mixture of joint Gaussians (the CHMM's states).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hubot::learning {

struct GaussianMixture {
  Eigen::VectorXd weights;                  ///< K, sums to 1
  std::vector<Eigen::VectorXd> mean;        ///< K joint means, input first
  std::vector<Eigen::MatrixXd> covariance;  ///< K joint covariances
};

struct Regression {
  Eigen::MatrixXd mean;                     ///< rows: query points; columns: output dimensions
  std::vector<Eigen::MatrixXd> covariance;  ///< one output covariance per query point
};

/// Conditions every component on dimension 0 (the input) at each `inputs` value and mixes them
/// with the responsibilities of the input (the law of total covariance for the spread).
Regression gmr(const GaussianMixture& mixture, const Eigen::VectorXd& inputs);

}  // namespace hubot::learning
