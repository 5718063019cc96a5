// The Raven side of the ITP link, simulated (plain C++, no sockets): what the Raven control
// software does with each datagram, a 1 kHz integration of both arms with a small first-order
// lag, and the absolute state packet it sends back (Hubot's convention). The sim_raven
// component puts it behind UDP or an in-process link.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "hubot/core/rig.hpp"
#include "hubot/raven/itp.hpp"
#include "hubot/raven/refusal.hpp"

namespace hubot::raven {

struct SimOptions {
  double lag_s = 0.005;            ///< time constant of the arms following their desired pose
  double disengage_after_s = 5.0;  ///< no packet for this long: surgeon forced disengaged
  /// The robot itself: each arm's base frame in the task frame, its workspace box in its own
  /// frame, which it clamps to, and its jaw range. The bridge checks the same rig.
  Rig rig = default_rig();
  std::array<ArmPose, 2> home;  ///< where the arms start, in the task frame (INIT ends there)
  SimOptions();
};

/// Why datagrams were not applied, counted.
struct SimCounters {
  std::uint64_t received = 0, applied = 0;
  RefusalCounts rejected;  ///< by reason
};

class SimulatedRaven {
 public:
  explicit SimulatedRaven(const SimOptions& options = {});

  /// A datagram from the master at time `now_s`.
  void receive(std::span<const std::uint8_t> datagram, double now_s) noexcept;
  /// One control cycle of `dt` seconds at time `now_s`.
  void step(double dt, double now_s) noexcept;
  /// The absolute state as sent on the state port (sequence counts up from 1).
  Packet state_packet();

  /// Emergency stop (the red button): nothing moves until released.
  void set_estop(bool on);
  RunLevel run_level() const { return level_; }
  /// Each arm's pose in its own base frame (what its state packets carry), and in the task frame.
  const std::array<ArmPose, 2>& pose() const { return pose_; }
  ArmPose pose_in_task(int arm) const {
    return o_.rig.to_task(arm, pose_[static_cast<std::size_t>(arm & 1)]);
  }
  std::array<ArmPose, 2> poses_in_task() const { return {pose_in_task(0), pose_in_task(1)}; }
  const std::array<ArmPose, 2>& desired() const { return desired_; }
  const SimCounters& counters() const { return counters_; }

 private:
  void reject(Refusal why) { counters_.rejected.add(why); }
  void clamp(int arm, ArmPose& p) const;

  SimOptions o_;
  SequenceFilter sequence_;
  std::array<ArmPose, 2> pose_, desired_;
  RunLevel level_ = RunLevel::kPedalUp;
  bool estop_ = false;
  double last_packet_s_ = -1;
  std::uint32_t state_sequence_ = 0;
  SimCounters counters_;
};

}  // namespace hubot::raven
