// The three collaboration modes as a plain state machine, one update per 1 kHz cycle.
// FULLY_MANUAL: plain teleoperation; HAPTIC_GUIDANCE: teleoperation with forbidden-region
// forces; AUTOMATED: the robot follows the path. The label of the current path point decides
// between the last two; the takeover pedal, or any input that is stale, invalid or not
// finite, goes to FULLY_MANUAL at once; the collaborate pedal returns to collaboration.
#pragma once

#include <string>
#include <string_view>

#include "hubot/core/mode.hpp"

namespace hubot::execution {

using hubot::Mode;  // hubot/core/mode.hpp: one vocabulary for every layer
using hubot::mode_name;

/// What one cycle knows.
struct ModeInputs {
  bool robot_ok = false;         ///< robot state fresh and valid, link up, finite
  bool masters_ok = false;       ///< master state fresh and valid, finite
  std::string_view masters_why;  ///< not ok: what the master state says is wrong, if it says
  bool path_ok = false;          ///< a guiding path is loaded
  bool takeover = false;         ///< takeover pedal pressed (this cycle or held)
  bool collaborate = false;      ///< collaborate pedal pressed
  bool automated = false;        ///< the current path point belongs to an AUTOMATED surgeme
  bool segment_end = false;      ///< the automated segment is finished (its last point reached)
  bool tool_near = false;        ///< a tool is within the safety distance (of the other or a site)
  /// Not empty: something is wrong that is not the robot's or the masters' state (a second
  /// writer of the robot's commands): fully manual, saying this, until it is over.
  std::string_view alarm;
};

class ModeMachine {
 public:
  /// The reason is cut at this length (its room is made once: the cycle does not allocate).
  static constexpr std::size_t kReasonBytes = 255;
  ModeMachine();
  Mode mode() const { return mode_; }
  /// Why it is in this mode (published with the arbiter state): why the mode last changed, or,
  /// while a safety cause holds it fully manual, that cause as it is now (a link lost after a
  /// second writer left says so), and once none holds it, that.
  const std::string& reason() const { return reason_; }
  bool collaborating() const { return collaborating_; }
  /// One cycle; true if the mode changed.
  bool update(const ModeInputs& in);
  /// The surgeon stepped back to the previous phase: the mode follows its label again.
  void stepped_back() { say("stepped back to the previous phase"); }

 private:
  bool set(Mode m, std::string_view why);
  /// The reason is now `why` (at most kReasonBytes of it), in the room made once.
  void say(std::string_view why);
  /// What holds it fully manual, whatever else happens.
  enum class Hold { kNone, kRobot, kMasters, kAlarm };
  /// Fully manual for `cause`, saying `why` (copied only when it changes: no allocation while
  /// it lasts); true if the mode changed.
  bool hold(Hold cause, std::string_view why);

  Mode mode_ = Mode::kFullyManual;
  Hold hold_ = Hold::kNone;
  std::string reason_;
  bool collaborating_ = false;
};

}  // namespace hubot::execution
