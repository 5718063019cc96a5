#include "hubot/execution/modes.hpp"

namespace hubot::execution {

ModeMachine::ModeMachine() {
  reason_.reserve(kReasonBytes);
  say("start: fully manual until the collaborate pedal");
}

void ModeMachine::say(std::string_view why) {
  why = why.substr(0, kReasonBytes);
  if (reason_ != why) reason_.assign(why);
}

bool ModeMachine::set(Mode m, std::string_view why) {
  if (m == mode_) return false;
  mode_ = m;
  say(why);
  return true;
}

bool ModeMachine::hold(Hold cause, std::string_view why) {
  collaborating_ = false;
  hold_ = cause;
  const bool changed = mode_ != Mode::kFullyManual;
  mode_ = Mode::kFullyManual;
  say(why);
  return changed;
}

bool ModeMachine::update(const ModeInputs& in) {
  // Safety first: these win over everything, in this order, every cycle; the reason is the
  // cause as it is now.
  if (!in.robot_ok)
    return hold(Hold::kRobot, "robot state stale, invalid or link lost: robot held");
  if (!in.masters_ok)
    return hold(Hold::kMasters, !in.masters_why.empty()
                                    ? in.masters_why
                                    : "master state stale or invalid: robot held");
  if (!in.alarm.empty()) return hold(Hold::kAlarm, in.alarm);
  if (hold_ != Hold::kNone) {  // what held it is over: it says so, and stays fully manual
    hold_ = Hold::kNone;
    if (mode_ == Mode::kFullyManual)
      say("what held the robot is over: fully manual until the collaborate pedal");
  }
  if (in.takeover) {
    collaborating_ = false;
    return set(Mode::kFullyManual, "takeover pedal");
  }
  if (!collaborating_) {
    if (!in.collaborate) return false;
    if (!in.path_ok) {
      say("collaborate pedal: no guiding path loaded, staying fully manual");
      return false;
    }
    collaborating_ = true;
    if (in.automated && !in.segment_end && !in.tool_near)
      return set(Mode::kAutomated, "collaborate pedal: automated surgeme");
    const bool changed = set(Mode::kHapticGuidance, "collaborate pedal: manual surgeme");
    if (!changed) say("collaborate pedal");
    return changed;
  }
  if (!in.path_ok) {
    collaborating_ = false;
    return set(Mode::kFullyManual, "guiding path lost");
  }
  if (mode_ == Mode::kAutomated) {
    if (in.segment_end) return set(Mode::kHapticGuidance, "end of the automated segment");
    if (!in.automated) return set(Mode::kHapticGuidance, "manual surgeme");
    return false;
  }
  // HAPTIC_GUIDANCE: an automated surgeme starts only while no tool is near anything.
  if (in.automated && !in.segment_end && !in.tool_near)
    return set(Mode::kAutomated, "automated surgeme");
  return false;
}

}  // namespace hubot::execution
