#include "hubot/arbiter/learned_path.hpp"

namespace hubot::execution {

std::array<ArmPath, 2> arm_paths(const std::vector<learning::GuidingPoint>& points) {
  std::array<ArmPath, 2> out;
  for (const auto& g : points)
    for (std::size_t a = 0; a < 2; ++a) {
      PathPoint p;
      const ArmPose pose = learning::arm_pose(g.x, static_cast<int>(a));
      p.t = g.t;
      p.position = pose.position;
      p.orientation = pose.orientation.normalized();
      p.grasp = pose.grasp;
      p.surgeme = static_cast<unsigned>(g.surgeme);
      p.automated = g.label == learning::Label::kAutomated;
      p.covariance = g.position_covariance[a];
      out[a].push_back(p);
    }
  return out;
}

ProgressModel progress_model(const learning::GuidingStates& states) {
  ProgressModel m;
  m.step_s = states.step_s;
  for (const auto& g : states.states)
    for (std::size_t a = 0; a < 2; ++a) {
      ProgressState s;
      s.first = g.first;
      s.last = g.last;
      s.stay = g.stay;
      s.mean = g.mean[a];
      s.covariance = g.covariance[a];
      m.arms[a].push_back(s);
    }
  return m;
}

LearnedPath learned_path(const learning::TaskModel& model, const learning::SiteLandmarks& sites) {
  const auto points = learning::guiding_path(model, sites);
  return {arm_paths(points), progress_model(learning::guiding_states(model, points))};
}

}  // namespace hubot::execution
