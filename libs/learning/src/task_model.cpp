// The learning pipeline.
#include "hubot/learning/task_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hubot/core/rig.hpp"
#include "hubot/learning/dtw.hpp"
#include "hubot/learning/gmr.hpp"

namespace hubot::learning {

Eigen::Vector3d anchor(int target, const SiteLandmarks& s) {
  switch (target) {
    case 2:
      return s.lm2;
    case 3:
      return s.lm3;
    case 0:
    case 1:
      return 0.5 * (s.lm2 + s.lm3);
    default:
      return Eigen::Vector3d::Zero();
  }
}

SiteLandmarks site_landmarks(const Demonstration& d) {
  SiteLandmarks s;
  s.lm2 = d.vision.middleCols(6, 3).colwise().mean().transpose();
  s.lm3 = d.vision.middleCols(9, 3).colwise().mean().transpose();
  return s;
}

void make_quaternions_continuous(Demonstration& d) {
  for (int arm = 0; arm < 2; ++arm) {
    const int c = arm * kArmDims + 3;
    for (Eigen::Index i = 1; i < d.size(); ++i)
      if (d.robot.row(i).segment<4>(c).dot(d.robot.row(i - 1).segment<4>(c)) < 0)
        d.robot.row(i).segment<4>(c) *= -1.0;
  }
}

namespace {

using Clock = std::chrono::steady_clock;

/// A surgeme's robot data with positions relative to each arm's anchor.
Eigen::MatrixXd relative(const Demonstration& d, const Segment& s, const SiteLandmarks& sites) {
  Eigen::MatrixXd x = d.robot.middleRows(s.begin, s.end - s.begin);
  for (int arm = 0; arm < 2; ++arm)
    x.middleCols(arm * kArmDims, 3).rowwise() -= anchor(s.target[arm], sites).transpose();
  return x;
}

/// The sequence whose summed DTW cost to the others is least.
std::size_t medoid(const std::vector<Eigen::MatrixXd>& xs, Eigen::Index radius) {
  std::vector<double> total(xs.size(), 0.0);
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (std::size_t j = i + 1; j < xs.size(); ++j) {
      const double c = dtw_multiscale(xs[i], xs[j], radius).cost;
      total[i] += c;
      total[j] += c;
    }
  return static_cast<std::size_t>(std::min_element(total.begin(), total.end()) - total.begin());
}

/// How far along its surgeme an arm is at step i, from 0 to 1: the projection of its
/// displacement so far on the whole displacement of the surgeme. A moved landmark moves each
/// point of a motion toward it in this proportion (halfway there, half the shift). For an arm
/// that moves less than 1 cm in the surgeme, the minimum-jerk profile of the time instead.
double progress(const Eigen::MatrixXd& path, Eigen::Index i, int arm) {
  const Eigen::Index last = path.rows() - 1;
  if (last <= 0) return 1.0;
  const auto at = [&](Eigen::Index r) -> Eigen::Vector3d {
    return path.row(r).segment<3>(arm * kArmDims).transpose();
  };
  const Eigen::Vector3d whole = at(last) - at(0);
  if (whole.squaredNorm() > 0.01 * 0.01)
    return std::clamp((at(i) - at(0)).dot(whole) / whole.squaredNorm(), 0.0, 1.0);
  const double u = static_cast<double>(i) / static_cast<double>(last);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

}  // namespace

TaskModel learn(const std::vector<Demonstration>& input, const LearnOptions& o) {
  std::vector<Demonstration> demos = input;
  for (auto& d : demos) {
    validate(d);
    make_quaternions_continuous(d);
    // One task frame: demonstrations of two rigs are in two.
    if (!d.rig.empty() && !demos[0].rig.empty() && d.rig != demos[0].rig)
      throw DataError(d.name + ": demonstrated on the rig '" + d.rig + "', and " + demos[0].name +
                      " on '" + demos[0].rig + "': their task frames differ");
  }
  // One sign for all demonstrations: the first sample of each arm near the first demo's.
  for (auto& d : demos)
    for (int arm = 0; arm < 2; ++arm) {
      const int c = arm * kArmDims + 3;
      if (d.robot.row(0).segment<4>(c).dot(demos[0].robot.row(0).segment<4>(c)) < 0)
        d.robot.middleCols(c, 4) *= -1.0;
    }
  const auto segments = segment_all(demos, o.segmentation);
  TaskModel model;
  model.options = o;
  for (const auto& d : demos)
    if (!d.rig.empty()) model.rig = d.rig;
  std::vector<SiteLandmarks> sites;
  for (const auto& d : demos) sites.push_back(site_landmarks(d));
  for (const auto& s : sites) {
    model.demonstrated.lm2 += s.lm2 / static_cast<double>(sites.size());
    model.demonstrated.lm3 += s.lm3 / static_cast<double>(sites.size());
  }
  const double rate =
      static_cast<double>(demos[0].size() - 1) / (demos[0].t(demos[0].size() - 1) - demos[0].t(0));
  for (std::size_t k = 0; k < segments[0].size(); ++k) {
    if (o.progress) o.progress(k, segments[0].size());
    const auto t0 = Clock::now();
    SurgemeModel sm;
    sm.label = segments[0][k].label;
    sm.target[0] = segments[0][k].target[0];
    sm.target[1] = segments[0][k].target[1];
    std::vector<Eigen::MatrixXd> xs;
    for (std::size_t d = 0; d < demos.size(); ++d) {
      const auto& seg = segments[d][k];
      if (seg.end - seg.begin < 4)
        throw DataError(demos[d].name + ": surgeme " + std::to_string(k + 1) + " has only " +
                        std::to_string(seg.end - seg.begin) + " samples");
      xs.push_back(relative(demos[d], seg, sites[d]));
    }
    const std::size_t ref = medoid(xs, o.dtw_radius);
    const Eigen::Index T = xs[ref].rows();
    sm.time = Eigen::VectorXd::LinSpaced(T, 0.0, static_cast<double>(T - 1) / rate);
    std::vector<Sequence> aligned;
    for (int arm = 0; arm < 2; ++arm)
      sm.start_target[arm] = k == 0 ? kNoLandmark : segments[0][k - 1].target[arm];
    sm.start_path = Eigen::MatrixXd::Zero(T, 6);
    for (std::size_t d = 0; d < xs.size(); ++d) {
      const auto r = dtw_multiscale(xs[ref], xs[d], o.dtw_radius);
      Sequence s(T, 1 + kRobotDims);
      s.col(0) = sm.time;
      s.rightCols(kRobotDims) = warp_to(r, xs[d], T);
      for (int arm = 0; arm < 2; ++arm) {
        const Eigen::Vector3d shift =
            anchor(sm.target[arm], sites[d]) - anchor(sm.start_target[arm], sites[d]);
        sm.start_path.middleCols(3 * arm, 3) +=
            (s.middleCols(1 + arm * kArmDims, 3).rowwise() + shift.transpose()) /
            static_cast<double>(xs.size());
      }
      if (o.model_stride > 1) {
        const Eigen::Index rows = (T + o.model_stride - 1) / o.model_stride;
        Sequence thin(rows, s.cols());
        for (Eigen::Index i = 0; i < rows; ++i) thin.row(i) = s.row(i * o.model_stride);
        aligned.push_back(thin);
      } else {
        aligned.push_back(s);
      }
    }
    const int max_states = std::min<int>(o.max_states, static_cast<int>(aligned[0].rows() / 2));
    const int min_states = std::min(o.min_states, max_states);
    auto sel = select_states(aligned, min_states, max_states, o.hmm);
    sm.hmm = sel.fit.model;
    sm.log_likelihood = sel.fit.log_likelihood;
    sm.em_iterations = sel.iterations;
    // GMR on time with the states as mixture components, weighted by their occupancy.
    GaussianMixture g;
    g.mean = sm.hmm.mean;
    g.covariance = sm.hmm.covariance;
    g.weights = state_occupancy(sm.hmm, aligned);
    g.weights = (g.weights.array() + 1e-12).matrix() / (g.weights.sum() + 1e-12 * g.weights.size());
    const auto reg = gmr(g, sm.time);
    sm.path = reg.mean;
    sm.grasp_variance.resize(T, 2);
    for (Eigen::Index i = 0; i < T; ++i) {
      const auto& c = reg.covariance[static_cast<std::size_t>(i)];
      std::array<Eigen::Matrix3d, 2> pc;
      for (int arm = 0; arm < 2; ++arm) {
        const int at = arm_column(arm) + ArmColumns::kPosition,
                  grasp = arm_column(arm) + ArmColumns::kGrasp;
        const Eigen::Matrix3d b = c.block<3, 3>(at, at);
        pc[static_cast<std::size_t>(arm)] = 0.5 * (b + b.transpose());
        sm.grasp_variance(i, arm) = c(grasp, grasp);
      }
      sm.position_covariance.push_back(pc);
    }
    sm.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    model.surgemes.push_back(std::move(sm));
  }
  if (o.progress) o.progress(segments[0].size(), segments[0].size());
  return model;
}

void check_guiding_path(const std::vector<GuidingPoint>& path, const Rig& rig) {
  for (std::size_t i = 0; i < path.size(); ++i)
    for (int arm = 0; arm < 2; ++arm) {
      const ArmPose p = arm_pose(path[i].x, arm);
      const std::string where = "the guiding path, surgeme " + std::to_string(path[i].surgeme) +
                                ", point " + std::to_string(i) + ", " +
                                (arm == 0 ? "left" : "right") + " arm";
      const Eigen::Vector3d& x = p.position;
      if (!rig.tool_inside(arm, x))
        throw DataError(where + ": (" + std::to_string(x.x()) + ", " + std::to_string(x.y()) +
                        ", " + std::to_string(x.z()) + ") m is outside that arm's workspace");
      if (!rig.jaw_inside(arm, p.grasp)) throw DataError(where + ": the jaw angle is out of range");
      if (i > 0 && (x - arm_pose(path[i - 1].x, arm).position).norm() > rig.path_step)
        throw DataError(where + ": a step of more than " + std::to_string(rig.path_step * 1e3) +
                        " mm from the point before");
    }
}

void check_site_landmarks(const SiteLandmarks& sites, const std::string& what, const Rig& rig) {
  for (const auto& [name, p] : {std::pair{"lm2", sites.lm2}, std::pair{"lm3", sites.lm3}})
    if (!rig.reachable(p))
      throw DataError(what + ": " + name + " (" + std::to_string(p.x()) + ", " +
                      std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                      ") m is where no tool can reach");
}

std::vector<GuidingPoint> guiding_path(const TaskModel& model, const SiteLandmarks& sites,
                                       bool blend) {
  std::vector<GuidingPoint> out;
  for (std::size_t k = 0; k < model.surgemes.size(); ++k) {
    const auto& sm = model.surgemes[k];
    for (Eigen::Index i = 0; i < sm.path.rows(); ++i) {
      GuidingPoint p;
      p.surgeme = static_cast<int>(k);
      p.label = sm.label;
      p.t = sm.time(i);
      p.x = sm.path.row(i).transpose();
      for (int arm = 0; arm < 2; ++arm) {
        // Blend from the frame the arm leaves to the frame it approaches.
        const double w = blend ? progress(sm.path, i, arm) : 1.0;
        const Eigen::Vector3d to_end =
            p.x.segment<3>(arm * kArmDims) + anchor(sm.target[arm], sites);
        const Eigen::Vector3d from_start = sm.start_path.row(i).segment<3>(3 * arm).transpose() +
                                           anchor(sm.start_target[arm], sites);
        p.x.segment<3>(arm * kArmDims) = (1.0 - w) * from_start + w * to_end;
        p.x.segment<4>(arm * kArmDims + 3).normalize();
        p.position_covariance[arm] =
            sm.position_covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(arm)];
        p.grasp_variance[arm] = sm.grasp_variance(i, arm);
      }
      out.push_back(p);
    }
  }
  return out;
}

GuidingStates guiding_states(const TaskModel& model, const std::vector<GuidingPoint>& path) {
  GuidingStates out;
  std::size_t base = 0;  // the surgeme's first point on the path
  for (std::size_t k = 0; k < model.surgemes.size(); ++k) {
    const SurgemeModel& sm = model.surgemes[k];
    const Eigen::Index rows = sm.path.rows();
    if (rows < 2 || base + static_cast<std::size_t>(rows) > path.size() || sm.hmm.states() == 0)
      throw DataError("surgeme " + std::to_string(k + 1) +
                      ": its path or CHMM does not match the guiding path");
    const double dt = sm.time(1) - sm.time(0);
    const int stride = std::max(1, model.options.model_stride);
    if (k == 0) out.step_s = stride * dt;
    const int states = sm.hmm.states();
    // Each state's point on the surgeme's path: its mean time (in order, as left to right).
    std::vector<Eigen::Index> at(static_cast<std::size_t>(states));
    for (int j = 0; j < states; ++j) {
      const Eigen::Index i = std::clamp<Eigen::Index>(
          std::lround(sm.hmm.mean[static_cast<std::size_t>(j)](0) / dt), 0, rows - 1);
      at[static_cast<std::size_t>(j)] =
          j == 0 ? i : std::max(i, at[static_cast<std::size_t>(j) - 1]);
    }
    // Expected steps in the surgeme's states but the last; the last stays for the rest.
    const double steps = std::ceil(static_cast<double>(rows) / stride);
    double before_last = 0;
    Eigen::Index first = 0;
    for (int j = 0; j < states; ++j) {
      const auto u = static_cast<std::size_t>(j);
      GuidingState g;
      g.surgeme = static_cast<int>(k);
      const bool last_state = j + 1 == states;
      // At least one point each, from halfway after the previous state's point.
      Eigen::Index last = rows - 1;
      if (!last_state)
        last = std::clamp<Eigen::Index>((at[u] + at[u + 1]) / 2, first,
                                        std::max(first, rows - 1 - (states - 1 - j)));
      g.first = base + static_cast<std::size_t>(first);
      g.last = base + static_cast<std::size_t>(last);
      if (last_state) {
        g.stay = 1.0 - 1.0 / std::max(1.0, steps - before_last);
      } else {
        g.stay = std::clamp(sm.hmm.transition(j, j), 0.0, 1.0 - 1e-6);
        before_last += 1.0 / (1.0 - g.stay);
      }
      const Eigen::VectorXd& mu = sm.hmm.mean[u];
      const Eigen::MatrixXd& sigma = sm.hmm.covariance[u];
      const GuidingPoint& here = path[base + static_cast<std::size_t>(at[u])];
      for (int arm = 0; arm < 2; ++arm) {
        const int c = arm_column(arm);
        const int cols[4] = {c + ArmColumns::kPosition, c + ArmColumns::kPosition + 1,
                             c + ArmColumns::kPosition + 2, c + ArmColumns::kGrasp};
        auto& m = g.mean[static_cast<std::size_t>(arm)];
        auto& cov = g.covariance[static_cast<std::size_t>(arm)];
        for (int r = 0; r < 4; ++r) {
          m(r) = mu(1 + cols[r]);  // the CHMM's column 0 is time
          for (int q = 0; q < 4; ++q) cov(r, q) = sigma(1 + cols[r], 1 + cols[q]);
        }
        // Anchored as the guiding path is at the state's point: the path's robot-frame point
        // less the relative one.
        for (int r = 0; r < 3; ++r) m(r) += here.x(cols[r]) - sm.path(at[u], cols[r]);
      }
      out.states.push_back(g);
      first = last + 1;
    }
    base += static_cast<std::size_t>(rows);
  }
  if (base != path.size())
    throw DataError("the guiding path has " + std::to_string(path.size()) + " points, the model " +
                    std::to_string(base));
  return out;
}

}  // namespace hubot::learning
