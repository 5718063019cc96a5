// hubot trial progress: both estimators of task progress (docs/execution.md, "Task progress")
// run offline on recorded fully manual trials, side by side, against the offline alignment of
// the whole trial to the path (DTW, knowing the future). A fully manual trial is the surgeon's
// alone (no guidance, no automation), so both estimators see the same motion.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "commands.hpp"
#include "hubot/arbiter/learned_path.hpp"
#include "hubot/learning/dtw.hpp"

namespace hubot::cli {

namespace {

using namespace hubot::execution;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Per 50 Hz sample of the trial, the path point it is aligned to by DTW over (x, y, z, w·grasp)
/// of the arms given (one, or both for the task): the last point matched to it.
std::vector<std::size_t> reference(const std::array<ArmPath, 2>& path,
                                   const learning::Demonstration& d, const std::vector<int>& arms,
                                   int every, double w) {
  const auto rows = static_cast<Eigen::Index>((d.size() + every - 1) / every);
  const auto cols = static_cast<Eigen::Index>(4 * arms.size());
  Eigen::MatrixXd a(rows, cols), b(static_cast<Eigen::Index>(path[0].size()), cols);
  for (std::size_t k = 0; k < arms.size(); ++k) {
    const auto c = static_cast<Eigen::Index>(4 * k);
    const auto& arm = path[static_cast<std::size_t>(arms[k])];
    for (Eigen::Index i = 0; i < rows; ++i) {
      const ArmPose p = learning::arm_pose(d.robot.row(i * every).transpose(), arms[k]);
      a.row(i).segment<4>(c) << p.position.transpose(), w * p.grasp;
    }
    for (std::size_t j = 0; j < arm.size(); ++j)
      b.row(static_cast<Eigen::Index>(j)).segment<4>(c) << arm[j].position.transpose(),
          w * arm[j].grasp;
  }
  const auto r = learning::dtw(a, b, -1);
  std::vector<std::size_t> out(static_cast<std::size_t>(rows), 0);
  for (const auto& [i, j] : r.path)
    out[static_cast<std::size_t>(i)] =
        std::max(out[static_cast<std::size_t>(i)], static_cast<std::size_t>(j));
  return out;
}

struct Score {
  std::array<double, 2> guide_median_mm{}, guide_p95_mm{}, outside{}, lag_median_s{}, lag_p95_s{};
  double automated_late_s =
      0;  ///< summed over the automated surgemes: after the reference entered them
  double automated_early_s = 0;  ///< in an automated surgeme the reference had not reached
  double end_behind_s =
      0;  ///< the task's index at the trial's end behind the reference's [s of path]
  double ns_per_update = 0;
};

Score run(ProgressEstimator& e, const std::array<ArmPath, 2>& path,
          const learning::Demonstration& d, const std::array<std::vector<std::size_t>, 3>& ref,
          int every, double radius_m) {
  Score s;
  std::array<std::vector<double>, 2> guide, lag;
  const std::size_t last = path[0].size() - 1;
  e.reset(0);
  bool in_auto = false, ref_auto = false;
  double entered_ref = -1;
  double spent_ns = 0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    std::array<Eigen::Vector3d, 2> tools;
    std::array<double, 2> jaws;
    for (int a = 0; a < 2; ++a) {
      const ArmPose p = learning::arm_pose(d.robot.row(i).transpose(), a);
      tools[static_cast<std::size_t>(a)] = p.position;
      jaws[static_cast<std::size_t>(a)] = p.grasp;
    }
    const auto t0 = std::chrono::steady_clock::now();
    e.update(path, tools, jaws, d.t(i));
    spent_ns +=
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    const auto k = static_cast<std::size_t>(i / every);
    for (std::size_t a = 0; a < 2; ++a) {
      const std::size_t at = e.arm(a);
      guide[a].push_back((path[a][at].position - tools[a]).norm());
      // Lag where the arm moves along the path at its reference point (> 5 mm/s as demonstrated).
      const std::size_t r = std::min(ref[a][k], last);
      const std::size_t r1 = std::min(r + 1, last);
      const double dt = path[a][r1].t - path[a][r].t;
      if (dt > 0 && (path[a][r1].position - path[a][r].position).norm() / dt > 0.005)
        lag[a].push_back((static_cast<double>(r) - static_cast<double>(at)) * 0.02);
    }
    // The automated surgemes: where the task is (the arm behind) against the reference's task.
    const std::size_t task = e.task(), ref_task = std::min(ref[2][k], last);
    const bool now_auto = path[0][task].automated, now_ref = path[0][ref_task].automated;
    if (now_ref && !ref_auto) entered_ref = d.t(i);
    if (now_auto && !in_auto && entered_ref >= 0 &&
        path[0][task].surgeme == path[0][ref_task].surgeme)
      s.automated_late_s += d.t(i) - entered_ref;
    if (now_auto && path[0][task].surgeme > path[0][ref_task].surgeme)
      s.automated_early_s += d.t(i) - d.t(std::max<Eigen::Index>(0, i - 1));
    in_auto = now_auto;
    ref_auto = now_ref;
  }
  for (std::size_t a = 0; a < 2; ++a) {
    s.guide_median_mm[a] = 1e3 * quantile(guide[a], 0.5);
    s.guide_p95_mm[a] = 1e3 * quantile(guide[a], 0.95);
    s.outside[a] = static_cast<double>(std::count_if(guide[a].begin(), guide[a].end(),
                                                     [&](double g) { return g > radius_m; })) /
                   static_cast<double>(std::max<std::size_t>(1, guide[a].size()));
    for (auto& l : lag[a]) l = std::abs(l);
    s.lag_median_s[a] = quantile(lag[a], 0.5);
    s.lag_p95_s[a] = quantile(lag[a], 0.95);
  }
  s.end_behind_s =
      (static_cast<double>(std::min(ref[2].back(), last)) - static_cast<double>(e.task())) * 0.02;
  s.ns_per_update = spent_ns / static_cast<double>(std::max<Eigen::Index>(1, d.size()));
  return s;
}

}  // namespace

