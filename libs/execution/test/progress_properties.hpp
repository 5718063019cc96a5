// The properties of task progress (never frozen while a tool moves along its path, never back,
// to the end) on a bimanual task like the peg transfer and a simulated surgeon's ways of doing
// it: scripted (one tool at a time, an arm parked, tools in reverse order, pauses longer than
// the window) and randomised. Shared by the tests of both estimators.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "hubot/execution/progress.hpp"
#include "peg_like_task.hpp"

namespace hubot::execution::testing {

/// A way of doing the task: each arm's position along its own path over time, as a fractional
/// index, non-decreasing (a surgeon who does the task, at its own pace, in its own order).
struct Behaviour {
  std::string name;
  std::function<double(std::size_t arm, double t)> index;
  double duration;
};

/// The tool at fractional index `x` of the task as done, with noise.
inline std::pair<Eigen::Vector3d, double> tool_at(const ArmPath& p, double x,
                                                  const Eigen::Vector3d& noise) {
  const std::size_t i = std::min(p.size() - 1, static_cast<std::size_t>(std::floor(x)));
  const std::size_t j = std::min(p.size() - 1, i + 1);
  const double f = x - std::floor(x);
  return {p[i].position + f * (p[j].position - p[i].position) + noise,
          p[i].grasp + f * (p[j].grasp - p[i].grasp)};
}

/// Runs a behaviour at 1 kHz through a tracker (given the tools, jaws and time [s], returns both
/// arms' indices) and checks the properties; returns what failed, empty if none.
using Tracker = std::function<std::array<std::size_t, 2>(const std::array<Eigen::Vector3d, 2>&,
                                                         const std::array<double, 2>&, double)>;

inline const std::array<ArmPath, 2>& learned() {
  static const auto p = peg_like_task(0.0025);
  return p;
}

inline const std::array<ArmPath, 2>& done() {
  static const auto p = peg_like_task(0.0);
  return p;
}

/// The tools do the task as done; the tracker follows them on the path as learned.
inline std::string check_properties(const Behaviour& b, const Tracker& track, std::uint64_t seed) {
  const std::array<ArmPath, 2>& path = learned();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.0003);
  std::array<std::size_t, 2> was{0, 0};
  std::array<double, 2> lag_s{0, 0};  // how long each tool has been off its index's point
  const std::size_t last = path[0].size() - 1;
  for (double t = 0; t <= b.duration; t += 0.001) {
    std::array<Eigen::Vector3d, 2> tools;
    std::array<double, 2> jaws;
    std::array<double, 2> truth;
    for (std::size_t a = 0; a < 2; ++a) {
      truth[a] = std::clamp(b.index(a, t), 0.0, static_cast<double>(last));
      const auto [p, g] = tool_at(done()[a], truth[a], Eigen::Vector3d(n(rng), n(rng), n(rng)));
      tools[a] = p;
      jaws[a] = g;
    }
    const std::array<std::size_t, 2> i = track(tools, jaws, t);
    for (std::size_t a = 0; a < 2; ++a) {
      const std::string arm = a == 0 ? "left" : "right";
      if (i[a] < was[a])
        return b.name + ": the " + arm + " index moved back from " + std::to_string(was[a]) +
               " to " + std::to_string(i[a]) + " at " + std::to_string(t) + " s";
      was[a] = i[a];
      // Never frozen while the tool moves along its path: the point it is at stays near the
      // tool (within 8 mm: the learned rest's drift, the noise, the carrying), and any lag
      // behind the tool lasts no longer than 0.3 s.
      const double off = (path[a][i[a]].position - tools[a]).norm();
      lag_s[a] = off > 0.008 ? lag_s[a] + 0.001 : 0.0;
      if (lag_s[a] > 0.3)
        return b.name + ": the " + arm + " index froze at " + std::to_string(i[a]) + " (" +
               std::to_string(off * 1e3) + " mm from its tool, at point " +
               std::to_string(truth[a]) + ") at " + std::to_string(t) + " s";
    }
  }
  for (std::size_t a = 0; a < 2; ++a)
    if (was[a] + 30 < last)
      return b.name + ": the " + std::string(a == 0 ? "left" : "right") + " arm ended at " +
             std::to_string(was[a]) + " of " + std::to_string(last);
  return {};
}

/// Both arms as the path goes, each stretch of motion at `pace` times its speed and the
/// arm's own pauses `stretch` times longer: the arms fall out of step with each other.
inline double warped(const ArmPath& p, double t, double pace, double stretch, double delay) {
  // Time to cover each point: pauses stretched, moving points at pace.
  double clock = delay;
  if (t < clock) return 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const bool pause = search_distance(p[i], p[i - 1].position, p[i - 1].grasp, 2.0) < 2e-4;
    const double d = 0.02 * (pause ? stretch : 1.0 / pace);
    if (t < clock + d) return static_cast<double>(i - 1) + (t - clock) / d;
    clock += d;
  }
  return static_cast<double>(p.size() - 1);
}

inline std::vector<Behaviour> behaviours(const std::array<ArmPath, 2>& path) {
  std::vector<Behaviour> out;
  const double n = static_cast<double>(path[0].size() - 1);
  out.push_back({"as demonstrated", [](std::size_t, double t) { return t / 0.02; }, 19});
  // One tool at a time: the left does its whole part, then the right.
  out.push_back({"one tool at a time",
                 [n](std::size_t a, double t) {
                   return a == 0 ? std::min(n, t / 0.02) : std::max(0.0, (t - 19) / 0.02);
                 },
                 38});
  // Tools in reverse order: the right does its part first, the left waits.
  out.push_back({"tools in reverse order",
                 [n](std::size_t a, double t) {
                   return a == 1 ? std::min(n, t / 0.02) : std::max(0.0, (t - 19) / 0.02);
                 },
                 38});
  // An arm parked at home while the other works, then its part.
  out.push_back({"the right parked at home",
                 [n](std::size_t a, double t) {
                   return a == 0 ? std::min(n, t / 0.015) : (t < 16 ? 0.0 : (t - 16) / 0.01);
                 },
                 26});
  // A pause longer than the window in the middle of the left's carry, and at its grasp.
  out.push_back({"pauses longer than the window",
                 [](std::size_t a, double t) {
                   const double x = t / 0.02;
                   if (a == 1) return x < 400 ? x : (t < 12 ? 400.0 : (t - 4) / 0.02);
                   return x < 180 ? x : t < 8.6 ? 180.0 : (t - 5) / 0.02;
                 },
                 27});
  return out;
}

inline std::vector<Behaviour> random_behaviours(const std::array<ArmPath, 2>& path, int count,
                                                std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pace(0.5, 2.0), stretch(0.2, 3.0), delay(0.0, 6.0);
  std::vector<Behaviour> out;
  for (int k = 0; k < count; ++k) {
    const std::array<double, 2> pc{pace(rng), pace(rng)}, st{stretch(rng), stretch(rng)},
        dl{delay(rng), delay(rng)};
    const ArmPath* l = &path[0];
    const ArmPath* r = &path[1];
    out.push_back(
        {"random surgeon " + std::to_string(k),
         [=](std::size_t a, double t) { return warped(a == 0 ? *l : *r, t, pc[a], st[a], dl[a]); },
         70});
  }
  return out;
}

}  // namespace hubot::execution::testing
