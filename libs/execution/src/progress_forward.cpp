// Progress as inference: the forward algorithm over the surgemes' CHMM states, per arm.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hubot/execution/progress.hpp"

namespace hubot::execution {

namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

/// log(exp(a) + exp(b)), exact where either is −∞.
double log_add(double a, double b) {
  if (a == kNone) return b;
  if (b == kNone) return a;
  const double hi = std::max(a, b);
  return hi + std::log1p(std::exp(std::min(a, b) - hi));
}

}  // namespace

void prepare_progress_model(ProgressModel& m, std::size_t points, const ForwardOptions& o) {
  if (!(m.step_s > 0) || !std::isfinite(m.step_s))
    throw std::invalid_argument("progress model: the step is not a positive time");
  if (m.arms[0].size() != m.arms[1].size())
    throw std::invalid_argument("progress model: the arms have " +
                                std::to_string(m.arms[0].size()) + " and " +
                                std::to_string(m.arms[1].size()) + " states");
  if (m.empty()) throw std::invalid_argument("progress model: no states");
  Eigen::Matrix4d noise = Eigen::Matrix4d::Zero();
  noise.diagonal() << o.position_noise_m * o.position_noise_m,
      o.position_noise_m * o.position_noise_m, o.position_noise_m * o.position_noise_m,
      o.grasp_noise_rad * o.grasp_noise_rad;
  for (std::size_t a = 0; a < 2; ++a) {
    auto& states = m.arms[a];
    for (std::size_t j = 0; j < states.size(); ++j) {
      ProgressState& s = states[j];
      const std::string where = "progress model: " + std::string(a == 0 ? "left" : "right") +
                                " arm, state " + std::to_string(j);
      // The states tile the path in order, from its first point to its last.
      const std::size_t expected_first = j == 0 ? 0 : states[j - 1].last + 1;
      if (s.first != expected_first || s.last < s.first || s.last >= points)
        throw std::invalid_argument(where + ": spans points " + std::to_string(s.first) + ".." +
                                    std::to_string(s.last) + " (expected from " +
                                    std::to_string(expected_first) + ", within the path's " +
                                    std::to_string(points) + ")");
      if (!(s.stay >= 0 && s.stay < 1))
        throw std::invalid_argument(where + ": its stay probability is not in [0, 1)");
      if (!s.mean.allFinite() || !s.covariance.allFinite())
        throw std::invalid_argument(where + ": not finite");
      const Eigen::Matrix4d c = 0.5 * (s.covariance + s.covariance.transpose()) + noise;
      const Eigen::LLT<Eigen::Matrix4d> llt(c);
      if (llt.info() != Eigen::Success || !(o.position_noise_m > 0) || !(o.grasp_noise_rad > 0))
        throw std::invalid_argument(where + ": its covariance is not positive definite");
      const Eigen::Matrix4d l = llt.matrixL();
      s.whiten = l.triangularView<Eigen::Lower>().solve(Eigen::Matrix4d::Identity());
      s.log_norm = -l.diagonal().array().log().sum() - 2.0 * std::log(2.0 * std::numbers::pi);
      const bool end = j + 1 == states.size();  // the task's last state: it stays
      s.log_stay = end ? 0.0 : std::log(s.stay);
      s.log_leave = end ? kNone : std::log1p(-s.stay);
    }
    if (states.back().last + 1 != points)
      throw std::invalid_argument("progress model: its states end at point " +
                                  std::to_string(states.back().last) + ", the path at " +
                                  std::to_string(points - 1));
    m.log_alpha[a] = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(states.size()), kNone);
  }
}

void ForwardProgress::adopt(ProgressModel& model) noexcept {
  std::swap(m_, model);
  reset(0);
}

void ForwardProgress::place(std::size_t a, std::size_t index) noexcept {
  const auto& states = m_.arms[a];
  if (states.empty()) return;
  std::size_t j = 0;
  while (j + 1 < states.size() && states[j].last < index) ++j;
  m_.log_alpha[a].setConstant(kNone);
  m_.log_alpha[a][static_cast<Eigen::Index>(j)] = 0.0;
  map_[a] = j;
}

void ForwardProgress::reset(std::size_t index) noexcept {
  index_ = {index, index};
  next_step_s_ = -1;
  for (std::size_t a = 0; a < 2; ++a) place(a, index);
}

