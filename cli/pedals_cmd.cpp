// hubot pedals test: each pedal live, from the devices the pedals component would read, with
// the same grab, held keys and debounce (libs/pedals): every key event says its code and its
// pedal (to find the codes of a new pedal unit), every change of the pedals says which are down.
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "hubot/pedals/board.hpp"
#include "hubot/pedals/evdev.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot::cli {

int pedals_test(const PedalsTestOptions& o) {
  using Clock = std::chrono::steady_clock;
  std::unique_ptr<pedals::PedalBoard> board;
  try {
    board = std::make_unique<pedals::PedalBoard>(o.keys, o.devices.size(),
                                                 static_cast<std::int64_t>(o.debounce_s * 1e9));
  } catch (const std::invalid_argument& e) {
    std::cerr << "hubot: pedals test: " << e.what() << "\n";
    return 2;
  }
  std::vector<pollfd> fds;
  for (std::size_t d = 0; d < o.devices.size(); ++d) {
    auto opened = pedals::open_device(o.devices[d], o.pipe);
    if (opened.fd < 0) {
      std::cerr << "hubot: pedals test: '" << o.devices[d] << "' " << opened.why << "\n";
      for (auto& f : fds) close(f.fd);
      return 1;
    }
    fds.push_back(pollfd{opened.fd, POLLIN, 0});
    board->opened(d, opened.held);
    std::cout << o.devices[d] << (opened.name.empty() ? std::string() : " (" + opened.name + ")")
              << (o.pipe ? ": open" : ": grabbed") << "\n";
  }
  std::cout << "down: " << board->describe() << "   (press each pedal; Ctrl-C ends)" << std::endl;
  install_stop_signals();
  const auto start = Clock::now();
  const auto until = o.duration_s ? start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(*o.duration_s))
                                  : Clock::time_point::max();
  auto now_ns = [&] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
  };
  int status = 0;
  while (!stop_signal().load() && Clock::now() < until) {
    poll(fds.data(), fds.size(), 5);
    for (std::size_t d = 0; d < fds.size(); ++d) {
      if (fds[d].fd < 0 || !(fds[d].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const auto r = pedals::read_records(fds[d].fd);
      for (const auto& ev : r.events) {
        if (ev.type != EV_KEY || ev.value == 2) continue;
        const auto p = board->pedal_of(ev.code);
        board->key(d, ev.code, ev.value, now_ns());
        std::cout << "key " << ev.code << (ev.value ? " down" : " up") << " on " << o.devices[d]
                  << ": "
                  << (p < pedals::kPedalCount ? pedals::pedal_name(p)
                                              : "no pedal (give it with --takeover-key, ...)")
                  << "\n";
      }
      if (r.gone) {
        std::cout << o.devices[d] << " lost: " << r.why << "\n";
        close(fds[d].fd);
        fds[d].fd = -1;
        board->lost(d);
        status = 1;
      }
    }
    if (board->settle(now_ns()) || status) {
      const auto s = board->state();
      std::cout << "down: " << (s.present ? board->describe() : "(a device is gone: takeover)")
                << std::endl;
      if (status) break;
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  return status;
}

}  // namespace hubot::cli
