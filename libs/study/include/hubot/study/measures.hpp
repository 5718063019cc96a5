// The study's measures of motion, defined as a motion-analysis lab would take them and the same
// for every trial: positions sampled at 100 Hz, each axis low-pass filtered (second-order
// Butterworth, 6 Hz: human movement lies below it, sensor noise and the 1 kHz jitter above),
// and the path length summed over the filtered samples. Plain C++/Eigen.
#pragma once

#include <Eigen/Core>
#include <array>

namespace hubot::study {

class PathMeter {
 public:
  explicit PathMeter(double sample_rate_hz = 100.0, double cutoff_hz = 6.0);
  /// A position at time t [s]; positions come at any rate, one in each 1 / sample_rate is taken.
  void add(double t, const Eigen::Vector3d& position);
  /// The path length so far [m].
  double length() const { return length_; }
  /// The last filtered position.
  const Eigen::Vector3d& filtered() const { return y1_; }
  bool empty() const { return !started_; }

 private:
  double period_;
  std::array<double, 3> b_{}, a_{};  // the filter's coefficients (a_[0] = 1)
  bool started_ = false;
  double next_t_ = 0;
  Eigen::Vector3d x1_, x2_, y1_, y2_;
  double length_ = 0;
};

}  // namespace hubot::study
