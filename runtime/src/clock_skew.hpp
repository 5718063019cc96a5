// What the arrival of another host's samples says about its clock (wall-clock graphs): each
// sample's arrival on this host's clock minus its writer's stamp is the writer's clock offset
// plus the transport's latency, which is never negative. Over a writer's first samples, the
// smallest of these bounds the offset: below −20 ms, the writer's clock is ahead of this one by
// at least that (no transport delivers before the send); above +200 ms, behind (or every sample
// took that long: the looser bound keeps a slow start, whose queued samples all arrive late,
// from being taken for a clock). A clock behind by less is seen from the other side, as ahead.
// One decision per writer, then nothing: a check at start, allocation-free, for one strand.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

namespace hubot::detail {

class ClockSkewProbe {
 public:
  static constexpr int kSamples = 50;
  static constexpr std::int64_t kAheadNs = 20'000'000;    // 20 ms (docs/deployment.md, "Clocks")
  static constexpr std::int64_t kBehindNs = 200'000'000;  // 200 ms

  /// A sample of `writer` that arrived `offset_ns` after its stamp. Once its writer has given
  /// kSamples, the smallest offset if it is beyond the bound (once), else nullopt.
  std::optional<std::int64_t> add(std::uint64_t writer, std::int64_t offset_ns) {
    Writer* w = nullptr;
    for (auto& x : writers_)
      if (x.used && x.id == writer) w = &x;
    if (!w)
      for (auto& x : writers_)
        if (!x.used) {
          x = Writer{writer, std::numeric_limits<std::int64_t>::max(), 0, false, true};
          w = &x;
          break;
        }
    if (!w || w->decided) return std::nullopt;  // more writers than it tracks: the first ones tell
    if (offset_ns < w->min) w->min = offset_ns;
    if (++w->n < kSamples) return std::nullopt;
    w->decided = true;
    if (w->min > kBehindNs || w->min < -kAheadNs) return w->min;
    return std::nullopt;
  }

 private:
  struct Writer {
    std::uint64_t id = 0;
    std::int64_t min = 0;
    int n = 0;
    bool decided = false;
    bool used = false;
  };
  std::array<Writer, 8> writers_{};
};

}  // namespace hubot::detail
