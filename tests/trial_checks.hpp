// What a system test checks of a simulated trial: its report, and the path it was guided on.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <string>

#include "hubot/learning/task_model.hpp"
#include "recorded.hpp"

namespace {

/// Whether a trial report shows Hubot moving the tools (an AUTOMATED mode).
inline bool was_automated(const YAML::Node& report) {
  for (const auto& m : report["modes"])
    if (m["mode"].as<std::string>() == "AUTOMATED") return true;
  return false;
}

struct PathError {
  double mean = 0, worst = 0;
  std::size_t points = 0;  ///< per arm; 0: the recording holds no path of the model's length
};

/// The last guiding path of a recording against the model's path anchored on the true sites.
inline PathError path_error(const std::string& recording, const std::string& model,
                            const Eigen::Vector3d& site2, const Eigen::Vector3d& site3) {
  const auto seen = recorded_path(recording);
  const auto truth = hubot::learning::guiding_path(
      hubot::learning::load_task_model(model, hubot::default_rig()), {site2, site3});
  PathError e;
  if (seen[0].size() != truth.size() || seen[1].size() != truth.size()) return e;
  e.points = truth.size();
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    for (int a = 0; a < 2; ++a) {
      const double d = (seen[static_cast<std::size_t>(a)][i] -
                        truth[i].x.segment<3>(a * hubot::learning::kArmDims))
                           .norm();
      e.worst = std::max(e.worst, d);
      sum += d;
    }
  e.mean = sum / static_cast<double>(2 * truth.size());
  return e;
}

}  // namespace
