#include "hubot/study/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

namespace hubot::study {
namespace {

void check_finite(const std::vector<double>& x, const char* what) {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(std::string(what) + ": value " + std::to_string(i) +
                                  " is not finite");
}

double mean_of(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double sd_of(const std::vector<double>& x) {
  if (x.size() < 2) return 0;
  const double m = mean_of(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

/// Ranks 1..n of `v` (ascending), ties given their mean rank; `tie_sizes` gets each tie's size.
std::vector<double> ranks(const std::vector<double>& v, std::vector<std::size_t>& tie_sizes) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = (static_cast<double>(i) + static_cast<double>(j)) / 2.0 + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean_rank;
    if (j > i) tie_sizes.push_back(j - i + 1);
    i = j + 1;
  }
  return r;
}

/// P(W+ = k) under the null for n differences: the number of subsets of {1..n} summing to k, / 2^n.
std::vector<double> signed_rank_pmf(std::size_t n) {
  const std::size_t top = n * (n + 1) / 2;
  std::vector<double> count(top + 1, 0.0);
  count[0] = 1;
  for (std::size_t r = 1; r <= n; ++r)
    for (std::size_t k = top; k >= r; --k) count[k] += count[k - r];
  const double total = std::ldexp(1.0, static_cast<int>(n));
  for (double& c : count) c /= total;
  return count;
}

}  // namespace

double quantile(std::vector<double> x, double q) {
  if (x.empty()) throw std::invalid_argument("quantile of an empty sample");
  std::sort(x.begin(), x.end());
  const double h = q * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

Summary summarize(const std::vector<double>& x) {
  if (x.empty()) throw std::invalid_argument("summary of an empty sample");
  check_finite(x, "sample");
  Summary s;
  s.n = x.size();
  s.mean = mean_of(x);
  s.sd = sd_of(x);
  s.median = quantile(x, 0.5);
  s.q1 = quantile(x, 0.25);
  s.q3 = quantile(x, 0.75);
  s.min = *std::min_element(x.begin(), x.end());
  s.max = *std::max_element(x.begin(), x.end());
  return s;
}

SignedRankTest wilcoxon_signed_rank(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    throw std::invalid_argument("paired samples of different lengths: " + std::to_string(x.size()) +
                                " and " + std::to_string(y.size()));
  check_finite(x, "first sample");
  check_finite(y, "second sample");
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] != y[i]) d.push_back(x[i] - y[i]);
  if (d.empty())
    throw std::invalid_argument("every paired difference is zero: the test is undefined");
  std::vector<double> magnitude(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) magnitude[i] = std::abs(d[i]);
  std::vector<std::size_t> ties;
  const std::vector<double> r = ranks(magnitude, ties);

  SignedRankTest t;
  t.n = d.size();
  for (std::size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? t.w_plus : t.w_minus) += r[i];
  t.statistic = std::min(t.w_plus, t.w_minus);
  t.rank_biserial = (t.w_plus - t.w_minus) / (t.w_plus + t.w_minus);

  const double n = static_cast<double>(t.n);
  const double mean = n * (n + 1) / 4;
  double var = n * (n + 1) * (2 * n + 1);
  for (std::size_t k : ties) var -= 0.5 * static_cast<double>(k) * (static_cast<double>(k * k) - 1);
  var /= 24;
  t.z = var > 0 ? (t.statistic - mean) / std::sqrt(var) : 0;
  t.exact = t.n <= 50 && ties.empty();
  if (t.exact) {
    const auto pmf = signed_rank_pmf(t.n);
    const auto w = static_cast<std::size_t>(std::lround(t.w_plus));
    if (w == (pmf.size() - 1) / 2) {  // the centre of the distribution
      t.p = 1.0;
    } else {
      double less = 0, greater = 0;
      for (std::size_t k = 0; k <= w; ++k) less += pmf[k];
      for (std::size_t k = w; k < pmf.size(); ++k) greater += pmf[k];
      t.p = std::min(1.0, 2 * std::min(less, greater));
    }
  } else {
    t.p = std::min(1.0, std::erfc(std::abs(t.z) / std::sqrt(2.0)));
  }
  return t;
}

double cohens_dz(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2)
    throw std::invalid_argument("Cohen's d_z needs two paired samples of 2 or more");
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - y[i];
  const double sd = sd_of(d);
  if (sd == 0) throw std::invalid_argument("Cohen's d_z: the differences do not vary");
  return mean_of(d) / sd;
}

