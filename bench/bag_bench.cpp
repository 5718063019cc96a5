// MCAP write throughput against a raw sequential write of the same bytes to the same disk, in
// one run: small (100 B) and large (1 MB) messages, MB/s of payload and messages/s. Each run
// ends with fsync, payloads are random bytes, so the figures are the disk's, not the page cache's;
// runs alternate between the two writers and the medians are reported.
//
//   hubot_bag_bench [--dir DIR] [--repeat N] [--small-count N] [--large-count N]
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../libs/bag/src/mcap_format.hpp"  // the writer's CRC-32, beside zlib's
#include "hubot/bag/mcap.hpp"

using Clock = std::chrono::steady_clock;

namespace {

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

double raw_write(const std::string& path, const std::vector<std::uint8_t>& payload,
                 std::size_t count) {
  const auto t0 = Clock::now();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
  // The same bytes, gathered into 1 MiB writes as any sensible raw logger would.
  std::vector<std::uint8_t> block;
  block.reserve((1 << 20) + payload.size());
  for (std::size_t i = 0; i < count; ++i) {
    block.insert(block.end(), payload.begin(), payload.end());
    if (block.size() >= (1 << 20) || i + 1 == count) {
      if (::write(fd, block.data(), block.size()) != static_cast<ssize_t>(block.size())) {
        std::perror("write");
        std::exit(1);
      }
      block.clear();
    }
  }
  ::fsync(fd);
  ::close(fd);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double mcap_write(const std::string& path, const std::vector<std::uint8_t>& payload,
                  std::size_t count, hubot::bag::Compression c, bool background = true) {
  const auto t0 = Clock::now();
  hubot::bag::WriterOptions o;
  o.compression = c;
  o.background = background;
  o.chunk_size = std::max<std::size_t>(1 << 20, payload.size() + 64);
  hubot::bag::McapWriter w(path, o);
  const auto s =
      w.add_schema("hubot::msg::Image", "omgidl", "struct Image { sequence<octet> data; };");
  const auto ch = w.add_channel(s, "bench", "cdr");
  for (std::size_t i = 0; i < count; ++i) {
    const auto t = static_cast<std::uint64_t>(i) * 1000;
    w.write({ch, static_cast<std::uint32_t>(i), t, t, payload});
  }
  w.close();
  sync_file(path);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// GB/s of a CRC-32 over `rounds` passes of `buf`, the median of `repeat` runs.
template <class Crc>
double crc_speed(const std::vector<std::uint8_t>& buf, int rounds, int repeat, Crc crc) {
  std::vector<double> t;
  std::uint32_t c = 0;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < rounds; ++i) c = crc(c, buf.data(), buf.size());
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (c == 0x12345678) std::printf(" ");  // the result is used
  return static_cast<double>(buf.size()) * rounds / median(t) / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  setvbuf(stdout, nullptr, _IOLBF, 0);
  std::string dir = "/var/tmp";
  int repeat = 5;
  std::size_t small_count = 2'000'000, large_count = 300;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dir")
      dir = argv[++i];
    else if (a == "--repeat")
      repeat = std::atoi(argv[++i]);
    else if (a == "--small-count")
      small_count = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--large-count")
      large_count = std::strtoull(argv[++i], nullptr, 10);
  }
  const std::string raw_path = dir + "/hubot_bag_bench_raw.bin",
                    mcap_path = dir + "/hubot_bag_bench.mcap";
  std::printf(
      "MCAP write throughput, %s, median of %d runs each, fsync at the end of every run\n\n",
      dir.c_str(), repeat);
  {
    // The chunk CRC alone, in memory: the writer's (folded with PCLMULQDQ where the processor
    // has it) beside zlib's, over 1 MiB, alternating.
    std::vector<std::uint8_t> buf(1 << 20);
    std::mt19937 rng(2);
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
    auto zlib = [](std::uint32_t c, const std::uint8_t* p, std::size_t n) {
      return static_cast<std::uint32_t>(::crc32(c, p, static_cast<uInt>(n)));
    };
    std::vector<double> ours, theirs;
    for (int r = 0; r < repeat; ++r) {
      ours.push_back(crc_speed(buf, 100, 1, hubot::bag::format::crc32));
      theirs.push_back(crc_speed(buf, 100, 1, zlib));
    }
    std::printf("CRC-32 of 1 MiB in memory: the writer's %.1f GB/s, zlib's %.1f GB/s (%.2fx)\n\n",
                median(ours), median(theirs), median(ours) / median(theirs));
  }
  std::printf(
      "| messages | writer | payload MB/s | messages/s | vs raw |\n|---|---|---|---|---|\n");
  struct Case {
    const char* name;
    std::size_t size, count;
  };
  for (const Case& c : {Case{"100 B", 100, small_count}, Case{"1 MB", 1'000'000, large_count}}) {
    std::vector<std::uint8_t> payload(c.size);
    // Random bytes: compression gets no help a real image would not give.
    std::mt19937 rng(1);
    for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
    std::vector<double> raw, none, zstd, none_inline, zstd_inline;
    using hubot::bag::Compression;
    for (int r = 0; r < repeat; ++r) {
      raw.push_back(raw_write(raw_path, payload, c.count));
      none.push_back(mcap_write(mcap_path, payload, c.count, Compression::kNone));
      zstd.push_back(mcap_write(mcap_path, payload, c.count, Compression::kZstd));
      none_inline.push_back(mcap_write(mcap_path, payload, c.count, Compression::kNone, false));
      zstd_inline.push_back(mcap_write(mcap_path, payload, c.count, Compression::kZstd, false));
    }
    const double bytes = static_cast<double>(c.size) * static_cast<double>(c.count);
    const double t_raw = median(raw);
    for (const auto& [name, t] :
         {std::pair<const char*, double>{"raw write", t_raw},
          {"MCAP, no compression (chunks by the writer's thread)", median(none)},
          {"MCAP, no compression (chunks by the caller's thread)", median(none_inline)},
          {"MCAP, zstd level 1 (chunks by the writer's thread)", median(zstd)},
          {"MCAP, zstd level 1 (chunks by the caller's thread)", median(zstd_inline)}})
      std::printf("| %zu x %s | %s | %.0f | %.0f | %.2f |\n", c.count, c.name, name,
                  bytes / t / 1e6, static_cast<double>(c.count) / t, t_raw / t);
  }
  std::remove(raw_path.c_str());
  std::remove(mcap_path.c_str());
  return 0;
}
