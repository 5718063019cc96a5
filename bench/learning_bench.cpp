// Learning-phase benchmark: DTW (3000 x 3000, 16-D), Baum-Welch per iteration, the whole
// pipeline on 10 demonstrations x 60 s x 50 Hz, and the same EM run with pomegranate side by
// side (through its Python API, timed inside Python around fit()).
//
//   hubot_learning_bench [--repeat N] [--pipeline-only]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "hubot/learning/dtw.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/learning/hmm.hpp"
#include "hubot/learning/task_model.hpp"
#include "reference/json_io.hpp"

using hubot::learning::reference::json_matrix;
using hubot::learning::reference::json_vector;

using namespace hubot::learning;
using Clock = std::chrono::steady_clock;

namespace {

template <class F>
double median_seconds(int repeat, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  setvbuf(stdout, nullptr, _IOLBF, 0);
  int repeat = 3;
  bool pipeline_only = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--repeat" && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (std::string(argv[i]) == "--pipeline-only")
      pipeline_only = true;
  }

  std::printf("learning benchmark, median of %d runs, one thread\n\n", repeat);
  PegTransferOptions o;
  if (!pipeline_only) {
    // DTW on two 60 s demonstrations' robot data (16-D), cut to 3000 samples each.
    o.duration_scale = 4.5;
    o.seed = 1;
    Eigen::MatrixXd a = generate_peg_transfer(o).measured.robot;
    o.seed = 2;
    Eigen::MatrixXd b = generate_peg_transfer(o).measured.robot;
    a.conservativeResize(std::min<Eigen::Index>(3000, a.rows()), Eigen::NoChange);
    b.conservativeResize(std::min<Eigen::Index>(3000, b.rows()), Eigen::NoChange);
    double exact_cost = 0, fast_cost = 0;
    const double t_exact = median_seconds(repeat, [&] { exact_cost = dtw(a, b).cost; });
    const double t_fast =
        median_seconds(repeat, [&] { fast_cost = dtw_multiscale(a, b, 10).cost; });
    std::printf(
        "DTW %ld x %ld, 16-D: exact %.3f s, multiscale (radius 10) %.3f s (%.1fx faster), "
        "cost ratio %.4f\n",
        static_cast<long>(a.rows()), static_cast<long>(b.rows()), t_exact, t_fast, t_exact / t_fast,
        fast_cost / exact_cost);

    // Baum-Welch: 10 sequences x 300 samples, 17-D (time + 16-D), 6 states. A little noise on
    // every column, so that no dimension is constant (the comparison runs without a floor).
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 1e-3);
    std::vector<Sequence> seqs;
    for (int s = 0; s < 10; ++s) {
      o.seed = 10 + static_cast<std::uint64_t>(s);
      o.duration_scale = 1.0;
      const auto d = generate_peg_transfer(o).measured;
      Sequence x(300, 17);
      for (Eigen::Index t = 0; t < 300; ++t) {
        x(t, 0) = static_cast<double>(t) / 50.0;
        x.row(t).tail(16) = d.robot.row(t);
        for (Eigen::Index c = 1; c < 17; ++c) x(t, c) += noise(rng);
      }
      seqs.push_back(x);
    }
    HmmOptions ho;
    ho.tolerance = 0;
    ho.max_iterations = 10;
    const GaussianHmm start = initialize_left_to_right(seqs, 6, ho);
    HmmFit fit;
    const double t_em = median_seconds(repeat, [&] { fit = baum_welch(start, seqs, ho); });
    std::printf(
        "Baum-Welch, 10 x 300 samples, 17-D, 6 states: %.2f ms per iteration (%d iterations), "
        "log-likelihood %.3f\n",
        1e3 * t_em / fit.iterations, fit.iterations, fit.log_likelihood);

    // pomegranate: the same start, the same 10 iterations, covariance floor 0 on both sides.
    HmmOptions ho0 = ho;
    ho0.covariance_floor = 0;
    const GaussianHmm start0 = initialize_left_to_right(seqs, 6, ho0);
    // Timed like pomegranate's side: the 10 E- and M-steps, no scoring after the last.
    GaussianHmm end0;
    const double t_em0 = median_seconds(repeat, [&] {
      end0 = start0;
      for (int i = 0; i < ho0.max_iterations; ++i) end0 = em_step(end0, seqs, ho0, nullptr);
    });
    double ll0 = 0;
    for (const auto& x : seqs) ll0 += log_likelihood(end0, x);
    const std::string in = "/tmp/hubot_bench_pom_" + std::to_string(getpid()) + ".json";
    {
      std::ofstream f(in);
      f << "{\"iterations\": " << ho0.max_iterations << ", \"repeat\": " << repeat
        << ", \"initial\": " << json_vector(start0.initial)
        << ", \"transition\": " << json_matrix(start0.transition) << ", \"means\": [";
      for (int k = 0; k < 6; ++k)
        f << (k ? "," : "") << json_vector(start0.mean[static_cast<std::size_t>(k)]);
      f << "], \"covariances\": [";
      for (int k = 0; k < 6; ++k)
        f << (k ? "," : "") << json_matrix(start0.covariance[static_cast<std::size_t>(k)]);
      f << "], \"sequences\": [";
      for (std::size_t s = 0; s < seqs.size(); ++s) f << (s ? "," : "") << json_matrix(seqs[s]);
      f << "]}";
    }
    // One thread on both sides: no BLAS threads for numpy either.
    const std::string cmd =
        std::string("OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /usr/bin/python3 ") +
        HUBOT_POMEGRANATE_SCRIPT + " " + in + " " + in +
        ".out 2>/dev/null && /usr/bin/python3 -c \"import json; r = json.load(open('" + in +
        ".out')); print(r['seconds'], r['log_likelihood_after'])\"";
    FILE* p = popen(cmd.c_str(), "r");
    double pom_seconds = 0, pom_ll = 0;
    const int got = p ? std::fscanf(p, "%lf %lf", &pom_seconds, &pom_ll) : 0;
    if (p) pclose(p);
    if (got == 2)
      std::printf(
          "same 10 EM iterations, floor 0: Hubot %.1f ms, pomegranate %.1f ms (%.1fx); "
          "log-likelihood %.6f vs %.6f (relative difference %.1e)\n",
          1e3 * t_em0, 1e3 * pom_seconds, pom_seconds / t_em0, ll0, pom_ll,
          std::abs(ll0 - pom_ll) / std::abs(pom_ll));
    else
      std::printf("pomegranate: not run (install python3-pomegranate)\n");
    std::remove(in.c_str());
    std::remove((in + ".out").c_str());
  }

  // The whole pipeline: 10 demonstrations of about 60 s at 50 Hz.
  std::vector<Demonstration> demos;
  for (int i = 0; i < 10; ++i) {
    o.seed = 100 + static_cast<std::uint64_t>(i);
    o.duration_scale = 3.6;
    demos.push_back(generate_peg_transfer(o).measured);
  }
  Eigen::Index samples = 0;
  for (const auto& d : demos) samples += d.size();
  TaskModel model;
  const double t_learn = median_seconds(repeat, [&] { model = learn(demos); });
  for (const auto& s : model.surgemes)
    std::printf("  surgeme: %ld points, %d states, %d EM iterations, %.3f s\n",
                static_cast<long>(s.path.rows()), s.hmm.states(), s.em_iterations, s.seconds);
  std::printf("pipeline, 10 demonstrations, %ld samples (%.0f s each): %.2f s for %zu surgemes\n",
              static_cast<long>(samples), static_cast<double>(samples) / 10.0 / 50.0, t_learn,
              model.surgemes.size());
  return 0;
}
