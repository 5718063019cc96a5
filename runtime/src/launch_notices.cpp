// What the launch says of the graph's other processes on this host (LaunchNotice): one line
// each, "<died|back|down> HOST/PROCESS <text>", on a pipe whose read end the launch gives this
// process (kLaunchNoticeFd). A thread of its own reads them and hands each to the components
// that hear them (Context::on_launch_notice), on their strands.
#include <poll.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "host.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot {

void NoticeSource::process() {
  for (const auto& n : take())
    if (callback) run_callback([&] { callback(n); });
}

void Context::on_launch_notice(std::function<void(const LaunchNotice&)> callback) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': on_launch_notice is set in the constructor or on_start");
  if (!host_.notices) host_.notices = host_.adopt(std::make_unique<NoticeSource>());
  host_.notices->callback = std::move(callback);
}

std::optional<LaunchNotice> parse_launch_notice(const std::string& line) {
  const auto a = line.find(' ');
  const auto b = a == std::string::npos ? a : line.find(' ', a + 1);
  if (b == std::string::npos) return std::nullopt;
  const std::string kind = line.substr(0, a);
  LaunchNotice n;
  if (kind == "died")
    n.kind = LaunchNotice::Kind::kDied;
  else if (kind == "back")
    n.kind = LaunchNotice::Kind::kBack;
  else if (kind == "down")
    n.kind = LaunchNotice::Kind::kDown;
  else
    return std::nullopt;
  n.process = line.substr(a + 1, b - a - 1);
  n.text = line.substr(b + 1);
  return n;
}

void Process::Impl::start_notices() {
  const char* v = std::getenv(kLaunchNoticeFd);
  if (!v) return;
  const int fd = std::atoi(v);
  unsetenv(kLaunchNoticeFd);  // not for the processes this one may start
  if (fd <= 2) return;
  notice_fd = fd;
  notice_thread = std::thread([this] {
    name_this_thread("hubot notices");
    std::string buffer;
    char chunk[512];
    while (!notice_stop.load()) {
      pollfd p{notice_fd, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = read(notice_fd, chunk, sizeof chunk);
      if (n <= 0) return;  // the launch is gone
      buffer.append(chunk, static_cast<std::size_t>(n));
      for (auto end = buffer.find('\n'); end != std::string::npos; end = buffer.find('\n')) {
        const auto notice = parse_launch_notice(buffer.substr(0, end));
        buffer.erase(0, end + 1);
        if (!notice) continue;
        for (auto& h : hosts)
          if (h->notices) h->notices->post(*notice);
      }
    }
  });
}

void Process::Impl::stop_notices() {
  notice_stop.store(true);
  if (notice_thread.joinable()) notice_thread.join();
  if (notice_fd >= 0) close(notice_fd);
  notice_fd = -1;
}

}  // namespace hubot
