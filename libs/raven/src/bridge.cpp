// The master side of the ITP link: state packets in, one capped increment packet per cycle out.
#include "hubot/raven/bridge.hpp"

#include <algorithm>
#include <cmath>

#include "hubot/core/realtime.hpp"

namespace hubot::raven {

namespace {

bool differs(const ArmPose& a, const ArmPose& b) {
  return (a.position - b.position).norm() > 1e-6 ||
         a.orientation.angularDistance(b.orientation) > 1e-5 || std::abs(a.grasp - b.grasp) > 1e-5;
}

}  // namespace

RavenCommander::RavenCommander(const BridgeOptions& o) : o_(o), inner_caps_(o.caps) {
  // Rounding to whole µm moves each axis by at most 0.5 µm (0.87 µm in all), and the grasp by
  // at most 0.5 mrad: one quantum less keeps the sent integers within the caps.
  inner_caps_.position_m = std::max(0.0, o.caps.position_m - 1e-6);
  inner_caps_.grasp_rad = std::max(0.0, o.caps.grasp_rad - 1e-3);
}

bool RavenCommander::receive_state(std::span<const std::uint8_t> datagram, double now_s) noexcept {
  const Decoded d = decode(datagram);
  if (!d.packet) {
    reject(refusal_of(d.reason));
    return false;
  }
  const Packet& p = *d.packet;
  if (p.sequence == 0) {
    reject(Refusal::kSequence0);
    return false;
  }
  if (distrust(now_s) != Distrust::kNone) {
    reject(Refusal::kLinkDistrusted);
    return false;
  }
  // While the link is up, a state not newer than the last is a duplicate or came late;
  // after a loss the Raven side may have restarted, so any sequence starts the count again.
  if (link_up(now_s) && p.sequence <= last_state_sequence_) {
    reject(Refusal::kStaleSequence);
    behind(p.sequence, now_s);
    return false;
  }
  if (p.surgeon_mode < 0 || p.surgeon_mode > 3) {
    reject(Refusal::kBadRunLevel);
    return false;
  }
  const bool up = link_up(now_s);
  // A jump forward beyond what the link timeout allows is not adopted: one spoofed packet
  // with a high sequence would otherwise make every real state "stale".
  if (up && p.sequence - last_state_sequence_ > o_.rig.sequence_jump) {
    reject(Refusal::kSequenceJump);
    return false;
  }
  Measured m;
  const Rig& rig = o_.rig;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    if (p.qw[a] == 0) {  // the absolute controller's "no valid state yet"
      reject(Refusal::kNoStateYet);
      return false;
    }
    const Eigen::Quaterniond q(p.qw[a], p.qx[a], p.qy[a], p.qz[a]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      reject(Refusal::kNotUnitQuaternion);
      return false;
    }
    m.arms[a].position = Eigen::Vector3d(p.delx[a], p.dely[a], p.delz[a]) * 1e-6;
    m.arms[a].orientation = q.normalized();
    m.arms[a].grasp = p.grasp[a] * 1e-3;
    // The workspace is the arm's own, in its own frame.
    const Eigen::Vector3d& x = m.arms[a].position;
    if (!rig.arms[a].workspace.contains(x.x(), x.y(), x.z())) {
      reject(Refusal::kOutsideWorkspace);
      return false;
    }
    if (!rig.jaw_inside(arm, m.arms[a].grasp)) {
      reject(Refusal::kJawOutOfRange);
      return false;
    }
    // No faster than a tool can move since the last state taken.
    if (up && (x - measured_.arms[a].position).norm() >
                  rig.tool_speed * (now_s - measured_.time_s) + rig.tool_jitter) {
      reject(Refusal::kTooFast);
      return false;
    }
  }
  m.level = static_cast<RunLevel>(p.surgeon_mode);
  m.time_s = now_s;
  m.echoed = p.version;
  if (up)
    states_missed_ +=
        p.sequence - last_state_sequence_ - 1;  // at most sequence_jump - 1: never wraps
  measured_ = m;
  last_state_sequence_ = p.sequence;
  ++states_;
  watch_held(now_s);
  watch_following(now_s);
  // Hubot's state packets echo the Raven's last command sequence in `version`.
  if (p.version != last_echo_ && p.version != 0 && p.version <= sequence_ &&
      sequence_ - p.version < sent_at_.size())
    round_trips_.add_seconds(now_s - sent_at_[p.version % sent_at_.size()]);
  last_echo_ = p.version;
  return true;
}

bool RavenCommander::link_up(double now_s) const {
  return measured_.time_s >= 0 && now_s - measured_.time_s <= o_.link_timeout_s &&
         distrust(now_s) == Distrust::kNone;
}

std::string_view distrust_name(Distrust d) {
  switch (d) {
    case Distrust::kNone:
      return "trusted";
    case Distrust::kTwoSenders:
      return "two senders of states from the Raven's address (two interleaved sequences)";
    case Distrust::kMovedWhileHeld:
      return "a tool reported moving while every packet held it still";
  }
  return "trusted";
}

