// Messages ↔ Eigen in one place: the vectors, quaternions and poses of hubot::msg and the
// Eigen types and arm poses (hubot/core/pose.hpp) the libraries use, and the collaboration mode
// (hubot/core/mode.hpp). Header-only; include it where
// a component turns samples into library calls and back.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>

#include "hubot/core/mode.hpp"
#include "hubot/core/pose.hpp"
#include "hubot/idl/msgs.hpp"

namespace hubot {

// Each conversion of the mode is a switch over every enumerator (no default), so a value added
// to one list and not the other does not compile.
constexpr msg::CollaborationMode to_msg(Mode m) {
  switch (m) {
    case Mode::kFullyManual:
      return msg::MODE_FULLY_MANUAL;
    case Mode::kHapticGuidance:
      return msg::MODE_HAPTIC_GUIDANCE;
    case Mode::kAutomated:
      return msg::MODE_AUTOMATED;
  }
  return msg::MODE_FULLY_MANUAL;
}
/// nullopt for a value no enumerator has (a malformed sample).
constexpr std::optional<Mode> from_msg(msg::CollaborationMode m) {
  switch (m) {
    case msg::MODE_FULLY_MANUAL:
      return Mode::kFullyManual;
    case msg::MODE_HAPTIC_GUIDANCE:
      return Mode::kHapticGuidance;
    case msg::MODE_AUTOMATED:
      return Mode::kAutomated;
  }
  return std::nullopt;
}

inline Eigen::Vector3d from_msg(const msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
/// As sent (not normalised).
inline Eigen::Quaterniond from_msg(const msg::Quaternion& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
/// A tool's pose and its jaw.
inline ArmPose from_msg(const msg::Pose& p, double grasp) {
  return ArmPose{from_msg(p.position()), from_msg(p.orientation()), grasp};
}

inline void to_msg(const Eigen::Vector3d& v, msg::Vector3& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}
inline void to_msg(const Eigen::Quaterniond& q, msg::Quaternion& out) {
  out.x(q.x());
  out.y(q.y());
  out.z(q.z());
  out.w(q.w());
}
inline void to_msg(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                   msg::Pose& out) {
  to_msg(position, out.position());
  to_msg(orientation, out.orientation());
}
/// The pose part of an arm pose (the jaw goes in a field of its own).
inline void to_msg(const ArmPose& a, msg::Pose& out) { to_msg(a.position, a.orientation, out); }

/// Both tools of a robot state: pose and jaw, task frame (0 left, 1 right).
inline std::array<ArmPose, 2> tools_of(const msg::RobotState& s) {
  return {from_msg(s.arms()[0].tip(), s.arms()[0].grasp()),
          from_msg(s.arms()[1].tip(), s.arms()[1].grasp())};
}
/// Both stylus tips of a master state [m], touch frame.
inline std::array<Eigen::Vector3d, 2> stylus_tips_of(const msg::MasterState& m) {
  return {from_msg(m.masters()[0].stylus().position()),
          from_msg(m.masters()[1].stylus().position())};
}

/// A guiding path point (its orientation normalised) and back.
inline PathPoint from_msg(const msg::PathPoint& q) {
  PathPoint p;
  p.t = q.t();
  p.position = from_msg(q.position());
  p.orientation = from_msg(q.orientation()).normalized();
  p.grasp = q.grasp();
  p.surgeme = q.surgeme();
  p.automated = q.label() == msg::LABEL_AUTOMATED;
  for (int i = 0; i < 9; ++i)
    p.covariance(i / 3, i % 3) = q.position_covariance()[static_cast<std::size_t>(i)];
  return p;
}
inline void to_msg(const PathPoint& p, msg::PathPoint& out) {
  out.t(p.t);
  to_msg(p.position, out.position());
  to_msg(p.orientation, out.orientation());
  out.grasp(p.grasp);
  out.surgeme(p.surgeme);
  out.label(p.automated ? msg::LABEL_AUTOMATED : msg::LABEL_MANUAL);
  for (int i = 0; i < 9; ++i)
    out.position_covariance()[static_cast<std::size_t>(i)] = p.covariance(i / 3, i % 3);
}
/// Both arms' paths of a guiding path (the learner's topic), in the task frame.
inline std::array<ArmPath, 2> paths_of(const msg::GuidingPath& g) {
  std::array<ArmPath, 2> out;
  for (std::size_t a = 0; a < 2; ++a) {
    out[a].reserve(g.arms()[a].points().size());
    for (const auto& q : g.arms()[a].points()) out[a].push_back(from_msg(q));
  }
  return out;
}

}  // namespace hubot
