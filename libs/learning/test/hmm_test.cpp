// The Gaussian HMM: closed forms, brute force, EM monotonicity, state-count choice, and
// degenerate data.
#include "hubot/learning/hmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>

using namespace hubot::learning;

namespace {

double log_normal(const Eigen::VectorXd& x, const Eigen::VectorXd& mu, const Eigen::MatrixXd& cov) {
  const auto d = static_cast<double>(x.size());
  const Eigen::VectorXd c = x - mu;
  return -0.5 * (d * std::log(2 * std::numbers::pi) + std::log(cov.determinant()) +
                 c.dot(cov.inverse() * c));
}

/// Samples a left-to-right HMM with well-separated state means.
std::vector<Sequence> sample_chain(int states, int dims, int sequences, int length, unsigned seed,
                                   double separation = 5.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<Sequence> out;
  for (int s = 0; s < sequences; ++s) {
    Sequence x(length, dims);
    for (int t = 0; t < length; ++t) {
      const int k = std::min(states - 1, t * states / length);
      for (int c = 0; c < dims; ++c) x(t, c) = separation * k * (c + 1) + 0.3 * g(rng);
    }
    out.push_back(x);
  }
  return out;
}

TEST(Hmm, OneStateGivesTheSampleMeanAndCovariance) {
  const auto seqs = sample_chain(3, 2, 2, 60, 1);
  HmmOptions o;
  const auto fit = baum_welch(initialize_left_to_right(seqs, 1, o), seqs, o);
  Eigen::MatrixXd all(120, 2);
  all << seqs[0], seqs[1];
  const Eigen::VectorXd mu = all.colwise().mean();
  const Eigen::MatrixXd c = all.rowwise() - mu.transpose();
  const Eigen::MatrixXd cov =
      c.transpose() * c / 120.0 + o.covariance_floor * Eigen::MatrixXd::Identity(2, 2);
  EXPECT_TRUE(fit.model.mean[0].isApprox(mu, 1e-12));
  EXPECT_TRUE(fit.model.covariance[0].isApprox(cov, 1e-10));
  double ll = 0;
  for (Eigen::Index t = 0; t < 120; ++t) ll += log_normal(all.row(t).transpose(), mu, cov);
  EXPECT_NEAR(fit.log_likelihood, ll, 1e-8 * std::abs(ll));
}

TEST(Hmm, ForwardEqualsBruteForceOverStatePaths) {
  GaussianHmm h;
  h.initial = Eigen::Vector3d(0.5, 0.3, 0.2);
  h.transition.resize(3, 3);
  h.transition << 0.6, 0.3, 0.1, 0.2, 0.5, 0.3, 0.25, 0.25, 0.5;
  for (int k = 0; k < 3; ++k) {
    h.mean.push_back(Eigen::Vector2d(k, -k));
    Eigen::Matrix2d c;
    c << 1.0 + k, 0.3, 0.3, 0.5 + k;
    h.covariance.push_back(c);
  }
  Sequence x(5, 2);
  x << 0.1, 0.2, 1.5, -0.7, 2.2, -1.9, 0.4, 0.0, 1.1, -1.2;
  double total = 0;
  for (int path = 0; path < 243; ++path) {
    int s[5];
    for (int t = 0, p = path; t < 5; ++t, p /= 3) s[t] = p % 3;
    double l = std::log(h.initial(s[0])) +
               log_normal(x.row(0).transpose(), h.mean[s[0]], h.covariance[s[0]]);
    for (int t = 1; t < 5; ++t)
      l += std::log(h.transition(s[t - 1], s[t])) +
           log_normal(x.row(t).transpose(), h.mean[s[t]], h.covariance[s[t]]);
    total += std::exp(l);
  }
  EXPECT_NEAR(log_likelihood(h, x), std::log(total), 1e-10);
}

TEST(Hmm, EmNeverDecreasesTheLikelihood) {
  // Overlapping states: EM has work to do for many iterations.
  const auto seqs = sample_chain(4, 3, 5, 80, 2, 0.2);
  HmmOptions o;
  o.max_iterations = 40;
  o.tolerance = 0;  // run every iteration
  const auto fit = baum_welch(initialize_left_to_right(seqs, 4, o), seqs, o);
  ASSERT_GT(fit.history.size(), 10u);
  for (std::size_t i = 1; i < fit.history.size(); ++i)
    EXPECT_GE(fit.history[i], fit.history[i - 1] - 1e-9 * std::abs(fit.history[i])) << i;
  // Left-to-right structure is kept.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      if (j < i || j > i + 1) {
        EXPECT_EQ(fit.model.transition(i, j), 0.0);
      }
    }
  EXPECT_NEAR(fit.model.transition.rowwise().sum().minCoeff(), 1.0, 1e-12);
}

