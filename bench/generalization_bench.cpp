// How well a learned path follows moved landmarks: learn from generated demonstrations, then
// for new site landmarks compare the guiding path with the generator's noiseless motion, near
// each site landmark (within 3 cm) and over the whole path; the blended anchoring against
// anchoring each surgeme on its target alone (the seed paper's way).
//
//   hubot_generalization_bench [--demos N] [--trials M]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"

using namespace hubot::learning;

namespace {

struct Errors {
  std::vector<double> near, all;
};

void measure(const std::vector<GuidingPoint>& path, const Demonstration& truth,
             const SiteLandmarks& sites, Errors& e) {
  for (const auto& p : path)
    for (int arm = 0; arm < 2; ++arm) {
      const Eigen::Vector3d x = p.x.segment<3>(arm * kArmDims);
      double best = 1e9;
      Eigen::Index at = 0;
      for (Eigen::Index i = 0; i < truth.size(); ++i) {
        const double d = (truth.tool(i, arm) - x).norm();
        if (d < best) {
          best = d;
          at = i;
        }
      }
      e.all.push_back(best);
      const Eigen::Vector3d t = truth.tool(at, arm);
      if ((t - sites.lm2).norm() < 0.03 || (t - sites.lm3).norm() < 0.03) e.near.push_back(best);
    }
}

double q(std::vector<double> v, double f) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  int n_demos = 8, trials = 10;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--demos")
      n_demos = std::atoi(argv[++i]);
    else if (std::string(argv[i]) == "--trials")
      trials = std::atoi(argv[++i]);
  }
  const std::vector<Demonstration> demos = generate_peg_transfers(n_demos);
  const TaskModel model = learn(demos);
  std::mt19937 rng(2024);
  std::normal_distribution<double> g(0.0, 0.015);  // new landmarks: 1.5 cm spread per axis
  Errors blended, target_only;
  for (int t = 0; t < trials; ++t) {
    SiteLandmarks s = model.demonstrated;
    s.lm2 += Eigen::Vector3d(g(rng), g(rng), g(rng) / 3.0);
    s.lm3 += Eigen::Vector3d(g(rng), g(rng), g(rng) / 3.0);
    const Demonstration truth = nominal_peg_transfer(s.lm2, s.lm3);
    measure(guiding_path(model, s, true), truth, s, blended);
    measure(guiding_path(model, s, false), truth, s, target_only);
  }
  std::printf(
      "learned from %d generated demonstrations; %d trials with the site landmarks moved "
      "(sigma 15 mm in x, y; 5 mm in z); distance of each path point to the noiseless "
      "motion [mm], both arms\n\n",
      n_demos, trials);
  std::printf(
      "| anchoring | near a site (< 3 cm) p50 / p95 / max | whole path p50 / p95 / max "
      "|\n|---|---|---|\n");
  for (const auto& [name, e] :
       {std::pair<const char*, const Errors&>{"blended start -> target (Hubot)", blended},
        {"target landmark only (seed paper)", target_only}})
    std::printf("| %s | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f |\n", name, 1e3 * q(e.near, 0.5),
                1e3 * q(e.near, 0.95), 1e3 * q(e.near, 1.0), 1e3 * q(e.all, 0.5),
                1e3 * q(e.all, 0.95), 1e3 * q(e.all, 1.0));
  return 0;
}
