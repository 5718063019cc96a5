#include "hubot/execution/progress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hubot::execution {

namespace {

/// Weighted distance between two path points, on (x, y, z, grasp).
double between(const PathPoint& a, const PathPoint& b, double w) {
  return search_distance(a, b.position, b.grasp, w);
}

}  // namespace

std::size_t window_end(const ArmPath& path, std::size_t from, const ProgressOptions& o) {
  if (path.empty()) return 0;
  const std::size_t n = path.size();
  from = std::min(from, n - 1);
  std::size_t last = std::min(n - 1, from + o.window);
  // On through the pause (if any) that holds the window's last point, to the first point after.
  const PathPoint& end = path[last];
  while (last + 1 < n && between(path[last + 1], end, o.grasp_weight) <= o.still_m) ++last;
  return std::min(n - 1, last + 1);
}

std::size_t windowed_nearest(const ArmPath& path, std::size_t from, std::size_t last,
                             const Eigen::Vector3d& tool, double grasp, double w) {
  if (path.empty()) return 0;
  from = std::min(from, path.size() - 1);
  last = std::min(last, path.size() - 1);
  if (!tool.allFinite() || !std::isfinite(grasp)) return from;
  std::size_t best = from;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = from; i <= last; ++i) {
    const double d = search_distance(path[i], tool, grasp, w);
    if (d < best_d) {  // the first of equals: no needless skipping ahead
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::size_t found_further(const ArmPath& p, std::size_t i, const Eigen::Vector3d& tool,
                          double grasp, double lost_m, double grasp_weight) noexcept {
  if (p.empty() || !tool.allFinite() || !std::isfinite(grasp)) return i;
  i = std::min(i, p.size() - 1);
  if (search_distance(p[i], tool, grasp, grasp_weight) <= lost_m) return i;
  std::size_t end = i;
  for (int boundaries = 0; end + 1 < p.size() && boundaries < 2; ++end)
    if (p[end + 1].surgeme != p[end].surgeme) ++boundaries;
  const std::size_t j = windowed_nearest(p, i, end, tool, grasp, grasp_weight);
  return search_distance(p[j], tool, grasp, grasp_weight) <= lost_m ? j : i;
}

void TaskProgress::update(const std::array<ArmPath, 2>& paths,
                          const std::array<Eigen::Vector3d, 2>& tools,
                          const std::array<double, 2>& grasps, double) noexcept {
  for (std::size_t a = 0; a < 2; ++a) {
    const ArmPath& p = paths[a];
    if (p.empty()) {
      index_[a] = 0;
      continue;
    }
    index_[a] = std::min(index_[a], p.size() - 1);
    std::size_t i = windowed_nearest(p, index_[a], window_end(p, index_[a], o_), tools[a],
                                     grasps[a], o_.grasp_weight);
    // A tool far from every point of its window (it went on where the window cannot see: after a
    // step back, past a stretch that goes away and comes back) is looked for further on, to the
    // end of the next surgeme, and taken where it is found (within lost_m).
    index_[a] = found_further(p, i, tools[a], grasps[a], o_.lost_m, o_.grasp_weight);
  }
  carry_behind(paths, tools, grasps, index_, o_.carry_m, o_.grasp_weight);
}

std::size_t carry_behind(const std::array<ArmPath, 2>& paths,
                         const std::array<Eigen::Vector3d, 2>& tools,
                         const std::array<double, 2>& grasps, std::array<std::size_t, 2>& index,
                         double carry_m, double grasp_weight) noexcept {
  const std::size_t behind = index[0] <= index[1] ? 0 : 1;
  const ArmPath& p = paths[behind];
  if (p.empty() || !tools[behind].allFinite() || !std::isfinite(grasps[behind])) return behind;
  const std::size_t goal = std::min(index[1 - behind], p.size() - 1);
  std::size_t i = std::min(index[behind], p.size() - 1);
  while (i < goal &&
         search_distance(p[i + 1], tools[behind], grasps[behind], grasp_weight) <= carry_m)
    ++i;
  index[behind] = i;
  return behind;
}

}  // namespace hubot::execution
