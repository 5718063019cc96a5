// The arbiter's tests' rig: a three-surgeme path and an ideal robot (it is where it is
// commanded), cycled at 1 kHz with the pedals as the test presses them.
#pragma once

#include <array>

#include "hubot/execution/arbiter.hpp"

namespace hubot::execution::testing {

/// Three surgemes along x, a point every millimetre, 20 ms apart: MANUAL (0–49), AUTOMATED
/// (50–149), MANUAL (150–199). The right arm runs 5 cm to the side.
inline std::array<ArmPath, 2> three_surgemes() {
  std::array<ArmPath, 2> path;
  for (std::size_t a = 0; a < 2; ++a)
    for (int i = 0; i < 200; ++i) {
      PathPoint p;
      p.surgeme = i < 50 ? 0 : i < 150 ? 1 : 2;
      p.automated = p.surgeme == 1;
      const int first = p.surgeme == 0 ? 0 : p.surgeme == 1 ? 50 : 150;
      p.t = 0.02 * (i - first);
      p.position = Eigen::Vector3d(0.001 * i, a == 0 ? 0.0 : 0.05, -0.1);
      p.grasp = 0.3;
      path[a].push_back(p);
    }
  return path;
}

/// The test path is a 20 cm line, longer than the Raven's reach along x: the tests of the
/// cycle's logic use a roomier envelope (the envelope's own tests use the Raven's).
inline ArbiterOptions roomy() {
  ArbiterOptions o;
  for (auto& arm : o.rig.arms) arm.workspace = hubot::Box{{-1, -1, -1}, {1, 1, 1}};
  return o;
}

struct Rig {
  Arbiter arbiter;
  std::array<ArmPose, 2> robot;
  std::array<MasterReading, 2> masters;
  double t = 0;
  bool robot_fresh = true, masters_fresh = true, pedals_heard = true;
  ArbiterCommand last;

  explicit Rig(const ArbiterOptions& o = roomy()) : arbiter(o) {
    arbiter.set_path(three_surgemes());
    for (std::size_t a = 0; a < 2; ++a) {
      robot[a].position = arbiter.path(static_cast<int>(a))[0].position;
      robot[a].grasp = 0.3;
    }
  }
  void cycle(bool takeover = false, bool collaborate = false, bool step_back = false) {
    if (robot_fresh) arbiter.robot(robot, true, t);
    if (masters_fresh) arbiter.masters(masters, true, t);
    if (pedals_heard) arbiter.pedals(takeover, collaborate, step_back, t);
    last = arbiter.cycle(t);
    for (std::size_t a = 0; a < 2; ++a) {  // an ideal robot
      if (last.kind == ArbiterCommand::Kind::kAbsolute && last.targets[a])
        robot[a] = *last.targets[a];
      if (last.kind == ArbiterCommand::Kind::kIncrement && last.steps[a]) {
        robot[a].position += last.steps[a]->dp;
        robot[a].grasp += last.steps[a]->dgrasp;
      }
    }
    t += 0.001;
  }
  /// The surgeon moves both masters by `d` (touch frame) per cycle for `n` cycles.
  void move_masters(const Eigen::Vector3d& d, int n) {
    for (int i = 0; i < n; ++i) {
      for (auto& m : masters) m.position += d;
      cycle();
    }
  }
};

}  // namespace hubot::execution::testing
