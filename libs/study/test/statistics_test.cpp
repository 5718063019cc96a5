#include "hubot/study/statistics.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "hubot/core/testing/scratch.hpp"

namespace hubot::study {
namespace {

TEST(Summary, MeanSdMedianAndQuartilesOfAKnownSample) {
  const Summary s = summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);  // the n − 1 standard deviation
  EXPECT_DOUBLE_EQ(s.median, 4.5);
  EXPECT_DOUBLE_EQ(s.q1, 4.0);
  EXPECT_DOUBLE_EQ(s.q3, 5.5);
  EXPECT_THROW(summarize({}), std::invalid_argument);
  EXPECT_THROW(summarize({1, NAN}), std::invalid_argument);
}

TEST(SignedRank, TheExactDistributionOfTheTextbookCase) {
  // All ten differences positive: W− = 0, the exact two-sided p is 2 / 2^10.
  const std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10.5},
                            y = {0, 1, 2, 3.5, 4, 5, 6, 7, 8, 9};
  const auto t = wilcoxon_signed_rank(x, y);
  EXPECT_TRUE(t.exact == false) << "ties among |d| (nine of them are 1): the normal approximation";
  const std::vector<double> a = {1.1, 2.3, 3.6, 4.0, 5.5, 6.1, 7.7, 8.2, 9.9, 11.0};
  const std::vector<double> b = {1.0, 2.1, 3.3, 3.6, 5.0, 5.5, 7.0, 7.4, 9.0, 10.0};
  const auto e = wilcoxon_signed_rank(a, b);
  EXPECT_TRUE(e.exact);
  EXPECT_EQ(e.statistic, 0.0);
  EXPECT_DOUBLE_EQ(e.p, 2.0 / 1024.0);
  EXPECT_DOUBLE_EQ(e.rank_biserial, 1.0);
  EXPECT_THROW(wilcoxon_signed_rank({1, 2}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(wilcoxon_signed_rank({1, 2}, {1}), std::invalid_argument);
}

TEST(Bootstrap, TheSameSeedGivesTheSameIntervalAndIt95PercentCoversTheTruth) {
  auto mean_difference = [](const std::vector<double>& x, const std::vector<double>& y) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[i] - y[i];
    return s / static_cast<double>(x.size());
  };
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 1);
  int covered = 0;
  const int datasets = 200;
  for (int k = 0; k < datasets; ++k) {
    std::vector<double> x(20), y(20);
    for (int i = 0; i < 20; ++i) {
      y[i] = noise(rng);
      x[i] = y[i] + 0.5 + noise(rng);  // true mean difference 0.5
    }
    const Interval ci = bootstrap_interval(x, y, mean_difference, 0.95, 1000, 100 + k);
    covered += ci.low <= 0.5 && 0.5 <= ci.high;
    if (k == 0) {
      const Interval again = bootstrap_interval(x, y, mean_difference, 0.95, 1000, 100);
      EXPECT_EQ(again.low, ci.low);
      EXPECT_EQ(again.high, ci.high);
      EXPECT_LT(ci.low, mean_difference(x, y));
      EXPECT_GT(ci.high, mean_difference(x, y));
    }
  }
  // A percentile interval at n = 20 covers a little under its level; within binomial spread of 95
  // %.
  EXPECT_GE(covered, 170) << covered << " of " << datasets;
  EXPECT_LE(covered, 199) << covered << " of " << datasets;
}

/// Cases for the reference: small exact ones, a tie, zeros, and the normal approximation.
struct Case {
  std::vector<double> x, y;
  std::string mode;  ///< SciPy's: auto, or approx where this test takes the approximation for ties
};

std::vector<Case> reference_cases() {
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> noise(0, 1);
  std::vector<Case> cases;
  for (std::size_t n : {6u, 10u, 13u, 20u, 26u, 50u, 51u, 80u}) {
    Case c;
    for (std::size_t i = 0; i < n; ++i) {
      const double base = 100 + 20 * noise(rng);
      c.x.push_back(base);
      c.y.push_back(base - 8 + 15 * noise(rng));  // Hubot faster by 8 s on average
    }
    c.mode = "auto";
    cases.push_back(c);
  }
  // Ties among |d| and zero differences: SciPy's approximation with its tie correction.
  cases.push_back({{10, 12, 15, 11, 14, 13, 9, 20, 18, 17, 16, 12},
                   {9, 10, 16, 11, 12, 10, 10, 18, 16, 14, 13, 12},
                   "approx"});
  cases.push_back({{56, 75, 42.5, 100, 60, 88, 71, 50, 47, 66, 59, 90, 81},
                   {100, 56, 75, 42.5, 61, 80, 70, 49, 60, 65, 58, 91, 70},
                   "approx"});
  return cases;
}

TEST(StatisticsReference, EveryFigureMatchesSciPy) {
  const auto cases = reference_cases();
  const std::string in =
      hubot::testing::scratch_path("hubot_stats_in_") + std::to_string(::getpid()) + ".txt";
  const std::string out =
      hubot::testing::scratch_path("hubot_stats_out_") + std::to_string(::getpid()) + ".txt";
  {
    std::ofstream f(in);
    f.precision(17);
    for (const auto& c : cases) {
      for (double v : c.x) f << v << " ";
      f << ";";
      for (double v : c.y) f << " " << v;
      f << " ; " << c.mode << "\n";
    }
  }
  const std::string cmd =
      std::string("/usr/bin/python3 ") + HUBOT_SCIPY_SCRIPT + " " + in + " " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(out);
  for (const auto& c : cases) {
    double w, p, mean, sd, median, q1, q3, rb, dz, u, pu;
    ASSERT_TRUE(f >> w >> p >> mean >> sd >> median >> q1 >> q3 >> rb >> dz >> u >> pu)
        << "SciPy gave fewer lines";
    const auto t = wilcoxon_signed_rank(c.x, c.y);
    const auto s = summarize(c.x);
    SCOPED_TRACE("n = " + std::to_string(c.x.size()) + (t.exact ? ", exact" : ", approximation"));
    EXPECT_EQ(t.exact, c.mode == "auto" && c.x.size() <= 50);
    EXPECT_DOUBLE_EQ(t.statistic, w);
    EXPECT_NEAR(t.p, p, 1e-12 + 1e-9 * p);
    EXPECT_NEAR(s.mean, mean, 1e-9);
    EXPECT_NEAR(s.sd, sd, 1e-9);
    EXPECT_NEAR(s.median, median, 1e-9);
    EXPECT_NEAR(s.q1, q1, 1e-9);
    EXPECT_NEAR(s.q3, q3, 1e-9);
    EXPECT_NEAR(t.rank_biserial, rb, 1e-12);
    EXPECT_NEAR(cohens_dz(c.x, c.y), dz, 1e-9);
    // The same samples as two independent groups.
    const auto m = mann_whitney_u(c.x, c.y);
    EXPECT_EQ(m.exact, c.x.size() <= 8 && c.mode == "auto");
    EXPECT_DOUBLE_EQ(m.u, u);
    EXPECT_NEAR(m.p, pu, 1e-12 + 1e-9 * pu);
  }
  std::remove(in.c_str());
  std::remove(out.c_str());
}

}  // namespace
}  // namespace hubot::study