void RavenCommander::distrust_from(double now_s, Distrust why) {
  if (distrust(now_s) == Distrust::kNone) ++distrust_findings_;
  distrust_ = why;
  distrust_until_s_ = now_s + o_.distrust_s;
  measured_.time_s = -1;  // the link is down at once; what comes after starts it again
  held_since_s_ = anchor_s_ = -1;
}

void RavenCommander::behind(std::uint32_t sequence, double now_s) {
  // One sender's states come in order, with a late or repeated one now and then. States
  // behind the last taken that rise among themselves, each within a few packets of the
  // last, three running: a second sequence interleaved with the one taken, so two senders.
  constexpr int kRising = 3;
  constexpr double kWithin_s = 0.005;
  const bool rising =
      behind_s_ >= 0 && now_s - behind_s_ <= kWithin_s && sequence > behind_sequence_;
  behind_rising_ = rising ? behind_rising_ + 1 : 1;
  behind_sequence_ = sequence;
  behind_s_ = now_s;
  if (behind_rising_ >= kRising) distrust_from(now_s, Distrust::kTwoSenders);
}

void RavenCommander::watch_following(double now_s) {
  int apart = -1;
  for (std::size_t a = 0; a < 2; ++a) {
    const bool beyond =
        engaged_ && estimate_valid_ &&
        (estimate_[a].position - measured_.arms[a].position).norm() > o_.follow_bound_m;
    if (!beyond) {
      apart_since_s_[a] = -1;
      continue;
    }
    if (apart_since_s_[a] < 0) apart_since_s_[a] = now_s;
    if (now_s - apart_since_s_[a] >= o_.not_following_s && apart < 0) apart = static_cast<int>(a);
  }
  if (apart >= 0 && not_following_ < 0) ++not_following_findings_;
  not_following_ = apart;
}

void RavenCommander::watch_held(double now_s) {
  // Held: the last packet moved nothing, and the Raven runs (pedal up or down: during its
  // homing it moves itself). Settled a while, its tools stay where they came to rest.
  const bool running =
      measured_.level == RunLevel::kPedalUp || measured_.level == RunLevel::kPedalDown;
  if (engaged_ || !running || last_packet_s_ < 0) {
    held_since_s_ = anchor_s_ = -1;
    return;
  }
  if (held_since_s_ < 0) held_since_s_ = now_s;
  if (anchor_s_ < 0) {
    if (now_s - held_since_s_ < 3 * o_.settle_s + o_.drift_time_s) return;  // still coming to rest
    anchor_s_ = now_s;
    for (std::size_t a = 0; a < 2; ++a) anchor_[a] = measured_.arms[a].position;
    return;
  }
  for (std::size_t a = 0; a < 2; ++a)
    if ((measured_.arms[a].position - anchor_[a]).norm() > o_.held_drift_m)
      return distrust_from(now_s, Distrust::kMovedWhileHeld);
}

void RavenCommander::hold_all() {
  for (auto& g : goal_) {
    g.active = false;
    g.reached_s = -1;
  }
}

void RavenCommander::resync() {
  estimate_ = measured_.arms;
  for (std::size_t a = 0; a < 2; ++a) {
    auto& g = goal_[a];
    g.reached_s = -1;
    if (incremental_) {
      g.to = estimate_[a];  // increments made while disengaged are not applied (a clutch)
    } else {
      g.from = estimate_[a];
      g.start_s = measured_.time_s;
    }
  }
  estimate_valid_ = true;
}

ArmPose RavenCommander::goal_at(int arm, double now_s) const {
  const ArmGoal& g = goal_[static_cast<std::size_t>(arm)];
  if (incremental_) return g.to;
  const double f =
      g.duration_s > 0 ? std::clamp((now_s - g.start_s) / g.duration_s, 0.0, 1.0) : 1.0;
  return interpolate(g.from, g.to, f);
}

void RavenCommander::command_absolute(const std::array<std::optional<ArmPose>, 2>& targets,
                                      double now_s) noexcept {
  if (incremental_) {
    incremental_ = false;
    hold_all();
  }
  const double gap = last_command_s_ >= 0 ? now_s - last_command_s_ : 0;
  command_period_s_ = std::clamp(command_period_s_ == 0 ? gap : 0.8 * command_period_s_ + 0.2 * gap,
                                 0.0, o_.command_timeout_s);
  last_command_s_ = now_s;
  for (int arm = 0; arm < 2; ++arm) {
    auto& g = goal_[static_cast<std::size_t>(arm)];
    const auto& t = targets[static_cast<std::size_t>(arm)];
    if (!t || !finite(*t)) {
      if (t) reject(Refusal::kNonFiniteCommand);
      g.active = false;
      continue;
    }
    ArmPose in_task = *t;
    in_task.orientation.normalize();
    const ArmPose target = o_.rig.to_arm(arm, in_task);
    const ArmPose from = g.active ? goal_at(arm, now_s) : estimate_[static_cast<std::size_t>(arm)];
    if (!g.active || differs(target, g.to)) g.moved_s = now_s;
    g.from = estimate_valid_ ? from : target;
    g.to = target;
    g.start_s = now_s;
    g.duration_s = command_period_s_;
    g.active = true;
  }
}

