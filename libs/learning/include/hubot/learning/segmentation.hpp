// Segmentation of a demonstration into surgemes by tool–tool and tool–site distances against
// a safety distance with hysteresis: inside, MANUAL (the surgeon acts); outside, AUTOMATED.
#pragma once

#include <string>
#include <vector>

#include "hubot/learning/demonstration.hpp"

namespace hubot::learning {

enum class Label { kManual, kAutomated };
const char* label_name(Label l);  // "MANUAL", "AUTOMATED"

struct SegmentationOptions {
  double safety_mm = 20.0;     ///< enter MANUAL below this distance [mm]
  double hysteresis_mm = 5.0;  ///< leave MANUAL above safety + hysteresis [mm]
  /// A crossing counts when it holds for this many samples (3: 60 ms at 50 Hz): a marker seen
  /// wrong for a frame or two by vision does not cut a surgeme.
  Eigen::Index min_samples = 3;
};

/// Landmark ids as in the vision data: 0 left tool, 1 right tool, 2 and 3 sites.
/// kNoLandmark: the arm's motion is kept in the task frame.
inline constexpr int kNoLandmark = -1;

struct Segment {
  Label label = Label::kAutomated;
  Eigen::Index begin = 0;                      ///< first sample
  Eigen::Index end = 0;                        ///< one past the last sample
  int target[2] = {kNoLandmark, kNoLandmark};  ///< per arm: the landmark it moves toward or acts at
};

/// The closest approach of a tool to the other tool or to a site at sample i [m].
double interaction_distance(const Demonstration& d, Eigen::Index i);

/// Cuts one demonstration; consecutive segments alternate labels and cover every sample.
std::vector<Segment> segment(const Demonstration& d, const SegmentationOptions& options);

/// "AUTOMATED MANUAL AUTOMATED ..." with each arm's target, for messages.
std::string describe(const std::vector<Segment>& segments);

/// Cuts every demonstration and checks they yield the same surgemes (labels and targets);
/// if one does not, throws DataError naming the demonstration, the surgeme and its time.
std::vector<std::vector<Segment>> segment_all(const std::vector<Demonstration>& demos,
                                              const SegmentationOptions& options);

}  // namespace hubot::learning
