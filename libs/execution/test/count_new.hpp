// Counts every allocation of the test program that includes it (once, in one source): operator
// new replaced, in its plain and over-aligned (Eigen's) forms. For the library's tests, which
// have no runtime and so no per-thread counter (hubot/testing/allocations.hpp).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace hubot::testing {
inline std::atomic<long> g_allocations{0};
}  // namespace hubot::testing

void* operator new(std::size_t n) {
  hubot::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al) {
  hubot::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
