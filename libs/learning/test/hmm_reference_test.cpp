// Cross-check against an independent implementation: one Baum-Welch step of pomegranate
// (Debian's python3-pomegranate, installed by the test fixture) from the same initial model.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/learning/hmm.hpp"
#include "reference/json_io.hpp"

using namespace hubot::learning;

namespace {

using reference::json_matrix;
using reference::json_vector;

Eigen::MatrixXd read_matrix(const YAML::Node& n) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(n.size()), static_cast<Eigen::Index>(n[0].size()));
  for (std::size_t i = 0; i < n.size(); ++i)
    for (std::size_t j = 0; j < n[i].size(); ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = n[i][j].as<double>();
  return m;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

TEST(HmmReference, OneEmStepMatchesPomegranate) {
  // Data from a 3-state left-to-right chain in 3-D, with overlap so the posteriors are soft.
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0, 1);
  std::vector<Sequence> seqs;
  for (int s = 0; s < 4; ++s) {
    Sequence x(60, 3);
    for (int t = 0; t < 60; ++t)
      for (int c = 0; c < 3; ++c) x(t, c) = 1.5 * (t * 3 / 60) * (c + 1) + g(rng);
    seqs.push_back(x);
  }
  HmmOptions o;
  o.covariance_floor = 0;  // pomegranate adds none
  const GaussianHmm start = initialize_left_to_right(seqs, 3, o);

  const std::string in = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                         "/hubot_pomegranate_in_" + std::to_string(getpid()) + ".json";
  const std::string out = in + ".out";
  {
    std::ofstream f(in);
    f << "{\"initial\": " << json_vector(start.initial)
      << ", \"transition\": " << json_matrix(start.transition) << ", \"means\": [";
    for (int k = 0; k < 3; ++k) f << (k ? "," : "") << json_vector(start.mean[k]);
    f << "], \"covariances\": [";
    for (int k = 0; k < 3; ++k) f << (k ? "," : "") << json_matrix(start.covariance[k]);
    f << "], \"sequences\": [";
    for (std::size_t s = 0; s < seqs.size(); ++s) f << (s ? "," : "") << json_matrix(seqs[s]);
    f << "]}";
  }
  const std::string cmd =
      std::string("/usr/bin/python3 ") + HUBOT_POMEGRANATE_SCRIPT + " " + in + " " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const YAML::Node ref = YAML::LoadFile(out);

  double ll_before = 0;
  const GaussianHmm ours = em_step(start, seqs, o, &ll_before);
  // `tol` relative to the largest entry of the reference.
  auto compare = [&](const YAML::Node& r, double tol, const char* who) {
    SCOPED_TRACE(who);
    EXPECT_LT(rel(ll_before, r["log_likelihood_before"].as<double>()), tol);
    const Eigen::MatrixXd a = read_matrix(r["transition"]);
    EXPECT_LT((ours.transition - a).cwiseAbs().maxCoeff(), tol) << ours.transition << "\nvs\n" << a;
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::VectorXd mu =
          read_matrix(r["means"]).row(static_cast<Eigen::Index>(k)).transpose();
      const Eigen::MatrixXd cov = read_matrix(r["covariances"][k]);
      EXPECT_LT((ours.mean[k] - mu).cwiseAbs().maxCoeff() / mu.cwiseAbs().maxCoeff(), tol) << k;
      EXPECT_LT((ours.covariance[k] - cov).cwiseAbs().maxCoeff() / cov.cwiseAbs().maxCoeff(), tol)
          << k;
    }
  };
  // The same step written out in float64 numpy/scipy: agreement to rounding.
  compare(ref["exact"], 1e-9, "numpy/scipy float64 EM step");
  // pomegranate: the 1e-6 (its covariance summaries are raw second moments, which
  // cancel; on this data they still agree well inside it).
  compare(ref, 1e-6, "pomegranate 0.14");
  // And the new model scores the data as pomegranate's does.
  double ll_after = 0;
  for (const auto& s : seqs) ll_after += log_likelihood(ours, s);
  EXPECT_LT(rel(ll_after, ref["log_likelihood_after"].as<double>()), 1e-6);
  if (!std::getenv("HUBOT_KEEP_REFERENCE_FILES")) {  // keep them to look into a failure
    std::remove(in.c_str());
    std::remove(out.c_str());
  }
}

}  // namespace

#include "hubot/learning/gmr.hpp"

namespace {

TEST(GmrReference, MatchesRegressionOnAScikitLearnMixture) {
  // A noisy 2-D curve over time.
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0, 0.05);
  std::ostringstream data;
  data.precision(17);
  data << "[";
  for (int i = 0; i < 400; ++i) {
    const double t = 0.01 * i;
    data << (i ? "," : "") << "[" << t << "," << std::sin(t) + g(rng) << "," << 0.5 * t * t + g(rng)
         << "]";
  }
  data << "]";
  const std::string in =
      hubot::testing::scratch_path("hubot_sklearn_in_") + std::to_string(getpid()) + ".json";
  const std::string out = in + ".out";
  std::ofstream(in) << "{\"components\": 4, \"queries\": [0.0, 0.5, 1.3, 2.2, 3.9, 5.0], \"data\": "
                    << data.str() << "}";
  const std::string cmd =
      std::string("/usr/bin/python3 ") + HUBOT_SKLEARN_SCRIPT + " " + in + " " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const YAML::Node ref = YAML::LoadFile(out);
  GaussianMixture mix;
  mix.weights = read_matrix(YAML::Load("[" + YAML::Dump(ref["weights"]) + "]")).row(0).transpose();
  for (std::size_t k = 0; k < 4; ++k) {
    mix.mean.push_back(read_matrix(ref["means"]).row(static_cast<Eigen::Index>(k)).transpose());
    mix.covariance.push_back(read_matrix(ref["covariances"][k]));
  }
  Eigen::VectorXd queries(6);
  queries << 0.0, 0.5, 1.3, 2.2, 3.9, 5.0;
  const auto r = gmr(mix, queries);
  const Eigen::MatrixXd mean = read_matrix(ref["mean"]);
  EXPECT_LT((r.mean - mean).cwiseAbs().maxCoeff(), 1e-9) << r.mean << "\nvs\n" << mean;
  for (std::size_t q = 0; q < 6; ++q) {
    const Eigen::MatrixXd cov = read_matrix(ref["covariance"][q]);
    EXPECT_LT((r.covariance[q] - cov).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + cov.cwiseAbs().maxCoeff()))
        << q;
  }
  // The regression follows the curve it was fitted on.
  EXPECT_NEAR(r.mean(2, 0), std::sin(1.3), 0.1);  // four linear pieces of a sine
  EXPECT_NEAR(r.mean(3, 1), 0.5 * 2.2 * 2.2, 0.1);
  if (!std::getenv("HUBOT_KEEP_REFERENCE_FILES")) {
    std::remove(in.c_str());
    std::remove(out.c_str());
  }
}

}  // namespace
