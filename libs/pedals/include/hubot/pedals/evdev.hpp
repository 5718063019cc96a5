// The pedals' input devices: a Linux evdev device (/dev/input/event*, better its
// /dev/input/by-id/ name), or a named pipe of the same input_event records (`kind: pipe`).
#pragma once

#include <linux/input.h>

#include <string>
#include <vector>

namespace hubot::pedals {

struct OpenedDevice {
  int fd = -1;  ///< -1: not opened, `why` says why
  std::string why;
  std::string name;       ///< the device's own name (EVIOCGNAME); empty for a pipe
  std::vector<int> held;  ///< the key codes down as it opened (EVIOCGKEY)
};

/// Opens `path` non-blocking. An evdev device must answer EVIOCGVERSION; it is grabbed
/// (EVIOCGRAB: its presses reach no other program, so a pedal never types into a window) and
/// its held keys read. One another program grabbed is refused, by name. With `pipe`, `path`
/// must be a named pipe; nothing is held. The caller closes `fd`.
OpenedDevice open_device(const std::string& path, bool pipe);

/// What one read gave: whole records (a pipe may split one: the part is dropped and counted).
struct Records {
  std::vector<input_event> events;
  int partial = 0;    ///< reads that were not whole records
  bool gone = false;  ///< the device is gone (ENODEV: unplugged; a pipe's writer closed)
  std::string why;    ///< when gone
};

/// Everything `fd` has now, until it would block.
Records read_records(int fd);

}  // namespace hubot::pedals
