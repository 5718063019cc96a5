// Header stamps (hubot::msg::Time: seconds and nanoseconds, as Foxglove names them) to and from
// the nanoseconds of the graph's clock. The one place a stamp is split or joined.
#pragma once

#include <chrono>
#include <cstdint>

#include "common.h"

namespace hubot {

/// Nanoseconds since the clock's epoch.
inline std::int64_t to_ns(const msg::Time& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 + static_cast<std::int64_t>(t.nsec());
}
/// A time of the clock (a negative one, before the epoch, is the epoch).
inline msg::Time to_time(std::int64_t ns) {
  msg::Time t;
  if (ns < 0) ns = 0;
  t.sec(static_cast<std::uint32_t>(ns / 1'000'000'000));
  t.nsec(static_cast<std::uint32_t>(ns % 1'000'000'000));
  return t;
}

/// When the sample was acquired, in nanoseconds of the publishing graph's clock.
inline std::int64_t stamp_ns(const msg::MessageHeader& h) { return to_ns(h.stamp()); }
inline void set_stamp(msg::MessageHeader& h, std::int64_t ns) { h.stamp(to_time(ns)); }
inline void set_stamp(msg::MessageHeader& h, std::chrono::nanoseconds t) {
  set_stamp(h, t.count());
}

}  // namespace hubot
