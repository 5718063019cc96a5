// Hysteresis segmentation and target landmarks.
#include "hubot/learning/segmentation.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace hubot::learning {

const char* label_name(Label l) { return l == Label::kManual ? "MANUAL" : "AUTOMATED"; }

namespace {

/// Distance from arm's tool marker to candidate landmark c at sample i.
double distance_to(const Demonstration& d, Eigen::Index i, int arm, int c) {
  return (d.marker(i, arm) - d.marker(i, c)).norm();
}

std::vector<int> candidates(int arm) { return {1 - arm, 2, 3}; }

int nearest(const Demonstration& d, Eigen::Index i, int arm, double* dist) {
  int best = kNoLandmark;
  double best_d = std::numeric_limits<double>::infinity();
  for (int c : candidates(arm)) {
    const double x = distance_to(d, i, arm, c);
    if (x < best_d) {
      best_d = x;
      best = c;
    }
  }
  if (dist) *dist = best_d;
  return best;
}

}  // namespace

double interaction_distance(const Demonstration& d, Eigen::Index i) {
  double m = distance_to(d, i, kLeft, kRight);
  for (int arm = 0; arm < 2; ++arm)
    for (int site : {2, 3}) m = std::min(m, distance_to(d, i, arm, site));
  return m;
}

std::vector<Segment> segment(const Demonstration& d, const SegmentationOptions& o) {
  validate(d);
  const double enter = o.safety_mm * 1e-3;
  const double leave = (o.safety_mm + o.hysteresis_mm) * 1e-3;
  std::vector<Segment> out;
  Label current = interaction_distance(d, 0) < enter ? Label::kManual : Label::kAutomated;
  Eigen::Index begin = 0;
  auto close = [&](Eigen::Index end) {
    Segment s;
    s.label = current;
    s.begin = begin;
    s.end = end;
    const double limit = leave;
    for (int arm = 0; arm < 2; ++arm) {
      if (current == Label::kManual) {
        // The landmark the arm works at: the closest one over the segment, if it comes close.
        double best = std::numeric_limits<double>::infinity();
        for (Eigen::Index i = begin; i < end; ++i) {
          double x;
          const int c = nearest(d, i, arm, &x);
          if (x < best) {
            best = x;
            s.target[arm] = c;
          }
        }
        if (best > limit) s.target[arm] = kNoLandmark;
      } else {
        // The landmark the arm moves toward: nearest at the end, if the arm came closer to it or
        // ends within reach of it (a move around a landmark, as between two laser passes).
        double at_end;
        const int c = nearest(d, end - 1, arm, &at_end);
        const double at_start = distance_to(d, begin, arm, c);
        s.target[arm] = (at_start - at_end > limit || at_end <= limit) ? c : kNoLandmark;
      }
    }
    out.push_back(s);
  };
  const auto crossed = [&](Eigen::Index i) {
    const double x = interaction_distance(d, i);
    return current == Label::kAutomated ? x < enter : x > leave;
  };
  for (Eigen::Index i = 1; i < d.size(); ++i) {
    if (!crossed(i)) continue;
    // A crossing holds for min_samples samples: one frame of a marker seen wrong (an occlusion,
    // a mismatch) is not a surgeme.
    Eigen::Index held = 1;
    while (held < o.min_samples && i + held < d.size() && crossed(i + held)) ++held;
    if (held < o.min_samples && i + held < d.size()) continue;
    close(i);
    begin = i;
    current = current == Label::kAutomated ? Label::kManual : Label::kAutomated;
  }
  close(d.size());
  return out;
}

std::string describe(const std::vector<Segment>& segments) {
  std::string s;
  auto target = [](int t) {
    return t == kNoLandmark ? std::string("-") : "lm" + std::to_string(t);
  };
  for (const auto& g : segments)
    s += (s.empty() ? "" : " ") + std::string(label_name(g.label)) + "(" + target(g.target[0]) +
         "," + target(g.target[1]) + ")";
  return s;
}

std::vector<std::vector<Segment>> segment_all(const std::vector<Demonstration>& demos,
                                              const SegmentationOptions& o) {
  if (demos.empty()) throw DataError("no demonstrations given");
  std::vector<std::vector<Segment>> all;
  for (const auto& d : demos) all.push_back(segment(d, o));
  const auto& ref = all.front();
  for (std::size_t k = 1; k < all.size(); ++k) {
    const auto& s = all[k];
    const std::size_t n = std::min(ref.size(), s.size());
    for (std::size_t j = 0; j <= n; ++j) {
      const bool differs =
          j == n ? ref.size() != s.size()
                 : (s[j].label != ref[j].label || s[j].target[0] != ref[j].target[0] ||
                    s[j].target[1] != ref[j].target[1]);
      if (!differs) continue;
      char when[64] = "at its end";
      if (j < s.size()) std::snprintf(when, sizeof when, "at t = %.2f s", demos[k].t(s[j].begin));
      throw DataError(demos[k].name + ": its surgemes differ from those of " + demos[0].name +
                      " from surgeme " + std::to_string(j + 1) + " (" + when + "): " + describe(s) +
                      " vs " + describe(ref) +
                      "; check the safety distance and hysteresis, or the demonstration");
    }
  }
  return all;
}

}  // namespace hubot::learning