TEST(Hmm, BicChoosesTheTrueNumberOfStates) {
  const auto seqs = sample_chain(3, 2, 6, 90, 3);
  const auto sel = select_states(seqs, 1, 6);
  EXPECT_EQ(sel.fit.model.states(), 3);
  // 1, 2, 3 improve; 4 and 5 do not: the search stops there.
  ASSERT_EQ(sel.candidates.size(), 5u);
  EXPECT_GT(sel.candidates[3].bic, sel.candidates[2].bic);
}

TEST(Hmm, ConstantDimensionsStayFiniteAndPositiveDefinite) {
  auto seqs = sample_chain(2, 3, 3, 50, 4);
  for (auto& s : seqs) s.col(1).setConstant(0.25);  // a dimension that never moves
  const auto fit = baum_welch(initialize_left_to_right(seqs, 2), seqs);
  EXPECT_TRUE(std::isfinite(fit.log_likelihood));
  for (const auto& c : fit.model.covariance) {
    EXPECT_TRUE(c.allFinite());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c).eigenvalues().minCoeff(), 0.0);
  }
  // More states than samples can fill: no NaN either.
  const auto many = baum_welch(initialize_left_to_right(seqs, 20), seqs);
  EXPECT_TRUE(std::isfinite(many.log_likelihood));
}

TEST(Hmm, BadInputIsAnError) {
  EXPECT_THROW(initialize_left_to_right({}, 2), std::invalid_argument);
  Sequence nan = Sequence::Zero(10, 2);
  nan(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(initialize_left_to_right({nan}, 2), std::invalid_argument);
  EXPECT_THROW(select_states(sample_chain(2, 2, 1, 20, 5), 3, 2), std::invalid_argument);
}

}  // namespace

#include "hubot/learning/gmr.hpp"

namespace {

TEST(Gmr, OneComponentIsTheGaussianConditional) {
  GaussianMixture g;
  g.weights = Eigen::VectorXd::Ones(1);
  Eigen::VectorXd mu(3);
  mu << 2.0, 1.0, -1.0;
  Eigen::MatrixXd c(3, 3);
  c << 4.0, 1.0, -0.5, 1.0, 2.0, 0.3, -0.5, 0.3, 1.0;
  g.mean = {mu};
  g.covariance = {c};
  const Eigen::VectorXd t = Eigen::Vector3d(0.0, 2.0, 5.0);
  const auto r = gmr(g, t);
  for (int q = 0; q < 3; ++q) {
    const Eigen::Vector2d expected_mean =
        mu.tail(2) + c.block(1, 0, 2, 1) / c(0, 0) * (t(q) - mu(0));
    const Eigen::Matrix2d expected_cov =
        c.block(1, 1, 2, 2) - c.block(1, 0, 2, 1) * c.block(0, 1, 1, 2) / c(0, 0);
    EXPECT_TRUE(r.mean.row(q).transpose().isApprox(expected_mean, 1e-12));
    EXPECT_TRUE(r.covariance[static_cast<std::size_t>(q)].isApprox(expected_cov, 1e-12));
  }
}

TEST(Gmr, MixesComponentsByTheirResponsibility) {
  GaussianMixture g;
  g.weights = Eigen::Vector2d(0.5, 0.5);
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d m(k * 10.0, k * 3.0);
    Eigen::Matrix2d c;
    c << 1.0, 0.0, 0.0, 0.01;
    g.mean.push_back(m);
    g.covariance.push_back(c);
  }
  const auto r = gmr(g, Eigen::Vector3d(0.0, 5.0, 1e6));
  EXPECT_NEAR(r.mean(0, 0), 0.0, 1e-9);  // at the first component
  EXPECT_NEAR(r.mean(1, 0), 1.5, 1e-9);  // half way: the average, with the spread between
  EXPECT_NEAR(r.covariance[1](0, 0), 0.01 + 2.25, 1e-9);
  EXPECT_NEAR(r.mean(2, 0), 3.0, 1e-9);  // far away: the nearest component, no NaN
  EXPECT_TRUE(r.mean.allFinite());
}

}  // namespace
