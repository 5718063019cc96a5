// The statistics of the user study (issue 17): descriptive summaries, the paired Wilcoxon
// signed-rank test the paper's design calls for, effect sizes and percentile-bootstrap
// intervals. Plain C++, checked against SciPy (libs/study/test/reference).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

namespace hubot::study {

/// A sample's mean, standard deviation (n − 1), median and quartiles (linear interpolation
/// between order statistics, as NumPy's default and R's type 7).
struct Summary {
  std::size_t n = 0;
  double mean = 0, sd = 0, median = 0, q1 = 0, q3 = 0, min = 0, max = 0;
};
/// Throws std::invalid_argument for an empty or non-finite sample.
Summary summarize(const std::vector<double>& x);

/// The q-quantile (0..1) by linear interpolation (type 7).
double quantile(std::vector<double> x, double q);

/// The two-sided paired Wilcoxon signed-rank test of x − y. Zero differences are dropped (the
/// "wilcox" method). The p-value is exact (the null distribution of W+) when at most 50
/// differences remain and their magnitudes have no ties; otherwise it is the normal
/// approximation with the tie correction and no continuity correction. That is SciPy's
/// `wilcoxon` default, except that SciPy 1.10 keeps its exact branch with ties (truncating W+),
/// where this takes the approximation, as R's `wilcox.test` does.
struct SignedRankTest {
  std::size_t n = 0;  ///< non-zero differences
  double w_plus = 0, w_minus = 0;
  double statistic = 0;  ///< min(W+, W−), SciPy's
  double z = 0;          ///< the normal approximation's z (also given when exact)
  double p = 1;
  bool exact = false;
  /// The matched-pairs rank-biserial correlation (W+ − W−) / (W+ + W−), in [−1, 1]: positive
  /// when x tends to exceed y.
  double rank_biserial = 0;
};
/// Throws std::invalid_argument if the samples differ in length, are not finite, or every
/// difference is zero.
SignedRankTest wilcoxon_signed_rank(const std::vector<double>& x, const std::vector<double>& y);

/// The two-sided Mann–Whitney U test of two independent samples (the between-groups design).
/// The p-value is exact (the null distribution of U) when neither sample has more than 8 values
/// and there are no ties; otherwise it is the normal approximation with the tie correction and
/// the continuity correction. That is SciPy's `mannwhitneyu` default.
struct RankSumTest {
  std::size_t n1 = 0, n2 = 0;
  double u = 0;  ///< U of x (SciPy's statistic)
  double p = 1;
  bool exact = false;
  /// The rank-biserial correlation 2U / (n1 n2) − 1, in [−1, 1]: positive when x tends to exceed y.
  double rank_biserial = 0;
};
/// Throws std::invalid_argument for an empty or non-finite sample.
RankSumTest mann_whitney_u(const std::vector<double>& x, const std::vector<double>& y);

/// Cohen's d for paired samples: the mean difference over the differences' standard deviation.
double cohens_dz(const std::vector<double>& x, const std::vector<double>& y);

struct Interval {
  double low = 0, high = 0;
};
/// The percentile bootstrap interval at `level` (0.95) of `statistic` over the paired samples,
/// resampling the pairs `resamples` times with a generator seeded by `seed`: the same inputs
/// and seed give the same interval.
Interval bootstrap_interval(
    const std::vector<double>& x, const std::vector<double>& y,
    const std::function<double(const std::vector<double>&, const std::vector<double>&)>& statistic,
    double level, int resamples, std::uint64_t seed);

}  // namespace hubot::study