void ForwardProgress::advance_arm(std::size_t a, std::size_t index) noexcept {
  index_[a] = std::max(index_[a], index);
  const auto& states = m_.arms[a];
  if (states.empty()) return;
  // No belief left where the arm cannot be any more.
  auto& la = m_.log_alpha[a];
  double best = kNone;
  for (std::size_t j = 0; j < states.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    if (states[j].last < index_[a]) la[k] = kNone;
    if (la[k] > best) {
      best = la[k];
      map_[a] = j;
    }
  }
  if (best == kNone) place(a, index_[a]);
}

void ForwardProgress::forward(std::size_t a, const Eigen::Vector4d& x) noexcept {
  const auto& states = m_.arms[a];
  auto& la = m_.log_alpha[a];
  // From the last state down, so that each state's inflow is its predecessor's belief before
  // this step; then each weighed by its emission.
  for (std::size_t j = states.size(); j-- > 0;) {
    const auto k = static_cast<Eigen::Index>(j);
    const double stayed = la[k] + states[j].log_stay;
    const double came = j > 0 ? la[k - 1] + states[j - 1].log_leave : kNone;
    const double prior = log_add(stayed, came);
    la[k] = prior == kNone ? kNone
                           : prior + states[j].log_norm -
                                 0.5 * (states[j].whiten * (x - states[j].mean)).squaredNorm();
  }
  const double best = la.maxCoeff();
  if (!std::isfinite(
          best)) {  // nothing explains the tool (it cannot happen with finite input): stay
    place(a, index_[a]);
    return;
  }
  la.array() -= best;
  Eigen::Index k = 0;
  la.maxCoeff(&k);
  map_[a] = static_cast<std::size_t>(k);
}

void ForwardProgress::update(const std::array<ArmPath, 2>& paths,
                             const std::array<Eigen::Vector3d, 2>& tools,
                             const std::array<double, 2>& grasps, double now_s) noexcept {
  if (m_.empty() || !std::isfinite(now_s)) return;
  // One forward step per model step of time (the CHMMs' own sampling), not per cycle.
  const bool step = next_step_s_ < 0 || now_s >= next_step_s_;
  if (step)
    next_step_s_ =
        (next_step_s_ < 0 || now_s - next_step_s_ > m_.step_s ? now_s : next_step_s_) + m_.step_s;
  for (std::size_t a = 0; a < 2; ++a) {
    const ArmPath& p = paths[a];
    const auto& states = m_.arms[a];
    if (p.size() != states.back().last + 1 || !tools[a].allFinite() || !std::isfinite(grasps[a]))
      continue;
    if (step) forward(a, Eigen::Vector4d(tools[a].x(), tools[a].y(), tools[a].z(), grasps[a]));
    const ProgressState& s = states[map_[a]];
    if (s.last < index_[a])
      continue;  // the most likely state is behind: the arm stays (cannot be: advance_arm)
    // The index follows the belief only where the tool is: the nearest point from the index to
    // the end of the most likely state, taken if the tool is within lost_m of it (in position:
    // a jaw a few hundredths of a radian off weighs centimetres in the search distance). A
    // belief that ran on where the tool is not (a step of the surgeon's the left-to-right chain
    // cannot hold: a grasp missed and the jaw opened again, which only a state after the
    // release explains) does not take the index with it. The search is as long as the belief
    // is ahead of the index: at most the path (a few µs), where a belief ran on.
    const std::size_t i =
        windowed_nearest(p, index_[a], s.last, tools[a], grasps[a], o_.grasp_weight);
    if ((p[i].position - tools[a]).norm() <= o_.lost_m) index_[a] = i;
    // A tool the belief cannot follow (far from every point of its state) found further on.
    const std::size_t found =
        found_further(p, index_[a], tools[a], grasps[a], o_.lost_m, o_.grasp_weight);
    if (found != index_[a]) advance_arm(a, found);
  }
  // The arm behind carried through the points its tool is at; its belief goes with it.
  if (paths[0].size() != m_.arms[0].back().last + 1 || paths[1].size() != paths[0].size()) return;
  const std::size_t behind =
      carry_behind(paths, tools, grasps, index_, o_.carry_m, o_.grasp_weight);
  advance_arm(behind, index_[behind]);
}

}  // namespace hubot::execution
