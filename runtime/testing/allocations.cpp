// Replaces operator new for the program that links it (hubot::testing_allocations), to count
// allocations by thread name (hubot/testing/allocations.hpp).
#include "hubot/testing/allocations.hpp"

#include <pthread.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_on_thread{0};
std::atomic<long> g_anywhere{0};
char g_thread[16] = {};

void count() {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_anywhere.fetch_add(1, std::memory_order_relaxed);
  char name[16] = {};
  pthread_getname_np(pthread_self(), name, sizeof name);
  if (std::strcmp(name, g_thread) == 0) g_on_thread.fetch_add(1, std::memory_order_relaxed);
}

void* allocate(std::size_t n) {
  count();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

void* allocate_aligned(std::size_t n, std::align_val_t a) {
  count();
  const auto align = std::max(static_cast<std::size_t>(a), sizeof(void*));
  void* p = nullptr;
  if (::posix_memalign(&p, align, n ? n : 1) == 0) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) { return allocate_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocate_aligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace hubot::testing {

AllocationCounter::AllocationCounter(std::string thread) {
  std::strncpy(g_thread, thread.c_str(), sizeof g_thread - 1);
}
AllocationCounter::~AllocationCounter() { g_counting = false; }

void AllocationCounter::start() {
  g_on_thread = 0;
  g_anywhere = 0;
  g_counting = true;
}

long AllocationCounter::stop() {
  g_counting = false;
  return g_on_thread.load();
}

long AllocationCounter::anywhere() const { return g_anywhere.load(); }

}  // namespace hubot::testing
