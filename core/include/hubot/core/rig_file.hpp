// A rig file (launch_configs/rigs/*.yaml): the rig's name, each arm's base frame in the task
// frame, its tool's workspace and jaw range, and the speed limits. One per rig, like the
// dVRK's per-arm files; `hubot graph check` checks the one a graph names.
#pragma once

#include <stdexcept>
#include <string>

#include "hubot/core/rig.hpp"

namespace hubot {

/// A rig file that cannot be used: the message names the file, the line and the key.
class RigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads and checks a rig file: every key known, the rotations proper, the translations and
/// boxes finite and plausible (a base within 2 m of the task origin, a box of positive size
/// within 1 m), the jaw range inside [−π, π] and not empty, the speeds positive. Throws
/// RigFileError naming the file, the line and the key.
Rig load_rig_file(const std::string& path);
/// The same, of a rig file's text; `name` is what messages call it.
Rig parse_rig(const std::string& text, const std::string& name);
/// The rig file's text for `rig` (what parse_rig reads back to the same rig).
std::string rig_text(const Rig& rig);
/// The rig a graph names: empty is default_rig(), else the file.
Rig rig_of(const std::string& path);

}  // namespace hubot
