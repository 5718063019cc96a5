// Gaussian HMM in log space.
#include "hubot/learning/hmm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace hubot::learning {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
/// State posteriors below this take no part in the covariance update.
constexpr double kNegligibleWeight = 1e-15;

/// The emission densities of a model, factored once for all the sequences it scores: with
/// Σ_k = L_k L_kᵀ, log N(x; μ_k, Σ_k) = c_k − ½ |L_k⁻¹ x − L_k⁻¹ μ_k|². The whitening maps
/// [L_k⁻¹, −L_k⁻¹ μ_k] of all states are stacked into one (K·D) × (D + 1) matrix, so a
/// sequence's whole table is one matrix product (far faster than K triangular solves) plus a
/// squared norm per block.
struct Emissions {
  Eigen::MatrixXd whiten;
  Eigen::VectorXd constant;  // c_k = −½ (D log 2π + log |Σ_k|)

  explicit Emissions(const GaussianHmm& h) {
    const int K = h.states();
    const Eigen::Index D = h.dims();
    whiten.resize(K * D, D + 1);
    constant.resize(K);
    for (int k = 0; k < K; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const Eigen::LLT<Eigen::MatrixXd> llt(h.covariance[uk]);
      if (llt.info() != Eigen::Success)
        throw std::runtime_error("covariance of state " + std::to_string(k) +
                                 " is not positive definite");
      Eigen::MatrixXd Linv = Eigen::MatrixXd::Identity(D, D);
      llt.matrixL().solveInPlace(Linv);
      whiten.block(k * D, 0, D, D) = Linv;
      whiten.block(k * D, D, D, 1) = -(Linv * h.mean[uk]);
      const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
      constant(k) = -0.5 * (static_cast<double>(D) * std::log(2.0 * std::numbers::pi) + log_det);
    }
  }

  /// log N(x_t; μ_k, Σ_k) for every state k (rows) and step t (columns).
  Eigen::MatrixXd log_density(const Sequence& x) const {
    const Eigen::Index K = constant.size(), D = whiten.cols() - 1, T = x.rows();
    Eigen::MatrixXd z(K * D, T);
    z.noalias() = whiten.leftCols(D) * x.transpose();
    z.colwise() += whiten.col(D);
    // z holds, per step, K blocks of D: as a D × (K·T) matrix its column norms are the table.
    const Eigen::Map<const Eigen::MatrixXd> blocks(z.data(), D, K * T);
    Eigen::MatrixXd out(K, T);
    Eigen::Map<Eigen::RowVectorXd>(out.data(), K * T) = -0.5 * blocks.colwise().squaredNorm();
    out.colwise() += constant;
    return out;
  }
};

struct Expectations {
  Eigen::MatrixXd gamma;   // K x T posterior of the states
  Eigen::MatrixXd xi_sum;  // K x K expected transitions
  double log_likelihood = 0;
};

// Emissions are computed in log space and shifted by their maximum at each step before they
// are exponentiated; the recursions are then scaled to sum to one at each step (Rabiner's
// scaling), and the log-likelihood is accumulated in logs. This is the log-space algorithm
// without a logsumexp per cell: nothing under- or overflows. Everything is stored state ×
// time, so each step reads one contiguous column; with a handful of states, plain loops beat
// matrix-vector calls.
Expectations forward_backward(const GaussianHmm& h, const Emissions& emissions, const Sequence& x) {
  const Eigen::Index K = h.states(), T = x.rows();
  Eigen::MatrixXd B = emissions.log_density(x);
  const Eigen::RowVectorXd shift = B.colwise().maxCoeff();
  B.rowwise() -= shift;
  B = B.array().exp();  // a plain array expression, so Eigen's vector exp runs
  const Eigen::MatrixXd& A = h.transition;
  // The transitions that can happen. A zero stays zero under Baum-Welch, and a left-to-right
  // chain has about 2K of them instead of K²: the recursions visit only these (exactly the
  // same sums, since the skipped terms are 0 times a finite number).
  struct Arc {
    Eigen::Index from, to;
    double p;
  };
  std::vector<Arc> arcs;  // by destination, for the forward step
  for (Eigen::Index j = 0; j < K; ++j)
    for (Eigen::Index i = 0; i < K; ++i)
      if (A(i, j) != 0.0) arcs.push_back({i, j, A(i, j)});
  Eigen::MatrixXd alpha(K, T), beta(K, T);
  Eigen::VectorXd scale(T);
  Expectations e;
  e.log_likelihood = 0;
  for (Eigen::Index t = 0; t < T; ++t) {
    double* at = alpha.col(t).data();
    const double* bt = B.col(t).data();
    double total = 0;
    if (t == 0) {
      for (Eigen::Index j = 0; j < K; ++j) total += (at[j] = h.initial(j) * bt[j]);
    } else {
      const double* prev = alpha.col(t - 1).data();
      for (Eigen::Index j = 0; j < K; ++j) at[j] = 0;
      for (const Arc& r : arcs)
        at[r.to] += prev[r.from] * r.p;  // α_t(j) = b_t(j) Σ_i α_{t−1}(i) A(i, j)
      for (Eigen::Index j = 0; j < K; ++j) total += (at[j] *= bt[j]);
    }
    if (!(total > 0)) {
      // No state can explain this sample from where the chain can be.
      e.log_likelihood = kNegInf;
      e.gamma = Eigen::MatrixXd::Zero(K, T);
      e.xi_sum = Eigen::MatrixXd::Zero(K, K);
      return e;
    }
    scale(t) = total;
    const double inv = 1.0 / total;
    for (Eigen::Index j = 0; j < K; ++j) at[j] *= inv;
    e.log_likelihood += std::log(total) + shift(t);
  }
  // next(:, t) = b_t ∘ β_t / c_t: what both the backward step and ξ need. ξ is accumulated
  // as the recursion goes: Σ_t α_t(i) A(i, j) next_{t+1}(j).
  Eigen::VectorXd next(K), next_prev(K);
  std::vector<double> outer_arc(arcs.size(), 0.0);  // Σ_t α_t(i) next_{t+1}(j), per arc
  beta.col(T - 1).setOnes();
  next = B.col(T - 1) / scale(T - 1);
  for (Eigen::Index t = T - 1; t-- > 0;) {
    double* bt = beta.col(t).data();
    const double* at = alpha.col(t).data();
    for (Eigen::Index i = 0; i < K; ++i) bt[i] = 0;
    for (std::size_t n = 0; n < arcs.size(); ++n) {
      const Arc& r = arcs[n];
      outer_arc[n] += at[r.from] * next(r.to);
      bt[r.from] += r.p * next(r.to);  // β_t(i) = Σ_j A(i, j) next_{t+1}(j)
    }
    const double inv = 1.0 / scale(t);
    const double* b = B.col(t).data();
    for (Eigen::Index i = 0; i < K; ++i) next_prev(i) = b[i] * bt[i] * inv;
    std::swap(next, next_prev);
  }
  e.gamma = alpha.cwiseProduct(beta);
  e.xi_sum = Eigen::MatrixXd::Zero(K, K);
  for (std::size_t n = 0; n < arcs.size(); ++n)
    e.xi_sum(arcs[n].from, arcs[n].to) = arcs[n].p * outer_arc[n];
  return e;
}

