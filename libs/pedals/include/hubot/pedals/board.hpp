// The console's foot pedals as the devices give them: which pedal is down, debounced, from one
// or more input devices (a three-pedal USB unit and the Raven's engage pedal may be two). Plain
// C++: the pedals component and `hubot pedals test` feed it what they read (evdev.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hubot::pedals {

enum Pedal : std::size_t { kTakeover, kCollaborate, kStepBack, kEngage, kPedalCount };

/// "takeover", "collaborate", "step_back", "engage".
const char* pedal_name(std::size_t pedal);

/// What the pedals say now. Not `present` (a device missing, or a pipe nothing came through):
/// the safe state, takeover down and engage up, whatever the other devices say.
struct PedalState {
  bool present = false;
  std::array<bool, kPedalCount> down{};
  bool takeover() const { return !present || down[kTakeover]; }
  bool engaged() const { return present && down[kEngage]; }
  bool operator==(const PedalState&) const = default;
};

class PedalBoard {
 public:
  /// `keys`: each pedal's key code (distinct: else std::invalid_argument, naming both);
  /// `devices`: how many devices give keys; a pedal's key down on any of them is down.
  PedalBoard(std::array<int, kPedalCount> keys, std::size_t devices, std::int64_t debounce_ns);

  /// The pedal on key `code`; kPedalCount if none.
  std::size_t pedal_of(int code) const;

  /// Device `d` is there, with `held` the key codes down as it opened (EVIOCGKEY): they count at
  /// once, as the device's own state, not a bounce.
  void opened(std::size_t d, const std::vector<int>& held);
  /// Device `d` is gone: the safe state until it is back.
  void lost(std::size_t d);
  /// A key event of device `d` at `now_ns` (autorepeat, value 2, is no change). True if `code`
  /// is one of the pedals' keys.
  bool key(std::size_t d, int code, int value, std::int64_t now_ns);
  /// A pedal whose raw state has held for the debounce time takes it; true if the state changed.
  bool settle(std::int64_t now_ns);

  PedalState state() const;
  /// The pedals down, e.g. "takeover, engage"; "none".
  std::string describe() const;

 private:
  bool raw(std::size_t pedal) const;

  std::array<int, kPedalCount> keys_;
  std::int64_t debounce_ns_;
  std::vector<std::array<bool, kPedalCount>> raw_;  // per device
  std::vector<bool> present_;
  std::array<bool, kPedalCount> stable_{};
  std::array<bool, kPedalCount> pending_{};  // the raw state last seen, and since when
  std::array<std::int64_t, kPedalCount> changed_ns_{};
};

}  // namespace hubot::pedals
