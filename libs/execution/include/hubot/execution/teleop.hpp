// Master → robot motion for the manual modes (plain C++/Eigen): the stylus motion of each
// Geomagic Touch, from its touch frame into the surgeon's ITP frame and then the arm's robot
// frame, scaled; the clutch (while held, the master moves alone); and the frames the haptic
// renderer needs for the way back (a robot-side error into the touch frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hubot/core/pose.hpp"
#include "hubot/haptics/device.hpp"

namespace hubot::execution {

using hubot::ArmPose;  // hubot/core/pose.hpp: one pose and one step for every library
using hubot::ArmStep;

/// Touch frame (Geomagic Touch): X to the user's right, Y up, Z toward the user.
/// ITP frame: X away from the surgeon, Y to the right, Z down. ITP = touch_to_itp() · touch.
const Eigen::Matrix3d& touch_to_itp();

/// Per arm: the rotation from the ITP frame into the task frame (ITP_T_rvn⁻¹).
struct ArmFrames {
  Eigen::Matrix3d itp_to_robot = Eigen::Matrix3d::Identity();
  /// A vector of the task frame seen in the touch frame.
  Eigen::Vector3d robot_to_touch(const Eigen::Vector3d& v) const;
  /// And the other way.
  Eigen::Vector3d touch_to_robot(const Eigen::Vector3d& v) const;
};

/// A rotation given as 9 numbers, row-major (a parameter); throws std::invalid_argument naming
/// `what` unless it is a proper rotation.
Eigen::Matrix3d rotation_from_row_major(const std::vector<double>& v, const std::string& what);

/// One master's stylus (hubot/haptics/device.hpp): position, orientation, handle, clutch.
using haptics::MasterReading;

/// The handle opening of a master that has no handle (the Geomagic Touch), from a stylus
/// button: held, the handle closes toward 0 at `speed`; released, it opens back to `open`. So a
/// held button squeezes the jaw shut as a handle would, and the tool's jaw follows the handle's
/// motion (Teleoperation), never jumping.
class ButtonJaw {
 public:
  ButtonJaw(double open_rad, double speed_rad_per_s)
      : open_(open_rad), speed_(speed_rad_per_s), grasp_(open_rad) {}
  /// The handle opening after `dt` [s] with the button `held`.
  double update(bool held, double dt) noexcept;

 private:
  double open_, speed_, grasp_;
};

/// Turns successive stylus readings into robot steps: motion × scale, rotations 1:1, the jaw
/// following the handle. The first reading, a clutch release, or a reset start a new
/// reference (no step); a non-finite reading gives no step and restarts.
class Teleoperation {
 public:
  Teleoperation(const ArmFrames& frames, double scale) : frames_(frames), scale_(scale) {}
  std::optional<ArmStep> step(const MasterReading& s);
  void reset() { last_.reset(); }
  /// Where the stylus was when the clutch was last released (the haptic target's origin).
  const Eigen::Vector3d& clutch_origin() const { return clutch_origin_; }
  double scale() const { return scale_; }
  const ArmFrames& frames() const { return frames_; }

 private:
  ArmFrames frames_;
  double scale_;
  std::optional<MasterReading> last_;
  Eigen::Vector3d clutch_origin_ = Eigen::Vector3d::Zero();
};

}  // namespace hubot::execution
