// Messages ↔ Eigen in one place: the vectors, quaternions and poses of hubot::msg and the
// Eigen types and arm poses (hubot/pose.hpp) the libraries use, and the collaboration mode
// (hubot/mode.hpp). Header-only; include it where
// a component turns samples into library calls and back.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hubot/mode.hpp"
#include "hubot/msgs.hpp"
#include "hubot/pose.hpp"

namespace hubot {

// Each conversion of the mode is a switch over every enumerator (no default), so a value added
// to one list and not the other does not compile.
constexpr msg::CollaborationMode to_msg(Mode m) {
  switch (m) {
    case Mode::kFullyManual: return msg::MODE_FULLY_MANUAL;
    case Mode::kHapticGuidance: return msg::MODE_HAPTIC_GUIDANCE;
    case Mode::kAutomated: return msg::MODE_AUTOMATED;
  }
  return msg::MODE_FULLY_MANUAL;
}
/// nullopt for a value no enumerator has (a malformed sample).
constexpr std::optional<Mode> from_msg(msg::CollaborationMode m) {
  switch (m) {
    case msg::MODE_FULLY_MANUAL: return Mode::kFullyManual;
    case msg::MODE_HAPTIC_GUIDANCE: return Mode::kHapticGuidance;
    case msg::MODE_AUTOMATED: return Mode::kAutomated;
  }
  return std::nullopt;
}

inline Eigen::Vector3d from_msg(const msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
/// As sent (not normalised).
inline Eigen::Quaterniond from_msg(const msg::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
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
inline void to_msg(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation, msg::Pose& out) {
  to_msg(position, out.position());
  to_msg(orientation, out.orientation());
}
/// The pose part of an arm pose (the jaw goes in a field of its own).
inline void to_msg(const ArmPose& a, msg::Pose& out) { to_msg(a.position, a.orientation, out); }

}  // namespace hubot
