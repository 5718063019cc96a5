// When a stereo pair was taken. A V4L2 driver stamps each buffer as the frame is captured, on the
// monotonic clock (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC; OpenCV's CAP_PROP_POS_MSEC of the grabbed
// frame): that time, carried to the wall clock, is the frame's stamp — not the moment before
// grab(), which is up to a frame period and the driver's queue later. Two free-running cameras
// give frames apart in time; a pair further apart than a bound is out of step, and dropped.
#pragma once

#include <cstdint>
#include <optional>

namespace hubot::vision {

/// A buffer's time `buffer_mono_ns` on the wall clock, from the two clocks read together now;
/// nullopt if it is no capture time (zero, in the future, or more than a second ago: a driver
/// that stamps otherwise), and the caller stamps the frame on arrival.
inline std::optional<std::int64_t> wall_of_buffer(std::int64_t buffer_mono_ns,
                                                  std::int64_t mono_now_ns,
                                                  std::int64_t wall_now_ns) {
  const std::int64_t age = mono_now_ns - buffer_mono_ns;
  if (buffer_mono_ns <= 0 || age < 0 || age > 1'000'000'000) return std::nullopt;
  return wall_now_ns - age;
}

struct PairTime {
  std::int64_t stamp_ns = 0;  ///< the pair's time: the midpoint of its two frames'
  std::int64_t skew_ns = 0;   ///< how far apart its frames were taken
  bool in_step = true;        ///< skew within the bound
};

/// A stereo pair from its frames' wall-clock times.
inline PairTime pair_time(std::int64_t left_ns, std::int64_t right_ns, std::int64_t max_skew_ns) {
  PairTime t;
  t.skew_ns = left_ns > right_ns ? left_ns - right_ns : right_ns - left_ns;
  t.stamp_ns = left_ns < right_ns ? left_ns + t.skew_ns / 2 : right_ns + t.skew_ns / 2;
  t.in_step = t.skew_ns <= max_skew_ns;
  return t;
}

}  // namespace hubot::vision
