// The collaboration mode, in one vocabulary for every layer: the enum, its names (as logged and
// as shown to the surgeon) and its colours (the overlay's band, the scene's text, the docs).
#pragma once

#include <cstdint>

namespace hubot {

enum class Mode { kFullyManual, kHapticGuidance, kAutomated };

/// "FULLY_MANUAL", "HAPTIC_GUIDANCE", "AUTOMATED": as logged and recorded.
constexpr const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kFullyManual:
      return "FULLY_MANUAL";
    case Mode::kHapticGuidance:
      return "HAPTIC_GUIDANCE";
    case Mode::kAutomated:
      return "AUTOMATED";
  }
  return "?";
}

/// "FULLY MANUAL", "HAPTIC GUIDANCE", "AUTOMATED": as the surgeon reads it.
constexpr const char* mode_label(Mode m) {
  switch (m) {
    case Mode::kFullyManual:
      return "FULLY MANUAL";
    case Mode::kHapticGuidance:
      return "HAPTIC GUIDANCE";
    case Mode::kAutomated:
      return "AUTOMATED";
  }
  return "?";
}
/// What is shown when no arbiter is heard: never a mode.
inline constexpr const char* kNoArbiterLabel = "NO ARBITER";

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// The mode's colour: grey, the surgeon alone; orange, guided; green, the robot moves.
constexpr Rgb mode_colour(Mode m) {
  switch (m) {
    case Mode::kFullyManual:
      return {150, 150, 150};
    case Mode::kHapticGuidance:
      return {255, 140, 0};
    case Mode::kAutomated:
      return {0, 180, 60};
  }
  return {0, 0, 0};
}
/// No arbiter heard: dark grey.
inline constexpr Rgb kNoArbiterColour{60, 60, 60};

}  // namespace hubot
