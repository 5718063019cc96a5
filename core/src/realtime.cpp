#include "hubot/core/realtime.hpp"

namespace hubot {
namespace {
// Constant-initialized: no dynamic initialization, so reading it from operator new is safe.
thread_local int t_depth = 0;
thread_local const char* t_name = nullptr;
}  // namespace

RealtimeSection::RealtimeSection(const char* name) noexcept {
  if (t_depth++ == 0) t_name = name;
}

RealtimeSection::~RealtimeSection() {
  if (--t_depth == 0) t_name = nullptr;
}

const char* current_realtime_section() noexcept { return t_depth > 0 ? t_name : nullptr; }

}  // namespace hubot
