// hubot_test_link: the network link between two test namespaces, with faults. It joins two TAP
// devices (one moved into each namespace by the test) and forwards every Ethernet frame between
// them after a delay, dropping a share of them, or all while the link is cut: what `tc netem`
// does on a veth pair, for kernels built without netem (CONFIG_NET_SCH_NETEM). It counts frames
// and bytes each way, so the test measures what crossed.
//
//   hubot_test_link TAP_A TAP_B       creates both, prints "ready", then reads commands on stdin:
//     delay MS       every frame waits MS milliseconds (0: none)
//     loss PERCENT   drop this share of frames, at random (0: none)
//     cut | restore  drop every frame | forward again
//     stats          print "a>b FRAMES BYTES DROPPED b>a FRAMES BYTES DROPPED"
//   End of stdin ends it (the TAP devices go with it).
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int open_tap(const std::string& name) {
  const int fd = open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    std::perror("hubot_test_link: /dev/net/tun");
    return -1;
  }
  ifreq ifr{};
  ifr.ifr_flags = IFF_TAP | IFF_NO_PI;
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, TUNSETIFF, &ifr) < 0) {
    std::fprintf(stderr, "hubot_test_link: cannot create TAP device %s: %s\n", name.c_str(),
                 std::strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

struct Frame {
  Clock::time_point due;
  std::vector<unsigned char> bytes;
};

/// One direction of the link.
struct Direction {
  int from = -1, to = -1;
  std::deque<Frame> queue;  // a constant delay keeps the order
  std::uint64_t frames = 0, bytes = 0, dropped = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hubot_test_link TAP_A TAP_B\n");
    return 2;
  }
  const int a = open_tap(argv[1]), b = open_tap(argv[2]);
  if (a < 0 || b < 0) return 1;
  Direction ab{a, b, {}, 0, 0, 0}, ba{b, a, {}, 0, 0, 0};
  std::chrono::microseconds delay{0};
  double loss = 0;
  bool cut = false;
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::printf("ready\n");
  std::fflush(stdout);

  std::string line;
  std::vector<unsigned char> buf(65536);
  for (;;) {
    // Wait for a frame, a command, or the next frame due.
    int timeout_ms = -1;
    for (const auto* d : {&ab, &ba})
      if (!d->queue.empty()) {
        const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(
                              d->queue.front().due - Clock::now())
                              .count();
        const int w = static_cast<int>(std::max<long long>(0, wait));
        timeout_ms = timeout_ms < 0 ? w : std::min(timeout_ms, w);
      }
    pollfd fds[3] = {{a, POLLIN, 0}, {b, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    if (poll(fds, 3, timeout_ms) < 0 && errno != EINTR) {
      std::perror("hubot_test_link: poll");
      return 1;
    }
    for (int i = 0; i < 2; ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      Direction& d = i == 0 ? ab : ba;
      for (;;) {
        const ssize_t n = read(d.from, buf.data(), buf.size());
        if (n <= 0) break;
        if (cut || (loss > 0 && uniform(rng) < loss)) {
          ++d.dropped;
          continue;
        }
        d.queue.push_back({Clock::now() + delay, {buf.begin(), buf.begin() + n}});
      }
    }
    const auto now = Clock::now();
    for (auto* d : {&ab, &ba})
      while (!d->queue.empty() && d->queue.front().due <= now) {
        const auto& f = d->queue.front();
        if (write(d->to, f.bytes.data(), f.bytes.size()) == static_cast<ssize_t>(f.bytes.size())) {
          ++d->frames;
          d->bytes += f.bytes.size();
        } else {
          ++d->dropped;  // the far device's queue is full (or it is down)
        }
        d->queue.pop_front();
      }
    if (fds[2].revents & (POLLIN | POLLHUP)) {
      char c[4096];
      const ssize_t n = read(STDIN_FILENO, c, sizeof c);
      if (n <= 0) return 0;  // the test is done (or gone)
      line.append(c, static_cast<std::size_t>(n));
      for (auto nl = line.find('\n'); nl != std::string::npos; nl = line.find('\n')) {
        std::istringstream cmd(line.substr(0, nl));
        line.erase(0, nl + 1);
        std::string what;
        double value = 0;
        cmd >> what >> value;
        if (what == "delay") {
          delay = std::chrono::microseconds(static_cast<long long>(value * 1000));
        } else if (what == "loss") {
          loss = value / 100.0;
        } else if (what == "cut") {
          cut = true;
          for (auto* d : {&ab, &ba}) d->dropped += d->queue.size(), d->queue.clear();
        } else if (what == "restore") {
          cut = false;
        } else if (what == "stats") {
          std::printf("a>b %llu %llu %llu b>a %llu %llu %llu\n", (unsigned long long)ab.frames,
                      (unsigned long long)ab.bytes, (unsigned long long)ab.dropped,
                      (unsigned long long)ba.frames, (unsigned long long)ba.bytes,
                      (unsigned long long)ba.dropped);
        } else if (!what.empty()) {
          std::printf("error: unknown command '%s'\n", what.c_str());
        }
        if (what != "stats" && !what.empty()) std::printf("ok\n");
        std::fflush(stdout);
      }
    }
  }
}
