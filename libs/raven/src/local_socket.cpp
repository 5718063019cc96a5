#include <deque>
#include <map>
#include <mutex>

#include "hubot/raven/datagram.hpp"

namespace hubot::raven {

struct LocalSocket::Impl {
  std::mutex mutex;
  std::deque<std::pair<std::uint16_t, std::vector<std::uint8_t>>> queue;  // sender's port, datagram
  std::function<void()> on_arrival;
};

namespace {
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::uint16_t, LocalSocket::Impl*>& registry() {
  static std::map<std::uint16_t, LocalSocket::Impl*> r;
  return r;
}
}  // namespace

LocalSocket::LocalSocket(std::uint16_t port) : port_(port), impl_(nullptr) {
  if (port == 0) throw LinkError("an in-process link needs a port number, not 0");
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (registry().count(port))
    throw LinkError("in-process port " + std::to_string(port) + " is already bound");
  impl_ = new Impl;
  registry()[port] = impl_;
}

LocalSocket::~LocalSocket() {
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    registry().erase(port_);
  }
  delete impl_;
}

bool LocalSocket::send_to(const Sender& to, std::span<const std::uint8_t> data) noexcept {
  const std::uint16_t port = to.port;
  std::function<void()> tell;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    auto it = registry().find(port);
    if (it == registry().end()) return false;
    Impl* peer = it->second;
    std::lock_guard<std::mutex> peer_lock(peer->mutex);
    if (peer->queue.size() >= kQueueLimit) return false;
    peer->queue.emplace_back(port_, std::vector<std::uint8_t>(data.begin(), data.end()));
    tell = peer->on_arrival;
  }
  if (tell) tell();
  return true;
}

long LocalSocket::receive(std::vector<std::uint8_t>& buffer, Sender* from) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->queue.empty()) return -1;
  const std::vector<std::uint8_t>& d = impl_->queue.front().second;
  if (from) *from = Sender{0x7f000001u, impl_->queue.front().first};
  const std::size_t n = std::min(d.size(), buffer.size());
  std::copy_n(d.begin(), n, buffer.begin());
  const long size = static_cast<long>(d.size());
  impl_->queue.pop_front();
  return size;
}

void LocalSocket::on_arrival(std::function<void()> callback) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->on_arrival = std::move(callback);
}

}  // namespace hubot::raven
