// The Raven side of the ITP link, simulated (plain C++, no sockets): what the Raven control
// software does with each datagram, a 1 kHz integration of both arms with a small first-order
// lag, and the absolute state packet it sends back (Hubot's convention). The sim_raven
// component puts it behind UDP or an in-process link.
#pragma once

#include "hubot/envelope.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "hubot/raven/itp.hpp"
#include "hubot/raven/refusal.hpp"

namespace hubot::raven {

struct SimOptions {
  double lag_s = 0.005;                ///< time constant of the arms following their desired pose
  double disengage_after_s = 5.0;      ///< no packet for this long: surgeon forced disengaged
  /// Cartesian box [m], arm frame, and jaw range [rad]: the rig's envelope, which the bridge checks.
  Eigen::Vector3d workspace_min{Eigen::Vector3d::Map(raven_ii_envelope().tool.min.data())};
  Eigen::Vector3d workspace_max{Eigen::Vector3d::Map(raven_ii_envelope().tool.max.data())};
  double grasp_min = raven_ii_envelope().jaw_min, grasp_max = raven_ii_envelope().jaw_max;
  std::array<ArmPose, 2> home;         ///< where the arms start (INIT ends there)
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
  const std::array<ArmPose, 2>& pose() const { return pose_; }
  const std::array<ArmPose, 2>& desired() const { return desired_; }
  const SimCounters& counters() const { return counters_; }

 private:
  void reject(Refusal why) { counters_.rejected.add(why); }
  void clamp(ArmPose& p) const;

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
