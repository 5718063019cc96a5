// Replaces operator new and delete for the program that links it (hubot::testing_allocations),
// and the pthread locks outside ThreadSanitizer, to count allocations by thread name and what
// happens inside the real-time sections (hubot/core/testing/allocations.hpp).
#include "hubot/core/testing/allocations.hpp"

#include <dlfcn.h>
#include <execinfo.h>
#include <pthread.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "hubot/core/realtime.hpp"

namespace {

// By thread name (AllocationCounter).
std::atomic<bool> g_counting{false};
std::atomic<long> g_on_thread{0};
std::atomic<long> g_anywhere{0};
char g_thread[16] = {};

// Inside real-time sections (RealtimeGuard).
std::atomic<bool> g_guarding{false};
std::atomic<long> g_section_news{0};
std::atomic<long> g_section_frees{0};
std::atomic<long> g_section_locks{0};
// The first event: described with fixed storage (no allocation while allocating).
std::atomic<bool> g_first_taken{false};
char g_first_what[256] = {};
void* g_first_frames[32] = {};
int g_first_depth = 0;

void describe_first(const char* section, const char* what, std::size_t bytes) {
  if (g_first_taken.exchange(true)) return;
  char thread[16] = {};
  pthread_getname_np(pthread_self(), thread, sizeof thread);
  std::snprintf(g_first_what, sizeof g_first_what,
                "%s in the real-time section '%s' on thread '%s'", what, section, thread);
  if (bytes > 0) {
    const std::size_t n = std::strlen(g_first_what);
    std::snprintf(g_first_what + n, sizeof g_first_what - n, " (%zu bytes)", bytes);
  }
  g_first_depth = ::backtrace(g_first_frames, 32);  // malloc at most, never operator new
}

void note_new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_anywhere.fetch_add(1, std::memory_order_relaxed);
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    if (std::strcmp(name, g_thread) == 0) g_on_thread.fetch_add(1, std::memory_order_relaxed);
  }
  if (!g_guarding.load(std::memory_order_relaxed)) return;
  if (const char* section = hubot::current_realtime_section()) {
    g_section_news.fetch_add(1, std::memory_order_relaxed);
    describe_first(section, "operator new", n);
  }
}

void note_free(void* p) {
  if (p == nullptr || !g_guarding.load(std::memory_order_relaxed)) return;
  if (const char* section = hubot::current_realtime_section()) {
    g_section_frees.fetch_add(1, std::memory_order_relaxed);
    describe_first(section, "operator delete", 0);
  }
}

void* allocate(std::size_t n) {
  note_new(n);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

void* allocate_aligned(std::size_t n, std::align_val_t a) {
  note_new(n);
  const auto align = std::max(static_cast<std::size_t>(a), sizeof(void*));
  void* p = nullptr;
  if (::posix_memalign(&p, align, n ? n : 1) == 0) return p;
  throw std::bad_alloc();
}

void release(void* p) noexcept {
  note_free(p);
  std::free(p);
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
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }

// The pthread locks, counted inside real-time sections and then passed to the C library's.
// ThreadSanitizer intercepts these itself: there, locks are not counted (counts_locks()).
#if !defined(__SANITIZE_THREAD__)
namespace {
// The C library's own, found once (no function-local static: its guard may lock).
template <class F>
F next(std::atomic<void*>& slot, const char* name) {
  void* p = slot.load(std::memory_order_acquire);
  if (p == nullptr) {
    p = ::dlsym(RTLD_NEXT, name);
    slot.store(p, std::memory_order_release);
  }
  return reinterpret_cast<F>(p);
}
std::atomic<void*> g_mutex_lock{nullptr}, g_mutex_trylock{nullptr}, g_mutex_timedlock{nullptr},
    g_rwlock_rdlock{nullptr}, g_rwlock_wrlock{nullptr};
void note_lock(const char* what) {
  if (!g_guarding.load(std::memory_order_relaxed)) return;
  if (const char* section = hubot::current_realtime_section()) {
    g_section_locks.fetch_add(1, std::memory_order_relaxed);
    describe_first(section, what, 0);
  }
}
}  // namespace

extern "C" {
int pthread_mutex_lock(pthread_mutex_t* m) {
  note_lock("pthread_mutex_lock");
  return next<int (*)(pthread_mutex_t*)>(g_mutex_lock, "pthread_mutex_lock")(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  note_lock("pthread_mutex_trylock");
  return next<int (*)(pthread_mutex_t*)>(g_mutex_trylock, "pthread_mutex_trylock")(m);
}
int pthread_mutex_timedlock(pthread_mutex_t* m, const struct timespec* t) {
  note_lock("pthread_mutex_timedlock");
  return next<int (*)(pthread_mutex_t*, const struct timespec*)>(g_mutex_timedlock,
                                                                 "pthread_mutex_timedlock")(m, t);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) {
  note_lock("pthread_rwlock_rdlock");
  return next<int (*)(pthread_rwlock_t*)>(g_rwlock_rdlock, "pthread_rwlock_rdlock")(l);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* l) {
  note_lock("pthread_rwlock_wrlock");
  return next<int (*)(pthread_rwlock_t*)>(g_rwlock_wrlock, "pthread_rwlock_wrlock")(l);
}
}
#endif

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

RealtimeGuard::RealtimeGuard() {
  g_section_news = 0;
  g_section_frees = 0;
  g_section_locks = 0;
  g_first_depth = 0;
  g_first_what[0] = '\0';
  g_first_taken = false;
  g_guarding = true;
}

RealtimeGuard::~RealtimeGuard() { g_guarding = false; }

long RealtimeGuard::allocations() const { return g_section_news.load(); }
long RealtimeGuard::frees() const { return g_section_frees.load(); }
long RealtimeGuard::locks() const { return g_section_locks.load(); }

bool RealtimeGuard::counts_locks() {
#if defined(__SANITIZE_THREAD__)
  return false;
#else
  return true;
#endif
}

std::string RealtimeGuard::report() const {
  if (!g_first_taken.load()) return {};
  std::string r = std::string("first: ") + g_first_what + "\n";
  char** symbols = ::backtrace_symbols(g_first_frames, g_first_depth);
  for (int i = 0; i < g_first_depth; ++i)
    r += std::string("  ") + (symbols ? symbols[i] : "?") + "\n";
  std::free(symbols);
  return r;
}

}  // namespace hubot::testing