void check_sequences(const std::vector<Sequence>& s) {
  if (s.empty()) throw std::invalid_argument("no sequences to model");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].rows() < 2)
      throw std::invalid_argument("sequence " + std::to_string(i) + " has fewer than 2 samples");
    if (s[i].cols() != s[0].cols())
      throw std::invalid_argument("sequences have different dimensions");
    if (!s[i].allFinite())
      throw std::invalid_argument("sequence " + std::to_string(i) + " has a non-finite value");
  }
}

}  // namespace

double log_likelihood(const GaussianHmm& model, const Sequence& x) {
  return forward_backward(model, Emissions(model), x).log_likelihood;
}

GaussianHmm initialize_left_to_right(const std::vector<Sequence>& seqs, int K,
                                     const HmmOptions& o) {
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
  const Emissions emissions(h);
  for (const auto& x : seqs) {
    auto e = forward_backward(h, emissions, x);
    ll += e.log_likelihood;
    pi += e.gamma.col(0);
    trans += e.xi_sum;
    from += e.gamma.leftCols(x.rows() - 1).rowwise().sum();
    weight += e.gamma.rowwise().sum();
    sum.noalias() += x.transpose() * e.gamma.transpose();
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
    // Σ = Σ_t γ_t (x_t − μ)(x_t − μ)ᵀ / Σ_t γ_t, from centred data (no cancellation), as one
    // symmetric rank update over the samples the state explains. In a left-to-right chain
    // each sample belongs to one or two states; samples with γ below kNegligibleWeight are
    // left out, which changes Σ by less than T·1e-15 of its scale and saves most of the work.
    Eigen::Index rows = 0;
    for (const auto& g : gammas) rows += (g.row(k).array() > kNegligibleWeight).count();
    Eigen::MatrixXd w(D, rows);  // one weighted, centred sample per column
    Eigen::Index r = 0;
    for (std::size_t s = 0; s < seqs.size(); ++s) {
      const auto& g = gammas[s];
      for (Eigen::Index t = 0; t < g.cols(); ++t)
        if (g(k, t) > kNegligibleWeight)
          w.col(r++) = (seqs[s].row(t).transpose() - mu) * std::sqrt(g(k, t));
    }
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(D, D);
    cov.selfadjointView<Eigen::Lower>().rankUpdate(w);
    cov = cov.selfadjointView<Eigen::Lower>();
    cov /= weight(k);
    cov.diagonal().array() += o.covariance_floor;
    next.mean[uk] = mu;
    next.covariance[uk] = cov;
  }
  return next;
}

HmmFit baum_welch(const GaussianHmm& start, const std::vector<Sequence>& seqs,
                  const HmmOptions& o) {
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
  const Emissions emissions(fit.model);
  for (const auto& x : seqs)
    fit.log_likelihood += forward_backward(fit.model, emissions, x).log_likelihood;
  fit.history.push_back(fit.log_likelihood);
  return fit;
}

Eigen::VectorXd state_occupancy(const GaussianHmm& model, const std::vector<Sequence>& seqs) {
  Eigen::VectorXd n = Eigen::VectorXd::Zero(model.states());
  const Emissions emissions(model);
  for (const auto& x : seqs) n += forward_backward(model, emissions, x).gamma.rowwise().sum();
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
  HmmOptions screening = o;
  screening.tolerance = std::max(o.tolerance, o.screening_tolerance);
  double best = std::numeric_limits<double>::infinity();
  int worse = 0;  // consecutive counts whose BIC did not beat the best
  for (int K = min_states; K <= max_states && worse < 2; ++K) {
    HmmFit fit = baum_welch(initialize_left_to_right(seqs, K, screening), seqs, screening);
    const double bic =
        -2.0 * fit.log_likelihood +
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
  if (screening.tolerance > o.tolerance) {
    const int screened = sel.fit.iterations;
    sel.fit = baum_welch(sel.fit.model, seqs, o);
    sel.iterations += sel.fit.iterations;
    sel.fit.iterations += screened;
  }
  return sel;
}

}  // namespace hubot::learning
