// GMR with a scalar input.
#include "hubot/learning/gmr.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hubot::learning {

Regression gmr(const GaussianMixture& g, const Eigen::VectorXd& inputs) {
  const auto K = static_cast<int>(g.mean.size());
  if (K == 0) throw std::invalid_argument("GMR of an empty mixture");
  const Eigen::Index D = g.mean[0].size() - 1;
  if (D < 1) throw std::invalid_argument("GMR needs at least one output dimension");
  Regression r;
  r.mean.resize(inputs.size(), D);
  r.covariance.assign(static_cast<std::size_t>(inputs.size()), Eigen::MatrixXd::Zero(D, D));
  // Per component: the regression line and the conditional covariance do not depend on t.
  std::vector<Eigen::VectorXd> slope(static_cast<std::size_t>(K));
  std::vector<Eigen::MatrixXd> cond(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const double stt = g.covariance[uk](0, 0);
    if (!(stt > 0))
      throw std::invalid_argument("component " + std::to_string(k) + " has no spread in time");
    const Eigen::VectorXd sxt = g.covariance[uk].block(1, 0, D, 1);
    slope[uk] = sxt / stt;
    cond[uk] = g.covariance[uk].block(1, 1, D, D) - sxt * sxt.transpose() / stt;
  }
  Eigen::VectorXd logh(K), h(K);
  std::vector<Eigen::VectorXd> mu(static_cast<std::size_t>(K));
  for (Eigen::Index q = 0; q < inputs.size(); ++q) {
    const double t = inputs(q);
    for (int k = 0; k < K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double stt = g.covariance[uk](0, 0);
      const double dt = t - g.mean[uk](0);
      logh(k) = std::log(g.weights(k)) - 0.5 * (std::log(2 * M_PI * stt) + dt * dt / stt);
      mu[uk] = g.mean[uk].tail(D) + slope[uk] * dt;
    }
    // Normalize in log space: far from every component, the nearest still decides.
    const double m = logh.maxCoeff();
    h = (logh.array() - m).exp();
    h /= h.sum();
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(D);
    for (int k = 0; k < K; ++k) mean += h(k) * mu[static_cast<std::size_t>(k)];
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(D, D);
    for (int k = 0; k < K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const Eigen::VectorXd d = mu[uk] - mean;
      cov += h(k) * (cond[uk] + d * d.transpose());
    }
    r.mean.row(q) = mean.transpose();
    r.covariance[static_cast<std::size_t>(q)] = cov;
  }
  return r;
}

}  // namespace hubot::learning