RankSumTest mann_whitney_u(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.empty() || y.empty()) throw std::invalid_argument("Mann-Whitney: two non-empty samples");
  for (const auto* v : {&x, &y})
    for (double a : *v)
      if (!std::isfinite(a)) throw std::invalid_argument("Mann-Whitney: a non-finite value");
  const std::size_t n1 = x.size(), n2 = y.size(), n = n1 + n2;
  // Mid-ranks of the pooled sample, and the tie groups' sizes.
  std::vector<std::pair<double, std::size_t>> all;
  for (std::size_t i = 0; i < n; ++i) all.push_back({i < n1 ? x[i] : y[i - n1], i});
  std::sort(all.begin(), all.end());
  std::vector<double> rank(n);
  double ties = 0;  // Σ (t³ − t)
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && all[j + 1].first == all[i].first) ++j;
    const double t = static_cast<double>(j - i + 1);
    for (std::size_t k = i; k <= j; ++k)
      rank[all[k].second] = 0.5 * static_cast<double>(i + j) + 1.0;
    ties += t * t * t - t;
    i = j + 1;
  }
  double r1 = 0;
  for (std::size_t i = 0; i < n1; ++i) r1 += rank[i];
  RankSumTest t;
  t.n1 = n1;
  t.n2 = n2;
  const double m1 = static_cast<double>(n1), m2 = static_cast<double>(n2);
  t.u = r1 - m1 * (m1 + 1) / 2;
  t.rank_biserial = 2 * t.u / (m1 * m2) - 1;
  const double big = std::max(t.u, m1 * m2 - t.u);
  t.exact = n1 <= 8 && n2 <= 8 && ties == 0;
  if (t.exact) {
    // The null distribution of U: counts of the arrangements, c(u; a, b) = c(u − b; a − 1, b) +
    // c(u; a, b − 1).
    const std::size_t umax = n1 * n2;
    std::vector<std::vector<double>> c(
        n2 + 1, std::vector<double>(umax + 1, 0));      // c[b][u] for the current a
    for (std::size_t b = 0; b <= n2; ++b) c[b][0] = 1;  // a = 0
    for (std::size_t a = 1; a <= n1; ++a) {
      std::vector<std::vector<double>> next(n2 + 1, std::vector<double>(umax + 1, 0));
      next[0][0] = 1;
      for (std::size_t b = 1; b <= n2; ++b)
        for (std::size_t u = 0; u <= umax; ++u)
          next[b][u] = (u >= b ? c[b][u - b] : 0) + next[b - 1][u];
      c.swap(next);
    }
    double total = 0, at_least = 0;
    for (std::size_t u = 0; u <= umax; ++u) {
      total += c[n2][u];
      if (static_cast<double>(u) >= big - 1e-9) at_least += c[n2][u];
    }
    t.p = std::min(1.0, 2 * at_least / total);
  } else {
    const double mu = m1 * m2 / 2;
    const double sd = std::sqrt(m1 * m2 / 12 *
                                ((static_cast<double>(n) + 1) -
                                 ties / (static_cast<double>(n) * (static_cast<double>(n) - 1))));
    const double z = (big - mu - 0.5) / sd;
    t.p = sd > 0 ? std::clamp(std::erfc(z / std::sqrt(2.0)), 0.0, 1.0) : 1.0;
  }
  return t;
}

Interval bootstrap_interval(
    const std::vector<double>& x, const std::vector<double>& y,
    const std::function<double(const std::vector<double>&, const std::vector<double>&)>& statistic,
    double level, int resamples, std::uint64_t seed) {
  if (x.size() != y.size() || x.empty())
    throw std::invalid_argument("bootstrap: two paired samples of the same length");
  if (!(level > 0 && level < 1) || resamples < 10)
    throw std::invalid_argument("bootstrap: level in (0, 1), 10 or more resamples");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, x.size() - 1);
  std::vector<double> values, bx(x.size()), by(y.size());
  values.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const std::size_t j = pick(rng);
      bx[i] = x[j];
      by[i] = y[j];
    }
    const double v = statistic(bx, by);
    if (std::isfinite(v)) values.push_back(v);  // a degenerate resample (no variation) is left out
  }
  if (values.empty()) throw std::invalid_argument("bootstrap: no resample gave a finite statistic");
  const double alpha = (1 - level) / 2;
  return {quantile(values, alpha), quantile(values, 1 - alpha)};
}

}  // namespace hubot::study
