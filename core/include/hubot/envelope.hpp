// The rig's envelope: where the tools, their jaws and the masters' styluses can physically be,
// and how fast a tool can move. Finite is not enough: every input is checked against it where
// it enters (the Raven bridge, the arbiter, the haptic renderer), and what falls outside is
// refused and counted, never obeyed (docs/safety.md). Defined once, here; the simulated Raven
// clamps to the same box.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace hubot {

/// An axis-aligned box [m], bounds included.
struct Box {
  std::array<double, 3> min{};
  std::array<double, 3> max{};
  bool contains(double x, double y, double z) const { return outside_axis(x, y, z) < 0; }
  /// The first axis (0 x, 1 y, 2 z) whose coordinate is outside the box, or -1 if none is.
  int outside_axis(double x, double y, double z) const {
    // One micrometre of slack: the ITP link carries positions in whole micrometres.
    constexpr double e = 1e-6;
    const double p[3] = {x, y, z};
    for (int k = 0; k < 3; ++k)
      if (!(p[k] >= min[static_cast<std::size_t>(k)] - e && p[k] <= max[static_cast<std::size_t>(k)] + e)) return k;  // NaN too
    return -1;
  }
};

struct RigEnvelope {
  /// Where a tool tip can be, in the robot frame its state and commands use [m]: the Raven II's
  /// reach, both arms alike.
  Box tool{{-0.03, -0.10, -0.20}, {0.13, 0.15, -0.015}};
  /// Jaw angle [rad].
  double jaw_min = -0.175, jaw_max = 1.571;
  /// The most a tool tip moves [m/s]; consecutive states may differ by this times their
  /// interval plus `tool_jitter` (measurement noise, quantisation).
  double tool_speed = 1.0;
  double tool_jitter = 0.002;
  /// Where a master's stylus can be around its device origin [m] (a Geomagic Touch reaches
  /// about 0.16 × 0.12 × 0.07 m; a reading beyond 0.2 m is not a Touch).
  Box master{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}};
  /// The most between two consecutive points of a guiding path [m] (its points are 20 ms apart).
  double path_step = 0.02;
  /// The most a state packet's sequence may jump forward while the link is up (at 1 kHz the
  /// link timeout of 50 ms is 50 packets): beyond it the packet is refused, not adopted.
  std::uint32_t sequence_jump = 200;

  bool tool_inside(double x, double y, double z) const { return tool.contains(x, y, z); }
  bool jaw_inside(double g) const { return g >= jaw_min - 1e-3 && g <= jaw_max + 1e-3; }  // the link carries mrad
};

/// The Raven II with two Geomagic Touch masters (the rig this project is built for).
inline const RigEnvelope& raven_ii_envelope() {
  static const RigEnvelope e;
  return e;
}

}  // namespace hubot
