// The rig: each arm's base frame in the task frame, and the envelope — where the tools, their
// jaws and the masters' styluses can physically be, and how fast a tool can move. Finite is not
// enough: every input is checked against it where it enters (the Raven bridge, the arbiter, the
// haptic renderer, the learner), and what falls outside is refused and counted, never obeyed
// (docs/safety.md).
//
// Frames. Each arm reports and takes positions in its own base frame (the Raven's gold and
// green arms are mounted mirrored). Hubot does all tool–tool and tool–site geometry in one task
// frame (`kTaskFrame`): the Raven bridge maps each arm's state into it and each command out of
// it, with the arm's calibrated base transform (`ArmLimits::base`). Everything above the bridge
// — states, commands, paths, landmarks, the scene — is in the task frame.
//
// One rig file per rig (launch_configs/rigs/*.yaml, docs/deployment.md), loaded by
// load_rig_file (rig_file.hpp) and named by a graph's `rig:`. `default_rig()` is the simulated
// Raven's (launch_configs/rigs/sim_raven.yaml, the same numbers), for graphs that name none.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "hubot/core/pose.hpp"

namespace hubot {

/// An axis-aligned box [m], bounds included.
struct Box {
  std::array<double, 3> min{};
  std::array<double, 3> max{};
  bool contains(double x, double y, double z) const { return outside_axis(x, y, z) < 0; }
  /// The first axis (0 x, 1 y, 2 z) whose coordinate is outside the box, or -1 if none is.
  int outside_axis(double x, double y, double z) const {
    // One micrometre of slack: the ITP link carries positions in whole micrometres.
    constexpr double e = 1e-6;
    const double p[3] = {x, y, z};
    for (int k = 0; k < 3; ++k)
      if (!(p[k] >= min[static_cast<std::size_t>(k)] - e &&
            p[k] <= max[static_cast<std::size_t>(k)] + e))
        return k;  // NaN too
    return -1;
  }
};

/// One arm: where its base frame is, where its tool can be, how far its jaw opens.
struct ArmLimits {
  std::string name;   ///< "gold" (index 0, the left arm) or "green" (1, the right)
  std::string frame;  ///< its base frame's id ("raven_gold", "raven_green")
  /// The arm's base frame in the task frame: p_task = base · p_arm (a rigid transform).
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  /// Where its tool tip can be, in its own base frame [m].
  Box workspace;
  /// Its tool's jaw angle [rad] (tools differ: some open to −40°).
  double jaw_min = -0.175, jaw_max = 1.571;
};

struct Rig {
  std::string name = "sim_raven";  ///< the rig file's `rig:`
  std::array<ArmLimits, 2> arms;   ///< 0 gold (left), 1 green (right)
  /// The most a tool tip moves [m/s]; consecutive states may differ by this times their
  /// interval plus `tool_jitter` (measurement noise, quantisation). A packet (1 ms) never
  /// moves a tool further than this allows.
  double tool_speed = 1.0;
  double tool_jitter = 0.002;
  /// Where a master's stylus can be around its device origin [m] (a Geomagic Touch reaches
  /// about 0.16 × 0.12 × 0.07 m; a reading beyond 0.2 m is not a Touch).
  Box master{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}};
  /// The most between two consecutive points of a guiding path [m] (its points are 20 ms apart).
  double path_step = 0.02;
  /// The most a state packet's sequence may jump forward while the link is up (at 1 kHz the
  /// link timeout of 50 ms is 50 packets): beyond it the packet is refused, not adopted.
  std::uint32_t sequence_jump = 200;

  /// A task-frame point in arm `arm`'s base frame, and back.
  Eigen::Vector3d to_arm(int arm, const Eigen::Vector3d& p_task) const {
    return base(arm).inverse() * p_task;
  }
  Eigen::Vector3d to_task(int arm, const Eigen::Vector3d& p_arm) const { return base(arm) * p_arm; }
  /// A pose or a step, between the arm's frame and the task frame (the step's rotation is
  /// conjugated: it is applied as `Q = dq · Q` in either frame).
  ArmPose to_arm(int arm, const ArmPose& p) const { return moved(base(arm).inverse(), p); }
  ArmPose to_task(int arm, const ArmPose& p) const { return moved(base(arm), p); }
  ArmStep to_arm(int arm, const ArmStep& s) const {
    return turned(base(arm).linear().transpose(), s);
  }
  ArmStep to_task(int arm, const ArmStep& s) const { return turned(base(arm).linear(), s); }

