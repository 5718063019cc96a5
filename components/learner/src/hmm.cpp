// Gaussian HMM in log space.
#include "hubot/learning/hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace hubot::learning {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// log N(x_t; μ_k, Σ_k) for every t and k.
Eigen::MatrixXd log_emissions(const GaussianHmm& h, const Sequence& x) {
  const int K = h.states();
  const auto D = static_cast<double>(h.dims());
  Eigen::MatrixXd out(x.rows(), K);
  for (int k = 0; k < K; ++k) {
    const Eigen::LLT<Eigen::MatrixXd> llt(h.covariance[static_cast<std::size_t>(k)]);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("covariance of state " + std::to_string(k) + " is not positive definite");
    const Eigen::MatrixXd L = llt.matrixL();
    const double log_det = 2.0 * L.diagonal().array().log().sum();
    const Eigen::MatrixXd centred =
        (x.rowwise() - h.mean[static_cast<std::size_t>(k)].transpose()).transpose();
    const Eigen::MatrixXd z = L.triangularView<Eigen::Lower>().solve(centred);
    out.col(k) = -0.5 * (D * std::log(2.0 * std::numbers::pi) + log_det +
                         z.colwise().squaredNorm().array()).transpose();
  }
  return out;
}

struct Expectations {
  Eigen::MatrixXd gamma;     // T x K posterior of the states
  Eigen::MatrixXd xi_sum;    // K x K expected transitions
  double log_likelihood = 0;
};

// Emissions are computed in log space and shifted by their maximum at each step before they
// are exponentiated; the recursions are then scaled to sum to one at each step (Rabiner's
// scaling), and the log-likelihood is accumulated in logs. This is the log-space algorithm
// without a logsumexp per cell: nothing under- or overflows, and the inner loops are matrix
// products.
Expectations forward_backward(const GaussianHmm& h, const Sequence& x) {
  const int K = h.states();
  const Eigen::Index T = x.rows();
  const Eigen::MatrixXd logb = log_emissions(h, x);
  const Eigen::VectorXd shift = logb.rowwise().maxCoeff();
  const Eigen::MatrixXd B = (logb.colwise() - shift).array().exp();
  const Eigen::MatrixXd& A = h.transition;
  Eigen::MatrixXd alpha(T, K), beta(T, K);
  Eigen::VectorXd scale(T);
  Expectations e;
  e.log_likelihood = 0;
  for (Eigen::Index t = 0; t < T; ++t) {
    if (t == 0)
      alpha.row(0) = h.initial.transpose().cwiseProduct(B.row(0));
    else
      alpha.row(t) = (alpha.row(t - 1) * A).cwiseProduct(B.row(t));
    scale(t) = alpha.row(t).sum();
    if (!(scale(t) > 0)) {
      // No state can explain this sample from where the chain can be.
      e.log_likelihood = kNegInf;
      e.gamma = Eigen::MatrixXd::Zero(T, K);
      e.xi_sum = Eigen::MatrixXd::Zero(K, K);
      return e;
    }
    alpha.row(t) /= scale(t);
    e.log_likelihood += std::log(scale(t)) + shift(t);
  }
  beta.row(T - 1).setOnes();
  for (Eigen::Index t = T - 1; t-- > 0;)
    beta.row(t) = (A * B.row(t + 1).cwiseProduct(beta.row(t + 1)).transpose()).transpose() / scale(t + 1);
  e.gamma = alpha.cwiseProduct(beta);
  if (T > 1) {
    const Eigen::MatrixXd next =
        (B.bottomRows(T - 1).cwiseProduct(beta.bottomRows(T - 1))).array().colwise() /
        scale.tail(T - 1).array();
    e.xi_sum = A.cwiseProduct(alpha.topRows(T - 1).transpose() * next);
  } else {
    e.xi_sum = Eigen::MatrixXd::Zero(K, K);
  }
  return e;
}

void check_sequences(const std::vector<Sequence>& s) {
  if (s.empty()) throw std::invalid_argument("no sequences to model");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].rows() < 2) throw std::invalid_argument("sequence " + std::to_string(i) + " has fewer than 2 samples");
    if (s[i].cols() != s[0].cols()) throw std::invalid_argument("sequences have different dimensions");
    if (!s[i].allFinite()) throw std::invalid_argument("sequence " + std::to_string(i) + " has a non-finite value");
  }
}

}  // namespace

double log_likelihood(const GaussianHmm& model, const Sequence& x) {
  return forward_backward(model, x).log_likelihood;
}

GaussianHmm initialize_left_to_right(const std::vector<Sequence>& seqs, int K, const HmmOptions& o) {
  check_sequences(seqs);
  if (K < 1) throw std::invalid_argument("an HMM needs at least one state");
  const auto D = seqs[0].cols();
  GaussianHmm h;
  h.initial = Eigen::VectorXd::Zero(K);
  h.initial(0) = 1.0;
  double mean_len = 0;
  for (const auto& s : seqs) mean_len += static_cast<double>(s.rows());
  mean_len /= static_cast<double>(seqs.size());
  const double stay = std::clamp(1.0 - static_cast<double>(K) / mean_len, 0.5, 0.999);
  h.transition = Eigen::MatrixXd::Zero(K, K);
  for (int k = 0; k < K; ++k) {
    if (k + 1 < K) {
      h.transition(k, k) = stay;
      h.transition(k, k + 1) = 1.0 - stay;
    } else {
      h.transition(k, k) = 1.0;
    }
  }
  for (int k = 0; k < K; ++k) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(D);
    Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(D, D);
    double n = 0;
    for (const auto& s : seqs) {
      const Eigen::Index b = s.rows() * k / K, e = std::max(b + 1, s.rows() * (k + 1) / K);
      for (Eigen::Index t = b; t < e; ++t) {
        sum += s.row(t).transpose();
        outer += s.row(t).transpose() * s.row(t);
        n += 1;
      }
    }
    const Eigen::VectorXd mu = sum / n;
    h.mean.push_back(mu);
    h.covariance.push_back(outer / n - mu * mu.transpose() +
                           o.covariance_floor * Eigen::MatrixXd::Identity(D, D));
  }
  return h;
}

