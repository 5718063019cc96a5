// Continuous hidden Markov model with full-covariance Gaussian emissions: log-space
// forward-backward, Baum-Welch over several sequences, left-to-right initialisation, and the
// choice of the number of states by BIC.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hubot::learning {

struct GaussianHmm {
  Eigen::VectorXd initial;                  ///< π, K
  Eigen::MatrixXd transition;               ///< A, K × K, rows sum to 1
  std::vector<Eigen::VectorXd> mean;        ///< μ_k, D each
  std::vector<Eigen::MatrixXd> covariance;  ///< Σ_k, D × D each, positive definite

  int states() const { return static_cast<int>(mean.size()); }
  int dims() const { return mean.empty() ? 0 : static_cast<int>(mean[0].size()); }
};

using Sequence = Eigen::MatrixXd;  ///< rows: time steps, columns: dimensions

struct HmmOptions {
  int max_iterations = 100;
  /// Stop when the log-likelihood gains less than this, relative to its magnitude.
  double tolerance = 1e-6;
  /// The state-count search fits every candidate to this looser tolerance, then refines only
  /// the winner to `tolerance`: the last gains of EM are far below the BIC step between
  /// counts (about (D + D(D+1)/2)·log N per state), so they never change the choice.
  double screening_tolerance = 1e-4;
  /// Covariance regularisation: ε added to the diagonal of every Σ_k after each M-step, in the
  /// data's units squared. 1e-6 is (1 mm)² for positions: it keeps Σ positive definite for
  /// constant or collinear dimensions without blurring real variation.
  double covariance_floor = 1e-6;
  /// Keep the left-to-right structure (transitions only to the same or the next state).
  bool left_to_right = true;
};

/// log p(x | λ) by the forward algorithm in log space.
double log_likelihood(const GaussianHmm& model, const Sequence& x);

/// Left-to-right start: each sequence cut into K equal parts in time; state k takes the
/// mean and covariance of the k-th parts; stay probability from the mean part length.
GaussianHmm initialize_left_to_right(const std::vector<Sequence>& sequences, int states,
                                     const HmmOptions& options = {});

struct HmmFit {
  GaussianHmm model;
  double log_likelihood = 0;  ///< total over the sequences, after the last M-step
  int iterations = 0;
  std::vector<double> history;  ///< log-likelihood before each M-step, then the final one
};

/// Baum-Welch from `start` over all sequences.
HmmFit baum_welch(const GaussianHmm& start, const std::vector<Sequence>& sequences,
                  const HmmOptions& options = {});

/// One EM step (E-step with `model`, then M-step); returns the new model and sets the
/// log-likelihood of `model` (before the step).
GaussianHmm em_step(const GaussianHmm& model, const std::vector<Sequence>& sequences,
                    const HmmOptions& options, double* log_likelihood_before);

/// Expected number of samples in each state over the sequences (Σ_t γ_t(k)).
Eigen::VectorXd state_occupancy(const GaussianHmm& model, const std::vector<Sequence>& sequences);

/// Free parameters of a model (for BIC).
int free_parameters(int states, int dims, bool left_to_right);

struct StateChoice {
  int states;
  double log_likelihood;
  double bic;  ///< −2 log L + p log N
};

struct HmmSelection {
  HmmFit fit;
  std::vector<StateChoice> candidates;
  int iterations = 0;  ///< EM iterations over all candidates
};

/// Fits state counts from min_states up and keeps the lowest BIC. The compromise between few
/// states and likelihood is BIC's; the search stops once two counts in a row have not improved
/// on the best (BIC over K is close to convex here), or at max_states. Candidates are fitted to
/// `screening_tolerance`, the winner is then refined to `tolerance`.
HmmSelection select_states(const std::vector<Sequence>& sequences, int min_states, int max_states,
                           const HmmOptions& options = {});

}  // namespace hubot::learning
