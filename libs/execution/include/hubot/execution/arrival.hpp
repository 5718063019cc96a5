// Whether samples from another machine arrive fresh, without trusting its clock. Each sample's
// delay (its arrival on this clock minus its stamp on the writer's) is compared with the
// smallest delay seen: a constant offset between the two clocks cancels, and a sample that took
// `max_lateness_s` longer than the fastest is late — a backlog flushed after a stall, a link that
// holds packets. The floor creeps up by `drift` seconds per second, so that two clocks drifting
// apart (crystals: tens of ppm) never make every sample late.
#pragma once

#include <cmath>
#include <limits>

namespace hubot::execution {

class ArrivalCheck {
 public:
  explicit ArrivalCheck(double max_lateness_s, double drift = 1e-3)
      : max_(max_lateness_s), drift_(drift) {}

  /// True if the sample stamped `stamp_s` (writer's clock) and arriving at `arrival_s` (this
  /// clock) is fresh; false if late or not finite. A `max_lateness_s` of 0 or less takes every
  /// sample.
  bool fresh(double stamp_s, double arrival_s) noexcept {
    if (!std::isfinite(stamp_s) || !std::isfinite(arrival_s)) return false;
    const double delay = arrival_s - stamp_s;
    if (!std::isfinite(floor_)) {
      floor_ = delay;
    } else {
      floor_ = std::fmin(floor_ + drift_ * std::fmax(0.0, arrival_s - last_arrival_s_), delay);
    }
    last_arrival_s_ = arrival_s;
    lateness_s_ = delay - floor_;
    return !(max_ > 0) || lateness_s_ <= max_;
  }
  /// How much longer than the fastest the last sample took [s].
  double lateness_s() const { return lateness_s_; }

 private:
  double max_, drift_;
  double floor_ = std::numeric_limits<double>::infinity();
  double last_arrival_s_ = 0, lateness_s_ = 0;
};

}  // namespace hubot::execution
