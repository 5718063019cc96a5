// The simulated surgeon's scripts of the study's tasks (Operator): the steps a person takes, one
// tool at a time, over the same places the demonstrations are generated on.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hubot/study/operator.hpp"

namespace hubot::study {

/// Peg transfer: the left tool takes the object from site 2, hands it to the right tool, which
/// places it on site 3; both go home.
std::vector<Step> peg_transfer_script(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3);

/// The myomectomy: the left tool moves the organ (site 2) aside; the right takes the laser fibre
/// and makes three passes along the incision over the uterus (site 3), then sets the fibre down;
/// the left lifts the cut tissue, the right takes the fibroid out to the tray; the left lays the
/// tissue back and withdraws, the right goes home. With `replay` (fully manual, where the
/// protocol allows it) the first pass and the return to its start are recorded in situ, and the
/// arbiter replays them for the second and third passes.
std::vector<Step> myomectomy_script(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                    bool replay);

}  // namespace hubot::study