GaussianHmm em_step(const GaussianHmm& h, const std::vector<Sequence>& seqs, const HmmOptions& o,
                    double* ll_before) {
  const int K = h.states();
  const auto D = static_cast<Eigen::Index>(h.dims());
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(K);
  Eigen::MatrixXd trans = Eigen::MatrixXd::Zero(K, K);
  Eigen::VectorXd from = Eigen::VectorXd::Zero(K);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(K);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(D, K);
  std::vector<Eigen::MatrixXd> gammas;
  gammas.reserve(seqs.size());
  double ll = 0;
  for (const auto& x : seqs) {
    auto e = forward_backward(h, x);
    ll += e.log_likelihood;
    pi += e.gamma.row(0).transpose();
    trans += e.xi_sum;
    from += e.gamma.topRows(x.rows() - 1).colwise().sum().transpose();
    weight += e.gamma.colwise().sum().transpose();
    sum.noalias() += x.transpose() * e.gamma;
    gammas.push_back(std::move(e.gamma));
  }
  if (ll_before) *ll_before = ll;
  GaussianHmm next = h;
  // Left to right: every sequence starts in the first state.
  if (!o.left_to_right) next.initial = pi / pi.sum();
  for (int i = 0; i < K; ++i) {
    if (from(i) > 0) next.transition.row(i) = trans.row(i) / from(i);
    const double row = next.transition.row(i).sum();
    if (row > 0) next.transition.row(i) /= row;
  }
  for (int k = 0; k < K; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    // A state no sample visits keeps its parameters instead of dividing by zero.
    if (weight(k) < 1e-10) continue;
    const Eigen::VectorXd mu = sum.col(k) / weight(k);
    // Σ = Σ_t γ_t (x_t − μ)(x_t − μ)ᵀ / Σ_t γ_t, from centred data: no cancellation, and a
    // symmetric rank update (half the work of a general product).
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(D, D);
    for (std::size_t s = 0; s < seqs.size(); ++s) {
      const Eigen::MatrixXd w =
          ((seqs[s].rowwise() - mu.transpose()).array().colwise() * gammas[s].col(k).array().sqrt())
              .matrix();
      cov.selfadjointView<Eigen::Lower>().rankUpdate(w.transpose());
    }
    cov = cov.selfadjointView<Eigen::Lower>();
    cov /= weight(k);
    cov.diagonal().array() += o.covariance_floor;
    next.mean[uk] = mu;
    next.covariance[uk] = cov;
  }
  return next;
}

HmmFit baum_welch(const GaussianHmm& start, const std::vector<Sequence>& seqs, const HmmOptions& o) {
  check_sequences(seqs);
  HmmFit fit;
  fit.model = start;
  double prev = kNegInf;
  for (int it = 0; it < o.max_iterations; ++it) {
    double ll = 0;
    GaussianHmm next = em_step(fit.model, seqs, o, &ll);
    fit.history.push_back(ll);
    fit.iterations = it + 1;
    fit.model = next;
    if (std::isfinite(prev) && ll - prev <= o.tolerance * std::abs(ll)) break;
    prev = ll;
  }
  fit.log_likelihood = 0;
  for (const auto& x : seqs) fit.log_likelihood += log_likelihood(fit.model, x);
  fit.history.push_back(fit.log_likelihood);
  return fit;
}

Eigen::VectorXd state_occupancy(const GaussianHmm& model, const std::vector<Sequence>& seqs) {
  Eigen::VectorXd n = Eigen::VectorXd::Zero(model.states());
  for (const auto& x : seqs) n += forward_backward(model, x).gamma.colwise().sum().transpose();
  return n;
}

int free_parameters(int K, int D, bool left_to_right) {
  const int emissions = K * (D + D * (D + 1) / 2);
  const int transitions = left_to_right ? (K - 1) : K * (K - 1);
  const int initial = left_to_right ? 0 : K - 1;
  return emissions + transitions + initial;
}

HmmSelection select_states(const std::vector<Sequence>& seqs, int min_states, int max_states,
                           const HmmOptions& o) {
  check_sequences(seqs);
  if (min_states < 1 || max_states < min_states)
    throw std::invalid_argument("state range " + std::to_string(min_states) + ".." +
                                std::to_string(max_states) + " is empty");
  double n = 0;
  for (const auto& s : seqs) n += static_cast<double>(s.rows());
  HmmSelection sel;
  double best = std::numeric_limits<double>::infinity();
  int worse = 0;  // consecutive counts whose BIC did not beat the best
  for (int K = min_states; K <= max_states && worse < 2; ++K) {
    HmmFit fit = baum_welch(initialize_left_to_right(seqs, K, o), seqs, o);
    const double bic = -2.0 * fit.log_likelihood +
                       free_parameters(K, static_cast<int>(seqs[0].cols()), o.left_to_right) * std::log(n);
    sel.candidates.push_back({K, fit.log_likelihood, bic});
    sel.iterations += fit.iterations;
    if (bic < best) {
      best = bic;
      sel.fit = std::move(fit);
      worse = 0;
    } else {
      ++worse;
    }
  }
  return sel;
}

}  // namespace hubot::learning