void RavenCommander::command_increment(const std::array<std::optional<ArmStep>, 2>& steps,
                                       double now_s) noexcept {
  if (!incremental_) {
    incremental_ = true;
    hold_all();
  }
  last_command_s_ = now_s;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    auto& g = goal_[a];
    const auto& s = steps[a];
    if (!s || !finite(*s)) {
      if (s) reject(Refusal::kNonFiniteCommand);
      g.active = false;
      continue;
    }
    if (!g.active) {
      g.to = estimate_[a];
      g.moved_s = now_s;
      g.active = true;
    }
    ArmStep in_task = *s;
    in_task.dq.normalize();
    const ArmStep step = o_.rig.to_arm(arm, in_task);
    const ArmPose before = g.to;
    g.to = apply(g.to, step);
    // The goal never leads the arm by more than a few packets' worth: a burst of master
    // motion is not stored up to be played out later.
    const double lead_max = 5 * o_.caps.position_m;
    const Eigen::Vector3d lead = g.to.position - estimate_[a].position;
    if (lead.norm() > lead_max)
      g.to.position = estimate_[a].position + lead * (lead_max / lead.norm());
    if (differs(before, g.to)) g.moved_s = now_s;
  }
}

Packet RavenCommander::next_packet(double now_s) noexcept {
  const RealtimeSection section("raven commander");
  const double dt = last_packet_s_ >= 0 ? now_s - last_packet_s_ : 0;
  last_packet_s_ = now_s;
  Packet p;
  p.sequence = ++sequence_;
  sent_at_[p.sequence % sent_at_.size()] = now_s;
  for (std::size_t a = 0; a < 2; ++a) p.qw[a] = 1.0;  // no rotation
  const bool up = link_up(now_s);
  if (was_up_ && !up) ++link_losses_;
  was_up_ = up;
  engaged_ = false;
  if (!up) {
    // Keep-alive: nothing moves, the surgeon is disengaged. When the link is back the
    // estimate starts again from the measured pose.
    estimate_valid_ = false;
    hold_all();
    return sealed(p);
  }
  if (!estimate_valid_) resync();
  const bool fresh = last_command_s_ >= 0 && now_s - last_command_s_ <= o_.command_timeout_s;
  if (!fresh) hold_all();
  const RunLevel level = measured_.level;
  const bool want =
      fresh && pedal_down_ && (level == RunLevel::kPedalUp || level == RunLevel::kPedalDown);
  p.surgeon_mode = want ? 1 : 0;
  if (!want || level != RunLevel::kPedalDown) {
    // Not moving: the Raven's desired pose is where the arm is (pedal-up is a clutch).
    resync();
    return sealed(p);
  }
  engaged_ = true;
  const double drift = o_.drift_time_s > 0 ? std::min(1.0, dt / o_.drift_time_s) : 1.0;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    const ArmGoal& g = goal_[a];
    if (!g.active) continue;
    ArmPose& e = estimate_[a];
    const ArmPose goal = goal_at(arm, now_s);
    if (g.moved_s >= 0 && now_s - g.moved_s > o_.settle_s && g.reached_s >= 0 &&
        now_s - g.reached_s > o_.settle_s) {
      // At rest (the target still, the estimate on it for a while, so the arm has caught up
      // with its desired pose): what is left between the estimate and the measurement is a
      // packet the Raven did not apply, or a clamp, and the estimate follows the measurement.
      e = interpolate(e, measured_.arms[a], drift);
    }
    const ArmStep s = step_toward(e, goal, inner_caps_);
    const Eigen::Vector3d dp_itp = to_itp(arm, s.dp);
    const Eigen::Quaterniond dq_itp = to_itp(arm, s.dq);
    p.delx[a] = static_cast<std::int32_t>(std::lround(dp_itp.x() * 1e6));
    p.dely[a] = static_cast<std::int32_t>(std::lround(dp_itp.y() * 1e6));
    p.delz[a] = static_cast<std::int32_t>(std::lround(dp_itp.z() * 1e6));
    p.qx[a] = dq_itp.x();
    p.qy[a] = dq_itp.y();
    p.qz[a] = dq_itp.z();
    p.qw[a] = dq_itp.w();
    p.grasp[a] = static_cast<std::int32_t>(std::lround(s.dgrasp * 1e3));
    // The estimate moves by exactly what the Raven will do with these numbers.
    ArmStep sent;
    sent.dp = to_arm(arm, Eigen::Vector3d(p.delx[a], p.dely[a], p.delz[a]) * 1e-6);
    sent.dq = to_arm(arm, dq_itp);
    sent.dgrasp = p.grasp[a] * 1e-3;
    e = apply(e, sent);
    ArmGoal& gm = goal_[a];
    const bool on_goal = (e.position - goal.position).norm() < 2e-6 &&
                         e.orientation.angularDistance(goal.orientation) < 1e-4 &&
                         std::abs(e.grasp - goal.grasp) < 1e-3;
    if (!on_goal)
      gm.reached_s = -1;
    else if (gm.reached_s < 0)
      gm.reached_s = now_s;
  }
  return sealed(p);
}

}  // namespace hubot::raven
