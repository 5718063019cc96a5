#include "hubot/haptics/device.hpp"

namespace hubot::haptics {

std::string_view master_fault_text(int fault) {
  switch (fault) {
    case 1:
      return "not answering (unplugged?)";
    case 2:
      return "not calibrated (put its stylus in the inkwell)";
    case 3:
      return "overheated (no force until it cools)";
    case 4:
      return "force cut by the device (too fast or too strong)";
    case 5:
      return "a reading out of its reach";
    default:
      return "";
  }
}

}  // namespace hubot::haptics
