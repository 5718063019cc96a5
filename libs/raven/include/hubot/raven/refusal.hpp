// Why a datagram of the ITP link was refused, on either side of it, and the counts by reason:
// a closed set, counted in a fixed array, so the 1 kHz path never allocates to count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hubot/raven/itp.hpp"

namespace hubot::raven {

enum class Refusal : std::uint8_t {
  // Decoding, either side.
  kWrongSize,
  kNonFiniteQuaternion,
  // The Raven's side: its sequence rules, and the E-STOP.
  kSequence0,
  kSequenceGap,
  kDuplicate,
  kSequenceReset,
  kOutOfOrder,
  kEStop,
  // The bridge: the state packet's plausibility and sender, and the commands it is given.
  kStaleSequence,
  kBadRunLevel,
  kSequenceJump,
  kNoStateYet,
  kNotUnitQuaternion,
  kOutsideWorkspace,
  kJawOutOfRange,
  kTooFast,
  kNotFromRaven,
  kNonFiniteCommand,
  kLinkDistrusted,  ///< a state while the link is not trusted (two senders, moved while held)
  kLast = kLinkDistrusted,
};
inline constexpr std::size_t kRefusals = static_cast<std::size_t>(Refusal::kLast) + 1;

/// The names the counters carry ("rejected <name>"), in the order of the enum.
inline constexpr std::array<std::string_view, kRefusals> kRefusalNames = {
    "wrong size",
    "non-finite quaternion",
    "sequence 0",
    "sequence gap",
    "duplicate",
    "sequence reset",
    "out of order",
    "e-stop",
    "stale sequence",
    "bad run level",
    "sequence jump",
    "no state yet",
    "not a unit quaternion",
    "outside the workspace",
    "jaw out of range",
    "faster than a tool moves",
    "not from the Raven",
    "non-finite command",
    "link distrusted"};
static_assert(kRefusalNames.back() == "link distrusted", "one name per refusal, in order");

constexpr std::string_view refusal_name(Refusal r) {
  return kRefusalNames[static_cast<std::size_t>(r)];
}

constexpr Refusal refusal_of(Reject r) {
  switch (r) {
    case Reject::kSize:
      return Refusal::kWrongSize;
    case Reject::kNotFinite:
      return Refusal::kNonFiniteQuaternion;
  }
  return Refusal::kWrongSize;
}

/// A verdict other than kApply.
constexpr Refusal refusal_of(Verdict v) {
  switch (v) {
    case Verdict::kZero:
      return Refusal::kSequence0;
    case Verdict::kGap:
      return Refusal::kSequenceGap;
    case Verdict::kDuplicate:
      return Refusal::kDuplicate;
    case Verdict::kReset:
      return Refusal::kSequenceReset;
    case Verdict::kOutOfOrder:
      return Refusal::kOutOfOrder;
    case Verdict::kApply:
      break;
  }
  return Refusal::kOutOfOrder;
}
static_assert(refusal_name(refusal_of(Verdict::kGap)) == "sequence gap");
static_assert(refusal_name(refusal_of(Reject::kNotFinite)) == "non-finite quaternion");

/// What each side can refuse (the counters its component shows).
inline constexpr std::array kRavenRefusals = {
    Refusal::kWrongSize, Refusal::kNonFiniteQuaternion, Refusal::kSequence0,  Refusal::kSequenceGap,
    Refusal::kDuplicate, Refusal::kSequenceReset,       Refusal::kOutOfOrder, Refusal::kEStop};
inline constexpr std::array kBridgeRefusals = {
    Refusal::kWrongSize,        Refusal::kNonFiniteQuaternion,
    Refusal::kSequence0,        Refusal::kStaleSequence,
    Refusal::kBadRunLevel,      Refusal::kSequenceJump,
    Refusal::kNoStateYet,       Refusal::kNotUnitQuaternion,
    Refusal::kOutsideWorkspace, Refusal::kJawOutOfRange,
    Refusal::kTooFast,          Refusal::kNotFromRaven,
    Refusal::kNonFiniteCommand, Refusal::kLinkDistrusted};

/// Counts by reason.
class RefusalCounts {
 public:
  void add(Refusal r) { ++counts_[static_cast<std::size_t>(r)]; }
  std::uint64_t operator[](Refusal r) const { return counts_[static_cast<std::size_t>(r)]; }
  /// By name (tests, reports); 0 for a reason never counted or not known.
  std::uint64_t at(std::string_view name) const {
    for (std::size_t i = 0; i < kRefusals; ++i)
      if (kRefusalNames[i] == name) return counts_[i];
    return 0;
  }
  std::uint64_t total() const {
    std::uint64_t n = 0;
    for (auto c : counts_) n += c;
    return n;
  }

 private:
  std::array<std::uint64_t, kRefusals> counts_{};
};

}  // namespace hubot::raven
