#include "hubot/pedals/board.hpp"

#include <stdexcept>

namespace hubot::pedals {

namespace {
constexpr const char* kNames[kPedalCount] = {"takeover", "collaborate", "step_back", "engage"};
}

const char* pedal_name(std::size_t pedal) { return pedal < kPedalCount ? kNames[pedal] : "none"; }

PedalBoard::PedalBoard(std::array<int, kPedalCount> keys, std::size_t devices,
                       std::int64_t debounce_ns)
    : keys_(keys), debounce_ns_(debounce_ns), raw_(devices), present_(devices, false) {
  if (devices == 0) throw std::invalid_argument("no pedal device given");
  for (std::size_t i = 0; i < kPedalCount; ++i)
    for (std::size_t j = i + 1; j < kPedalCount; ++j)
      if (keys_[i] == keys_[j])
        throw std::invalid_argument("two pedals on key " + std::to_string(keys_[i]) + ": " +
                                    kNames[i] + " and " + kNames[j]);
}

std::size_t PedalBoard::pedal_of(int code) const {
  for (std::size_t p = 0; p < kPedalCount; ++p)
    if (keys_[p] == code) return p;
  return kPedalCount;
}

bool PedalBoard::raw(std::size_t pedal) const {
  for (std::size_t d = 0; d < raw_.size(); ++d)
    if (present_[d] && raw_[d][pedal]) return true;
  return false;
}

void PedalBoard::opened(std::size_t d, const std::vector<int>& held) {
  present_.at(d) = true;
  raw_[d] = {};
  for (const int code : held)
    if (const auto p = pedal_of(code); p < kPedalCount) raw_[d][p] = true;
  for (std::size_t p = 0; p < kPedalCount; ++p) stable_[p] = pending_[p] = raw(p);
}

void PedalBoard::lost(std::size_t d) {
  present_.at(d) = false;
  raw_[d] = {};
  for (std::size_t p = 0; p < kPedalCount; ++p) stable_[p] = pending_[p] = raw(p);
}

bool PedalBoard::key(std::size_t d, int code, int value, std::int64_t now_ns) {
  const auto p = pedal_of(code);
  if (p == kPedalCount) return false;
  if (value == 2 || !present_.at(d)) return true;  // autorepeat: no change
  raw_[d][p] = value != 0;
  if (raw(p) != pending_[p]) {
    pending_[p] = raw(p);
    changed_ns_[p] = now_ns;
  }
  return true;
}

bool PedalBoard::settle(std::int64_t now_ns) {
  bool changed = false;
  for (std::size_t p = 0; p < kPedalCount; ++p)
    if (pending_[p] != stable_[p] && now_ns - changed_ns_[p] >= debounce_ns_) {
      stable_[p] = pending_[p];
      changed = true;
    }
  return changed;
}

PedalState PedalBoard::state() const {
  PedalState s;
  s.present = true;
  for (const bool here : present_) s.present = s.present && here;
  if (s.present) s.down = stable_;
  return s;
}

std::string PedalBoard::describe() const {
  std::string out;
  for (std::size_t p = 0; p < kPedalCount; ++p)
    if (stable_[p]) out += (out.empty() ? "" : ", ") + std::string(kNames[p]);
  return out.empty() ? "none" : out;
}

}  // namespace hubot::pedals
