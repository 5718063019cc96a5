#include "hubot/study/measures.hpp"

#include <cmath>

namespace hubot::study {

PathMeter::PathMeter(double sample_rate_hz, double cutoff_hz) : period_(1.0 / sample_rate_hz) {
  // Second-order Butterworth low-pass by the bilinear transform, pre-warped at the cut-off.
  const double k = std::tan(M_PI * cutoff_hz / sample_rate_hz);
  const double q = 1.0 / std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  b_ = {k * k * norm, 2.0 * k * k * norm, k * k * norm};
  a_ = {1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm};
  x1_ = x2_ = y1_ = y2_ = Eigen::Vector3d::Zero();
}

void PathMeter::add(double t, const Eigen::Vector3d& p) {
  if (!p.allFinite()) return;  // not measured
  if (!started_) {
    // At rest at the first position: no start-up transient counted as motion.
    started_ = true;
    x1_ = x2_ = y1_ = y2_ = p;
    next_t_ = t + period_;
    return;
  }
  if (t + 1e-9 < next_t_) return;
  next_t_ += period_;
  if (next_t_ <= t) next_t_ = t + period_;  // a gap in the positions: go on from here
  const Eigen::Vector3d y = b_[0] * p + b_[1] * x1_ + b_[2] * x2_ - a_[1] * y1_ - a_[2] * y2_;
  length_ += (y - y1_).norm();
  x2_ = x1_;
  x1_ = p;
  y2_ = y1_;
  y1_ = y;
}

}  // namespace hubot::study