int trial_progress(const std::string& model_file, const std::vector<std::string>& recordings,
                   const Rig& rig) {
  learning::TaskModel model;
  try {
    model = learning::load_task_model(model_file, rig);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hubot trial progress: %s\n", e.what());
    return 2;
  }
  const ProgressOptions windowed_options;
  const ForwardOptions forward_options;
  const double radius_m = 0.005;  // the forbidden region's default radius
  const int every = 20;           // the trial at 1 kHz, its reference at 50 Hz
  std::printf("%-26s %-9s %15s %15s %13s %15s %9s %9s %6s %9s\n", "trial", "estimator",
              "guide med L/R", "guide p95 L/R", "outside L/R", "lag med L/R", "auto late", "early",
              "behind", "ns/update");
  std::array<std::vector<Score>, 2> all;
  for (const auto& file : recordings) {
    learning::Demonstration d;
    std::array<ArmPath, 2> path;
    ProgressModel states;
    try {
      d = demonstration_from_recording(file, DemoTopics{}, 1000.0, rig);
      learning::SiteLandmarks sites = learning::site_landmarks(d);
      LearnedPath learned = learned_path(model, sites);
      path = std::move(learned.paths);
      states = std::move(learned.states);
      prepare_progress_model(states, path[0].size(), forward_options);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hubot trial progress: %s: %s\n", file.c_str(), e.what());
      return 2;
    }
    const double w = windowed_options.grasp_weight;
    const std::array<std::vector<std::size_t>, 3> ref = {reference(path, d, {0}, every, w),
                                                         reference(path, d, {1}, every, w),
                                                         reference(path, d, {0, 1}, every, w)};
    TaskProgress windowed(windowed_options);
    ForwardProgress forward(forward_options);
    forward.adopt(states);
    const std::string name = std::filesystem::path(file).filename().string();
    int k = 0;
    for (ProgressEstimator* e :
         {static_cast<ProgressEstimator*>(&windowed), static_cast<ProgressEstimator*>(&forward)}) {
      const Score s = run(*e, path, d, ref, every, radius_m);
      all[static_cast<std::size_t>(k)].push_back(s);
      std::printf(
          "%-26s %-9s %6.1f / %-6.1f %6.1f / %-6.1f %5.2f / %-5.2f %6.2f / %-6.2f %9.2f %9.2f "
          "%6.2f %9.0f\n",
          name.c_str(), k == 0 ? "windowed" : "forward", s.guide_median_mm[0], s.guide_median_mm[1],
          s.guide_p95_mm[0], s.guide_p95_mm[1], s.outside[0], s.outside[1], s.lag_median_s[0],
          s.lag_median_s[1], s.automated_late_s, s.automated_early_s, s.end_behind_s,
          s.ns_per_update);
      ++k;
    }
  }
  // Medians over the trials.
  std::printf("\nmedian over %zu trials\n", recordings.size());
  for (std::size_t k = 0; k < 2; ++k) {
    auto med = [&](auto f) {
      std::vector<double> v;
      for (const auto& s : all[k]) v.push_back(f(s));
      return quantile(v, 0.5);
    };
    std::printf(
        "%-26s %-9s %6.1f / %-6.1f %6.1f / %-6.1f %5.2f / %-5.2f %6.2f / %-6.2f %9.2f %9.2f %6.2f "
        "%9.0f\n",
        "", k == 0 ? "windowed" : "forward",
        med([](const Score& s) { return s.guide_median_mm[0]; }),
        med([](const Score& s) { return s.guide_median_mm[1]; }),
        med([](const Score& s) { return s.guide_p95_mm[0]; }),
        med([](const Score& s) { return s.guide_p95_mm[1]; }),
        med([](const Score& s) { return s.outside[0]; }),
        med([](const Score& s) { return s.outside[1]; }),
        med([](const Score& s) { return s.lag_median_s[0]; }),
        med([](const Score& s) { return s.lag_median_s[1]; }),
        med([](const Score& s) { return s.automated_late_s; }),
        med([](const Score& s) { return s.automated_early_s; }),
        med([](const Score& s) { return s.end_behind_s; }),
        med([](const Score& s) { return s.ns_per_update; }));
  }
  std::printf(
      "\nguide: tool to the point its index is at [mm]; outside: share of the time beyond 5 mm (a "
      "force);\n"
      "lag: |reference - index| where the arm moves [s of path]; auto late: summed delay entering "
      "the automated\n"
      "surgemes after the reference [s]; early: time in an automated surgeme the reference had not "
      "reached [s];\n"
      "behind: the task's index at the trial's end behind the reference's [s of path]; the "
      "references: DTW of\n"
      "each arm's trial to its path (lag), of both arms' to the task's (auto late, early, "
      "behind).\n");
  return 0;
}

}  // namespace hubot::cli
