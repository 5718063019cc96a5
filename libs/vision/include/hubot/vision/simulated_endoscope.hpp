// The simulated rig's endoscope, as built: its true stereo calibration (a wide-angle stereo
// endoscope, 640 × 480, 6 mm baseline, barrel distortion) and where it looks from (the true
// hand–eye transforms: 2.4 cm above the tools' home height, looking down over the peg board;
// each into its arm's base frame of the simulated Raven, hubot::simulated_rig()).
// The sim_camera component renders through them; `hubot vision simulated-endoscope` writes them
// as calibration files; tests measure what calibration recovers against them.
#pragma once

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

StereoCalibration simulated_stereo_calibration();
HandEye simulated_hand_eye();

/// The simulated endoscope's image size [px].
inline constexpr int kSimulatedWidth = 640;
inline constexpr int kSimulatedHeight = 480;

/// The radius of the simulated markers [m].
inline constexpr double kSimulatedMarkerRadius = 0.003;

}  // namespace hubot::vision
