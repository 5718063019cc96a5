// The master side of the ITP link as plain C++/Eigen (no DDS, no sockets): what the
// raven_bridge component does each control cycle. It reads the Raven's absolute state
// packets, keeps an estimate of the pose the Raven is commanded to (its desired pose), and
// turns absolute targets (interpolated from where the arm is: linear on position, slerp on
// orientation) or teleoperation increments into capped ITP increments, one packet per cycle.
// Without a fresh link, a fresh command, the pedal down and the Raven pedal-down it sends
// keep-alive packets that move nothing.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "hubot/core/histogram.hpp"
#include "hubot/core/rig.hpp"
#include "hubot/raven/itp.hpp"
#include "hubot/raven/refusal.hpp"

namespace hubot::raven {

struct BridgeOptions {
  Caps caps;                       ///< most one packet may move an arm (never exceeded)
  double link_timeout_s = 0.05;    ///< no state for longer: the link is lost
  double command_timeout_s = 0.1;  ///< no command for longer: hold, surgeon disengaged
  double settle_s = 0.05;          ///< target still and reached this long: the arm is at rest
  double drift_time_s =
      0.2;  ///< at rest, the estimate follows the measured pose with this time constant
  /// Each arm's base frame in the task frame, and the envelope: a state outside it is refused.
  Rig rig = default_rig();
  /// Held (no packet moved it) and settled, a tool reported further than this from where it
  /// settled is not the Raven's own state: the link is distrusted [m].
  double held_drift_m = 0.005;
  /// How long the link stays distrusted after the last sign of another sender [s].
  double distrust_s = 2.0;
  /// Engaged, a tool reported further than this from where the packets sent it, for longer
  /// than `not_following_s`, does not follow: an alarm (the link stays: a joint limit or a
  /// clamp does it too, and the surgeon keeps the robot) [m].
  double follow_bound_m = 0.01;
  double not_following_s = 0.2;
};

/// Why the link is not trusted, though states arrive.
enum class Distrust : std::uint8_t {
  kNone,
  kTwoSenders,      ///< two interleaved sequences of states from the Raven's address
  kMovedWhileHeld,  ///< a tool reported moving while every packet held it still
};
std::string_view distrust_name(Distrust d);

/// The robot as the last state packet told it (each arm in its own base frame).
struct Measured {
  std::array<ArmPose, 2> arms;
  RunLevel level = RunLevel::kEStop;
  double time_s = -1;        ///< when it arrived (bridge clock); < 0: never
  std::uint32_t echoed = 0;  ///< the Raven's last command sequence, if it reports it (else 0)
};

class RavenCommander {
 public:
  explicit RavenCommander(const BridgeOptions& options = {});

  /// A datagram from the state port at `now_s`. True if it was a state packet and taken;
  /// otherwise it is counted under its reason.
  bool receive_state(std::span<const std::uint8_t> datagram, double now_s) noexcept;

  /// Absolute targets per arm in the task frame (nullopt: hold that arm), at `now_s`.
  void command_absolute(const std::array<std::optional<ArmPose>, 2>& targets,
                        double now_s) noexcept;
  /// Teleoperation increments per arm in the task frame (nullopt: hold that arm).
  void command_increment(const std::array<std::optional<ArmStep>, 2>& steps, double now_s) noexcept;
  /// A datagram on the state port that did not come from the Raven's address and port.
  void refuse_sender() { reject(Refusal::kNotFromRaven); }
  /// The surgeon's engage pedal (down: the robot may move).
  void set_pedal(bool down) { pedal_down_ = down; }

  /// The packet of this control cycle (call once per cycle, 1 kHz), sequence from 1.
  Packet next_packet(double now_s) noexcept;

