// What task progress costs the arbiter's 1 kHz cycle: TaskProgress::update (both arms, the
// window through pauses, the carry, a lost tool's wider search) and ForwardProgress::update
// (the forward algorithm over the CHMM states every model step, the nearest point of the most
// likely state every cycle, the carry) against the seed paper's plain windowed search of 30
// points per arm, on the same learned peg-transfer path and the same tool motion, in one run.
// Prints the median and 99th percentile of the time per update [ns] over rounds, and the ratio.
// Usage: hubot_progress_bench [--rounds N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hubot/arbiter/learned_path.hpp"
#include "hubot/learning/generator.hpp"

namespace {

using namespace hubot;
using Clock = std::chrono::steady_clock;

execution::LearnedPath learned() {
  const learning::TaskModel model = learning::learn(learning::generate_peg_transfers(6));
  execution::LearnedPath l = execution::learned_path(model, model.demonstrated);
  execution::prepare_progress_model(l.states, l.paths[0].size());
  return l;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: hubot_progress_bench [--rounds N]\n");
      return 2;
    }
  }
  execution::LearnedPath l = learned();
  const auto& path = l.paths;
  const std::size_t n = path[0].size();
  // The tools along the path at 1 kHz (20 cycles a point), as in a trial done as demonstrated.
  std::vector<std::array<Eigen::Vector3d, 2>> tools;
  std::vector<std::array<double, 2>> jaws;
  for (std::size_t i = 0; i + 1 < n; ++i)
    for (int k = 0; k < 20; ++k) {
      const double f = k / 20.0;
      std::array<Eigen::Vector3d, 2> t;
      std::array<double, 2> g{};
      for (std::size_t a = 0; a < 2; ++a) {
        t[a] = path[a][i].position + f * (path[a][i + 1].position - path[a][i].position);
        g[a] = path[a][i].grasp + f * (path[a][i + 1].grasp - path[a][i].grasp);
      }
      tools.push_back(t);
      jaws.push_back(g);
    }
  std::vector<double> ours, forward, paper;
  std::size_t sink = 0;
  for (int r = 0; r < rounds; ++r) {
    // Task progress, both arms.
    execution::TaskProgress progress;
    auto t0 = Clock::now();
    for (std::size_t c = 0; c < tools.size(); ++c) progress.update(path, tools[c], jaws[c]);
    auto t1 = Clock::now();
    ours.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                   static_cast<double>(tools.size()));
    sink += progress.task();
    // The forward algorithm, both arms (a new copy of the states each round).
    execution::ProgressModel states = l.states;
    execution::ForwardProgress inference;
    inference.adopt(states);
    t0 = Clock::now();
    for (std::size_t c = 0; c < tools.size(); ++c)
      inference.update(path, tools[c], jaws[c], 0.001 * static_cast<double>(c));
    t1 = Clock::now();
    forward.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                      static_cast<double>(tools.size()));
    sink += inference.task();
    // The paper's search: 30 points ahead, per arm.
    std::array<std::size_t, 2> at{0, 0};
    t0 = Clock::now();
    for (std::size_t c = 0; c < tools.size(); ++c)
      for (std::size_t a = 0; a < 2; ++a)
        at[a] = execution::windowed_nearest(path[a], at[a], std::min(n - 1, at[a] + 30),
                                            tools[c][a], jaws[c][a], 2.0);
    t1 = Clock::now();
    paper.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                    static_cast<double>(tools.size()));
    sink += at[0] + at[1];
  }
  std::printf(
      "progress per 1 kHz cycle, both arms, %zu-point path, %zu CHMM states, %zu cycles x %d "
      "rounds\n",
      n, l.states.arms[0].size(), tools.size(), rounds);
  std::printf("  TaskProgress::update        median %7.0f ns   max of rounds %7.0f ns\n",
              percentile(ours, 0.5), percentile(ours, 1.0));
  std::printf("  ForwardProgress::update     median %7.0f ns   max of rounds %7.0f ns\n",
              percentile(forward, 0.5), percentile(forward, 1.0));
  std::printf("  paper's search (30 points)  median %7.0f ns   max of rounds %7.0f ns\n",
              percentile(paper, 0.5), percentile(paper, 1.0));
  std::printf("  ratio to the paper's (median): windowed %.2f, forward %.2f\n",
              percentile(ours, 0.5) / percentile(paper, 0.5),
              percentile(forward, 0.5) / percentile(paper, 0.5));
  std::printf("(ended at %zu)\n", sink % 7);
  return 0;
}
