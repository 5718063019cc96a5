// A guiding path's task model with fitted CHMMs, for the tests of the forward algorithm
// (arbiter_progress_forward_test, arbiter_progress_test).
#pragma once

#include <array>
#include <random>
#include <vector>

#include "hubot/execution/guidance.hpp"
#include "hubot/learning/hmm.hpp"
#include "hubot/learning/task_model.hpp"

namespace hubot::execution::testing {

/// A task model of `path` as learned: each surgeme's CHMM fitted (states by BIC) on five noisy
/// demonstrations of the path, the path as its regression, in the task frame (no landmark:
/// the anchors are zero and the guiding path is `path` itself).
inline learning::TaskModel chmm_model(const std::array<ArmPath, 2>& path) {
  learning::TaskModel m;
  m.options.model_stride = 2;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> mm(0.0, 0.0015), rad(0.0, 0.03);
  std::size_t begin = 0;
  while (begin < path[0].size()) {
    std::size_t end = begin;
    while (end < path[0].size() && path[0][end].surgeme == path[0][begin].surgeme) ++end;
    const auto rows = static_cast<Eigen::Index>(end - begin);
    learning::SurgemeModel sm;
    sm.label = path[0][begin].automated ? learning::Label::kAutomated : learning::Label::kManual;
    sm.time.resize(rows);
    sm.path = Eigen::MatrixXd::Zero(rows, learning::kRobotDims);
    sm.start_path = Eigen::MatrixXd::Zero(rows, 6);
    for (Eigen::Index i = 0; i < rows; ++i) {
      sm.time(i) = path[0][begin + static_cast<std::size_t>(i)].t;
      for (int a = 0; a < 2; ++a) {
        const PathPoint& p = path[static_cast<std::size_t>(a)][begin + static_cast<std::size_t>(i)];
        const int c = learning::arm_column(a);
        sm.path.row(i).segment<3>(c) = p.position.transpose();
        sm.path(i, c + learning::ArmColumns::kQw) = 1.0;
        sm.path(i, c + learning::ArmColumns::kGrasp) = p.grasp;
        sm.start_path.row(i).segment<3>(3 * a) = p.position.transpose();
      }
    }
    std::vector<learning::Sequence> demos;
    for (int d = 0; d < 5; ++d) {
      learning::Sequence s((rows + 1) / 2, 1 + learning::kRobotDims);
      for (Eigen::Index i = 0; i < s.rows(); ++i) {
        s(i, 0) = sm.time(2 * i);
        s.row(i).tail(learning::kRobotDims) = sm.path.row(2 * i);
        for (int a = 0; a < 2; ++a) {
          const int c = 1 + learning::arm_column(a);
          for (int k = 0; k < 3; ++k) s(i, c + k) += mm(rng);
          s(i, c + learning::ArmColumns::kGrasp) += rad(rng);
        }
      }
      demos.push_back(s);
    }
    sm.hmm = learning::select_states(demos, 2, 8).fit.model;
    sm.position_covariance.assign(static_cast<std::size_t>(rows),
                                  {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()});
    sm.grasp_variance = Eigen::MatrixXd::Zero(rows, 2);
    m.surgemes.push_back(sm);
    begin = end;
  }
  return m;
}

}  // namespace hubot::execution::testing
