#include "strand.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace hubot {

ThreadLoop::ThreadLoop(std::string name) : name_(std::move(name)) {
  event_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (event_fd_ < 0) throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
}

ThreadLoop::~ThreadLoop() {
  stop();
  ::close(event_fd_);
}

const ThreadLoop*& ThreadLoop::current() {
  thread_local const ThreadLoop* loop = nullptr;
  return loop;
}

void ThreadLoop::start(std::function<void()> body) {
  if (thread_.joinable() || stop_.load()) return;
  thread_ = std::thread([this, body = std::move(body)] {
    current() = this;
    body();
  });
}

void ThreadLoop::stop() {
  stop_.store(true);
  wake();
  if (thread_.joinable() && !on_this_thread()) thread_.join();
}

void ThreadLoop::wake() {
  const std::uint64_t one = 1;
  while (::write(event_fd_, &one, sizeof one) < 0 && errno == EINTR) {
  }
}

bool ThreadLoop::wait(std::int64_t deadline, std::vector<pollfd>& fds) {
  fds[0] = pollfd{event_fd_, POLLIN, 0};
  timespec ts{};
  timespec* timeout = nullptr;
  if (deadline > 0) {
    const std::int64_t left = std::max<std::int64_t>(0, deadline - steady_ns());
    ts.tv_sec = static_cast<time_t>(left / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(left % 1'000'000'000);
    timeout = &ts;
  }
  for (auto& f : fds) f.revents = 0;
  const int n = ::ppoll(fds.data(), fds.size(), timeout, nullptr);
  if (n > 0 && (fds[0].revents & POLLIN)) {
    std::uint64_t count;
    (void)!::read(event_fd_, &count, sizeof count);
  }
  return !stop_.load();
}

Strand::Strand(bool own_thread)
    : Strand(own_thread ? std::make_shared<ThreadLoop>("strand") : nullptr) {}

Strand::Strand(std::shared_ptr<ThreadLoop> loop) : loop_(std::move(loop)) {}

Strand::~Strand() { disable(); }

void Strand::notify(Source* s) {
  s->pending.fetch_add(1, std::memory_order_acq_rel);
  if (requests_.fetch_add(1, std::memory_order_acq_rel) == 0) {
    if (!loop_)
      run();
    else if (!loop_->on_this_thread())
      loop_->wake();
    // else: the loop's own thread runs it when the running callback returns
  }
}

void Strand::enable(std::function<void()> thread_body) {
  enabled_ = true;
  if (loop_) {
    if (thread_body) loop_->start(std::move(thread_body));
  } else {
    run();  // releases the hold taken at construction
  }
}

void Strand::disable() {
  if (disabled_.exchange(true)) return;
  if (!enabled_) return;  // never released its initial hold: nothing can run
  if (loop_) {
    loop_->stop();
    return;
  }
  // Take the strand as a runner would; a callback running on another thread finishes first.
  std::uint32_t expected = 0;
  while (!requests_.compare_exchange_weak(expected, 1, std::memory_order_acq_rel)) {
    expected = 0;
    std::this_thread::yield();
  }
}

void Strand::run() {
  std::uint32_t seen;
  do {
    seen = requests_.load(std::memory_order_acquire);
    // By index: a callback may add a source (a raw subscription) while this runs.
    for (std::size_t i = 0; i < sources_.size(); ++i) {
      Source* s = sources_[i];
      if (s->pending.load(std::memory_order_acquire) == 0) continue;
      if (disabled_.load(std::memory_order_acquire)) {
        s->pending.store(0);
        continue;
      }
      s->process();
    }
  } while (requests_.fetch_sub(seen, std::memory_order_acq_rel) != seen);
}

bool Strand::wait(std::int64_t deadline, std::vector<pollfd>& fds,
                  const std::vector<Source*>& fd_sources) {
  const bool going = loop_->wait(deadline, fds);
  for (std::size_t i = 1; i < fds.size(); ++i)
    if (fds[i].revents & (POLLIN | POLLERR | POLLHUP)) post_local(fd_sources[i - 1]);
  return going;
}

void Strand::post_local(Source* s) {
  s->pending.fetch_add(1, std::memory_order_acq_rel);
  requests_.fetch_add(1, std::memory_order_acq_rel);
}

}  // namespace hubot
