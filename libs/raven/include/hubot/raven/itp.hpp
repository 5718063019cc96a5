// The Raven II teleoperation link (ITP) as plain C++/Eigen, no DDS: the 124-byte packed
// `u_struct` byte for byte, the Raven's sequence rules, the ITP ↔ arm frame mapping, and the
// step from a pose toward an absolute target under per-packet caps. The raven_bridge and
// sim_raven components are thin adapters on it. It follows the Raven II control software's own
// receive code (its network layer; not part of this repository): docs/architecture.md, "The Raven
// link".
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "hubot/core/pose.hpp"

namespace hubot::raven {

using hubot::ArmPose;  // hubot/core/pose.hpp: one pose and one step for every library
using hubot::ArmStep;

inline constexpr std::size_t kPacketSize = 124;
inline constexpr std::uint16_t kCommandPort = 36000;  ///< master → Raven
inline constexpr std::uint16_t kStatePort = 36001;    ///< Raven → master (absolute state)
inline constexpr int kGold = 0;                       ///< left arm
inline constexpr int kGreen = 1;                      ///< right arm

/// Run levels of the Raven control software (carried in surgeon_mode of the state packet).
enum class RunLevel : std::int32_t { kEStop = 0, kInit = 1, kPedalUp = 2, kPedalDown = 3 };

/// The u_struct, field for field, in wire units: positions in µm, grasp in mrad.
struct Packet {
  std::uint32_t sequence = 0;
  std::uint32_t pactyp = 0;
  std::uint32_t version = 0;
  std::array<std::int32_t, 2> delx{}, dely{}, delz{};
  std::array<double, 2> qx{}, qy{}, qz{}, qw{};
  std::array<std::int32_t, 2> buttonstate{};
  std::array<std::int32_t, 2> grasp{};
  std::int32_t surgeon_mode = 0;
  std::int32_t checksum = 0;
  bool operator==(const Packet&) const = default;
};

/// Byte offsets of the fields in the packed struct (what the tests check against the layout).
namespace offset {
inline constexpr std::size_t sequence = 0, pactyp = 4, version = 8, delx = 12, dely = 20, delz = 28,
                             qx = 36, qy = 52, qz = 68, qw = 84, buttonstate = 100, grasp = 108,
                             surgeon_mode = 116, checksum = 120;
}

/// The masters' checksum: surgeon_mode + every position increment + buttonstate + sequence,
/// in 32-bit two's-complement arithmetic (the Raven does not verify it).
std::int32_t checksum(const Packet& p);
/// The packet with its checksum filled in.
Packet sealed(Packet p);

using Bytes = std::array<std::uint8_t, kPacketSize>;
Bytes encode(const Packet& p);

/// Why a datagram was not taken.
enum class Reject { kSize, kNotFinite };  // named in refusal.hpp

struct Decoded {
  std::optional<Packet> packet;   ///< set if the datagram is a packet
  Reject reason = Reject::kSize;  ///< otherwise why not
};
/// Decodes a datagram: exactly 124 bytes, every double finite.
Decoded decode(std::span<const std::uint8_t> datagram);

/// What the Raven does with a packet's sequence number.
enum class Verdict {
  kApply,
  kZero,
  kGap,
  kDuplicate,
  kReset,
  kOutOfOrder
};  // named in refusal.hpp

/// The Raven's sequence rules (the Raven II network layer's receive code): 0 is never applied; last
/// + 1 is applied; a jump ahead advances `last` without applying; a repeat is ignored; far behind a
/// large `last` is a reset (`last` = it, not applied); anything else is out of order.
class SequenceFilter {
 public:
  Verdict accept(std::uint32_t sequence);
  std::uint32_t last() const { return last_; }

 private:
  std::uint32_t last_ = 0;
};

/// The rotation that maps a vector of the ITP frame into arm `arm`'s base frame.
const Eigen::Matrix3d& itp_to_arm(int arm);
/// An increment of the ITP frame in the arm's frame (the Raven's M·T·M⁻¹), and back.
Eigen::Vector3d to_arm(int arm, const Eigen::Vector3d& itp);
Eigen::Quaterniond to_arm(int arm, const Eigen::Quaterniond& itp);
Eigen::Vector3d to_itp(int arm, const Eigen::Vector3d& in_arm);
Eigen::Quaterniond to_itp(int arm, const Eigen::Quaterniond& in_arm);

/// Most one packet may move an arm.
struct Caps {
  double position_m = 0.003;                                   ///< 3 mm
  double rotation_rad = 5.0 * 3.14159265358979323846 / 180.0;  ///< 5°
  double grasp_rad = 0.05;
};

/// The step from `from` toward `to`: straight on position, along the slerp arc on orientation,
/// each part scaled down to its cap (never above it), reaching `to` when it is within the caps.
ArmStep step_toward(const ArmPose& from, const ArmPose& to, const Caps& caps);
/// `pose` after `step` (what the Raven does with an applied increment).
ArmPose apply(const ArmPose& pose, const ArmStep& step);

}  // namespace hubot::raven