  /// Arm `arm`'s tool tip can be at this task-frame point (NaN: no).
  bool tool_inside(int arm, const Eigen::Vector3d& p_task) const {
    const Eigen::Vector3d a = to_arm(arm, p_task);
    return arms[static_cast<std::size_t>(arm & 1)].workspace.contains(a.x(), a.y(), a.z());
  }
  /// Either arm's tool can be there (a landmark, a site).
  bool reachable(const Eigen::Vector3d& p_task) const {
    return tool_inside(0, p_task) || tool_inside(1, p_task);
  }
  /// The task-frame axis along which the point lies outside arm `arm`'s reach, for a message
  /// that names the coordinate at fault (-1: inside; an axis is always named when outside).
  int outside_axis(int arm, const Eigen::Vector3d& p_task) const {
    if (tool_inside(arm, p_task)) return -1;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(p_task[k])) return k;
    // The arm-frame axis that is out, seen in the task frame: the task axis it lies most along.
    const Eigen::Vector3d a = to_arm(arm, p_task);
    const Box& w = arms[static_cast<std::size_t>(arm & 1)].workspace;
    const int out = w.outside_axis(a.x(), a.y(), a.z());
    Eigen::Index k = 0;
    base(arm).linear().col(out < 0 ? 0 : out).cwiseAbs().maxCoeff(&k);
    return static_cast<int>(k);
  }
  bool jaw_inside(int arm, double g) const {
    const ArmLimits& a = arms[static_cast<std::size_t>(arm & 1)];
    return g >= a.jaw_min - 1e-3 && g <= a.jaw_max + 1e-3;  // the link carries mrad
  }
  /// The most one packet may move a tool at 1 kHz [m].
  double packet_step() const { return tool_speed * 1e-3; }

 private:
  const Eigen::Isometry3d& base(int arm) const {
    return arms[static_cast<std::size_t>(arm & 1)].base;
  }
  static ArmPose moved(const Eigen::Isometry3d& t, const ArmPose& p) {
    ArmPose q = p;
    q.position = t * p.position;
    q.orientation = Eigen::Quaterniond(t.linear() * p.orientation.toRotationMatrix());
    return q;
  }
  static ArmStep turned(const Eigen::Matrix3d& r, const ArmStep& s) {
    ArmStep t = s;
    t.dp = r * s.dp;
    t.dq = Eigen::Quaterniond(r * s.dq.toRotationMatrix() * r.transpose());
    return t;
  }
};

/// The simulated Raven II (launch_configs/rigs/sim_raven.yaml): its two arms mounted mirrored,
/// as the real robot's are, their bases 29 cm apart; both reach the same region of the task
/// frame (x −0.03…0.13, y −0.10…0.15, z −0.20…−0.015 m).
inline Rig simulated_rig() {
  Rig r;
  r.name = "sim_raven";
  // Gold: task x = −arm y, task y = −arm z, task z = arm x; green: task x = arm y, task y =
  // arm z, task z = arm x. The two differ by a half turn about the arm's x axis (the Raven's
  // ITP→gold and ITP→green matrices differ by the same).
  Eigen::Matrix3d gold, green;
  gold << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  green << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  r.arms[0].name = "gold";
  r.arms[0].frame = "raven_gold";
  r.arms[0].base.linear() = gold;
  r.arms[0].base.translation() = Eigen::Vector3d(0.05, -0.12, -0.23);
  r.arms[1].name = "green";
  r.arms[1].frame = "raven_green";
  r.arms[1].base.linear() = green;
  r.arms[1].base.translation() = Eigen::Vector3d(0.05, 0.17, -0.23);
  for (auto& a : r.arms) a.workspace = Box{{0.03, -0.08, -0.27}, {0.215, 0.08, -0.02}};
  return r;
}

/// The rig of graphs that name no rig file: the simulated Raven's.
inline const Rig& default_rig() {
  static const Rig r = simulated_rig();
  return r;
}

}  // namespace hubot
