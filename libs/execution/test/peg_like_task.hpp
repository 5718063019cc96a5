// A bimanual task like the peg transfer as a guiding path, for the tests of task progress and
// of the arbiter on it (progress_test, arbiter_progress_test).
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "hubot/execution/guidance.hpp"

namespace hubot::execution::testing {

/// Site landmarks 2 (the pick) and 3 (the place) of the task [m].
inline Eigen::Vector3d task_site(int k) {
  return k == 2 ? Eigen::Vector3d(0.05, 0.06, -0.12) : Eigen::Vector3d(0.05, -0.04, -0.12);
}

/// A bimanual task like the peg transfer at 50 Hz: seven surgemes (automated, manual in turn),
/// each arm resting while the other works, grasps and releases as jaw actions in pauses of
/// 0.9 s (45 points, longer than w). As learned, the path wanders by `drift` (a GMR mean over
/// demonstrations does, most visibly where an arm rests); as done, `drift` is 0.
inline std::array<ArmPath, 2> peg_like_task(double drift) {
  struct Key {
    double t;
    Eigen::Vector3d p;
    double jaw;
  };
  const double open = 0.8, closed = 0.2;
  const Eigen::Vector3d lh(0.02, 0.09, -0.06), rh(0.02, -0.07, -0.06), s2 = task_site(2),
                                                                       s3 = task_site(3);
  const Eigen::Vector3d up(0, 0, 0.03), hand(0.05, 0.01, -0.075), gap(0, 0.005, 0);
  // Left: to the object, grasp, lift, carry, hold for the hand-over, release, away, home.
  const std::vector<Key> left = {{0, lh, open},
                                 {2.0, s2 + up, open},
                                 {3.0, s2, open},
                                 {3.9, s2, closed},
                                 {4.7, s2 + up, closed},
                                 {7.0, hand + gap, closed},
                                 {8.6, hand + gap, closed},
                                 {9.5, hand + gap, open},
                                 {10.7, hand + 6 * gap + up, open},
                                 {16.0, hand + 6 * gap + up, open},
                                 {18.0, lh, open},
                                 {18.5, lh, open}};
  // Right: rests while the left takes the object, comes to the hand-over, takes it, places it.
  const std::vector<Key> right = {{0, rh, open},
                                  {4.7, rh, open},
                                  {7.0, hand - gap, open},
                                  {7.7, hand - gap, open},
                                  {8.6, hand - gap, closed},
                                  {9.5, hand - gap, closed},
                                  {10.7, hand - 6 * gap + up, closed},
                                  {12.0, s3 + up, closed},
                                  {13.4, s3, closed},
                                  {14.3, s3, open},
                                  {15.1, s3 + up, open},
                                  {16.5, rh, open},
                                  {18.5, rh, open}};
  auto sample = [](const std::vector<Key>& k, double t) {
    std::size_t i = 1;
    while (i + 1 < k.size() && k[i].t < t) ++i;
    const double u = std::clamp((t - k[i - 1].t) / (k[i].t - k[i - 1].t), 0.0, 1.0);
    const double s = u * u * u * (10 - 15 * u + 6 * u * u);
    return Key{t, k[i - 1].p + s * (k[i].p - k[i - 1].p),
               k[i - 1].jaw + s * (k[i].jaw - k[i - 1].jaw)};
  };
  // Surgeme boundaries [s] and labels: to the object (A), grasp and lift (M), carry and come
  // (A), hand-over (M), away and to site 3 (A), place (M), home (A).
  const double bounds[] = {0, 2.0, 4.7, 7.0, 10.2, 12.0, 15.1, 18.5};
  std::array<ArmPath, 2> path;
  for (int i = 0; i <= 925; ++i) {
    const double t = i * 0.02;
    int s = 0;
    while (s < 6 && t >= bounds[s + 1]) ++s;
    for (std::size_t a = 0; a < 2; ++a) {
      const Key k = sample(a == 0 ? left : right, t);
      PathPoint p;
      p.t = t - bounds[s];
      p.surgeme = static_cast<unsigned>(s);
      p.automated = s % 2 == 0;
      p.position = k.p + drift * Eigen::Vector3d(std::sin(0.9 * t + static_cast<double>(a)),
                                                 std::cos(0.7 * t), 0);
      p.grasp = k.jaw;
      path[a].push_back(p);
    }
  }
  return path;
}

}  // namespace hubot::execution::testing