  /// A state packet has been taken within the link timeout, and the link is trusted.
  bool link_up(double now_s) const;
  /// Why the link is distrusted at `now_s` (kNone: it is not). While it is, no state is taken
  /// and the link is down: the robot held, the arbiter fully manual.
  Distrust distrust(double now_s) const {
    return now_s < distrust_until_s_ ? distrust_ : Distrust::kNone;
  }
  /// How often the link was found distrusted (each finding, not each refused state).
  std::uint64_t distrust_findings() const { return distrust_findings_; }
  /// An arm that does not follow what was sent to it now (0 gold, 1 green; -1: both follow),
  /// and how often one was found so.
  int not_following() const { return not_following_; }
  std::uint64_t not_following_findings() const { return not_following_findings_; }
  /// The last state taken, each arm in its own base frame, as the Raven sent it.
  const Measured& measured() const { return measured_; }
  /// The same arms in the task frame.
  ArmPose measured_in_task(int arm) const {
    return o_.rig.to_task(arm, measured_.arms[static_cast<std::size_t>(arm & 1)]);
  }
  /// The pose the Raven is commanded to, as the bridge tracks it (arm frames).
  const std::array<ArmPose, 2>& estimate() const { return estimate_; }
  /// The last packet moved the robot (engaged, non-zero increments allowed).
  bool engaged() const { return engaged_; }

  std::uint64_t sent() const { return sequence_; }
  std::uint64_t states() const { return states_; }
  std::uint64_t link_losses() const { return link_losses_; }
  /// State packets that never arrived while the link was up (gaps in their sequence).
  std::uint64_t states_missed() const { return states_missed_; }
  const RefusalCounts& rejected() const { return rejected_; }
  /// Round trips of the link: command packet sent → state packet echoing its sequence.
  const Histogram& round_trips() const { return round_trips_; }

 private:
  struct ArmGoal {
    bool active = false;
    // Absolute: the segment the arm is interpolated along.
    ArmPose from, to;
    double start_s = 0, duration_s = 0;
    double moved_s = -1;    ///< when the goal last moved
    double reached_s = -1;  ///< since when the estimate has been at the goal (< 0: it is not)
  };
  ArmPose goal_at(int arm, double now_s) const;
  void resync();
  void hold_all();
  void reject(Refusal why) { rejected_.add(why); }
  /// A state behind the last taken: a second rising sequence of them is a second sender.
  void behind(std::uint32_t sequence, double now_s);
  void distrust_from(double now_s, Distrust why);
  /// Held and settled: the tools may not wander.
  void watch_held(double now_s);
  /// Engaged: the tools follow what was sent.
  void watch_following(double now_s);

  BridgeOptions o_;
  Caps inner_caps_;  ///< the caps less one quantum, so that the rounded increments stay within them
  Measured measured_;
  std::array<ArmPose, 2> estimate_;
  std::array<ArmGoal, 2> goal_;
  bool incremental_ = false;
  double last_command_s_ = -1;
  double last_packet_s_ = -1;
  double command_period_s_ = 0;
  bool pedal_down_ = false;
  bool engaged_ = false;
  bool was_up_ = false;
  bool estimate_valid_ = false;
  std::uint32_t sequence_ = 0;
  std::array<double, 1024> sent_at_{};
  std::uint32_t last_echo_ = 0;
  std::uint32_t last_state_sequence_ = 0;
  // The states behind the last taken, for telling two senders apart.
  std::uint32_t behind_sequence_ = 0;
  double behind_s_ = -1;
  int behind_rising_ = 0;
  // Held: since when, and where the tools settled (anchor_s_ < 0: not yet).
  double held_since_s_ = -1, anchor_s_ = -1;
  std::array<Eigen::Vector3d, 2> anchor_{};
  Distrust distrust_ = Distrust::kNone;
  std::array<double, 2> apart_since_s_{-1, -1};  ///< since when each arm is beyond follow_bound_m
  int not_following_ = -1;
  std::uint64_t not_following_findings_ = 0;
  double distrust_until_s_ = -1;
  std::uint64_t distrust_findings_ = 0;
  std::uint64_t states_ = 0, link_losses_ = 0, states_missed_ = 0;
  RefusalCounts rejected_;
  Histogram round_trips_;
};

}  // namespace hubot::raven
