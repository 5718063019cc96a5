// Named QoS profiles: what a topic needs from DDS, in the words of the graph file.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>

namespace hubot {

struct QosProfile {
  enum class Reliability { kBestEffort, kReliable };
  enum class Durability { kVolatile, kTransientLocal };
  enum class History { kKeepLast, kKeepAll };

  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  int depth = 10;
  /// Longest allowed gap between samples; zero = no deadline.
  std::chrono::nanoseconds deadline{0};
  /// At most one writer in a graph (commands to a robot).
  bool single_writer = false;

  bool operator==(const QosProfile&) const = default;
};

/// The built-in profiles:
///  - `sensor`: best effort, volatile, keep last 10 (high-rate measurements).
///  - `command`: reliable, volatile, keep last 1, deadline 100 ms, single writer.
///  - `latched`: reliable, transient local, keep last 1 (models, paths: late joiners get them).
///  - `default`: reliable, volatile, keep last 10.
const std::map<std::string, QosProfile>& builtin_qos_profiles();

/// Why a writer offering `offered` cannot serve a reader requesting `requested`
/// (DDS request-offered rules on reliability, durability and deadline); nullopt if compatible.
std::optional<std::string> qos_incompatibility(const QosProfile& offered,
                                               const QosProfile& requested);

/// One line describing a profile: "reliable, transient_local, keep_last 1, deadline 100 ms".
std::string describe(const QosProfile& q);

}  // namespace hubot
