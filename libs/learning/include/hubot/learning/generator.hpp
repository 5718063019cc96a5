// Synthetic peg-transfer demonstrations with human-like variability, deterministic from a
// seed: the left tool picks an object at site landmark 2, hands it over to the right tool,
// which places it at site landmark 3. For tests, benchmarks and the demo.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hubot/learning/demonstration.hpp"

namespace hubot::learning {

struct PegTransferOptions {
  std::uint64_t seed = 1;
  double rate = 50.0;             ///< sampling rate [Hz]
  double speed_spread = 0.15;     ///< relative spread of each phase's duration
  double via_spread = 0.004;      ///< spread of intermediate via points [m]
  double landmark_spread = 0.01;  ///< spread of the site landmarks around their nominal place [m]
  double robot_noise = 0.0002;    ///< measurement noise of the robot positions [m]
  double vision_noise = 0.0005;   ///< measurement noise of the markers [m]
  double duration_scale = 1.0;    ///< stretches every phase (1 = a ~17 s demonstration)
  /// Nominal site landmarks [m] (task frame); the spread is added around them.
  Eigen::Vector3d site2{0.05, 0.06, -0.12};
  Eigen::Vector3d site3{0.05, -0.04, -0.12};
};

/// The jaw angles of the task [rad].
inline constexpr double kJawOpen = 0.8;
inline constexpr double kJawClosed = 0.1;

/// Where the tools go in a peg transfer, task frame [m]: the generator's keyframes and the
/// simulated surgeon's script are made from these.
struct PegTransferPlaces {
  Eigen::Vector3d home_left, home_right;
  Eigen::Vector3d above_pick, pick;  ///< above site 2, and where the left jaws take the object
  Eigen::Vector3d handover_left, handover_right;  ///< where the tools meet (10 mm apart)
  Eigen::Vector3d retreat_left, retreat_right;    ///< where each goes after the hand-over
  Eigen::Vector3d above_place, place;  ///< above site 3, and where the right jaws leave it
};
PegTransferPlaces peg_transfer_places(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3);

/// The generator's truth about one demonstration.
struct GeneratedDemonstration {
  Demonstration measured;        ///< with noise: what a recording would hold
  Demonstration noiseless;       ///< the same motion without measurement noise
  Eigen::Vector3d site2, site3;  ///< the landmarks of this demonstration [m]
};

/// One demonstration; different seeds give different speeds, paths and landmarks.
GeneratedDemonstration generate_peg_transfer(const PegTransferOptions& options);

/// The measured demonstrations of `count` generated peg transfers, seeds options.seed,
/// options.seed + 1, … (the other options as given): a demonstrator's set to learn from.
std::vector<Demonstration> generate_peg_transfers(int count, PegTransferOptions options = {});

/// The noiseless motion for given site landmarks, at nominal speed and via points:
/// the reference a learned path is compared against.
Demonstration nominal_peg_transfer(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                   double rate = 50.0);

/// The simulated robotic myomectomy with a laser fibre (the paper's second task): the left tool
/// moves an organ aside (site landmark 2) to reach the uterus (site landmark 3); the right tool,
/// holding the laser fibre, makes three passes along the incision over site 3, then sets the
/// fibre down; the left tool lifts the cut tissue and the right takes the fibroid out to the
/// tray; the right goes home, the left withdraws. Its places, task frame [m]:
struct MyomectomyPlaces {
  Eigen::Vector3d home_left, home_right;
  Eigen::Vector3d above_organ, organ, organ_aside,
      above_aside;  ///< the organ grasped at site 2, moved 3 cm aside
  Eigen::Vector3d above_incision, incision_start, incision_end,
      above_incision_end;       ///< 3 cm along x over site 3, 4 mm above
  Eigen::Vector3d fibre_rest;   ///< where the right tool sets the fibre down
  Eigen::Vector3d over_uterus;  ///< high above site 3: the left tool's way to and from the flap,
                                ///< clear of the organ
  Eigen::Vector3d above_flap, flap,
      flap_lifted;  ///< the cut tissue's edge, beside site 3, lifted 15 mm
  Eigen::Vector3d above_fibroid, fibroid, fibroid_out, tray;
  Eigen::Vector3d withdrawn_left;  ///< where the left tool ends, withdrawn above the uterus
};
MyomectomyPlaces myomectomy_places(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3);

/// The myomectomy's nominal sites, task frame [m]: the organ moved aside (site landmark 2) and
/// the uterus over the fibroid (site landmark 3).
inline const Eigen::Vector3d kOrganSite{0.06, 0.05, -0.12};
inline const Eigen::Vector3d kUterusSite{0.05, -0.03, -0.12};

/// The number of laser passes along the incision.
inline constexpr int kLaserPasses = 3;

/// One myomectomy demonstration (PegTransferOptions: seed, rate, spreads, noise; its sites are
/// options.site2 and options.site3: set them to kOrganSite and kUterusSite).
GeneratedDemonstration generate_myomectomy(const PegTransferOptions& options);
/// The noiseless myomectomy for given sites, at nominal pace and via points.
Demonstration nominal_myomectomy(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                 double rate = 50.0);

}  // namespace hubot::learning
