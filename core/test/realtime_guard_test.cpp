// The real-time guard itself: it sees an allocation, a free and a lock inside a real-time
// section, on any thread, the first time they happen, and nothing outside one.
#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <thread>

#include "hubot/core/realtime.hpp"
#include "hubot/core/testing/allocations.hpp"

namespace {

using hubot::RealtimeSection;
using hubot::testing::RealtimeGuard;

TEST(RealtimeGuard, SeesAnAllocationInASectionTheFirstTimeItHappens) {
  RealtimeGuard guard;
  {
    RealtimeSection s("test loop");
    auto p = std::make_unique<int>(7);
    EXPECT_EQ(*p, 7);
  }  // freed inside the section too, on the way out of the block
  EXPECT_EQ(guard.allocations(), 1);
  EXPECT_EQ(guard.frees(), 1);
  EXPECT_NE(guard.report().find("operator new in the real-time section 'test loop'"),
            std::string::npos)
      << guard.report();
  EXPECT_NE(guard.report().find("(4 bytes)"), std::string::npos) << guard.report();
}

TEST(RealtimeGuard, SeesNothingOutsideASection) {
  RealtimeGuard guard;
  auto p = std::make_unique<int>(7);
  std::mutex m;
  { std::lock_guard<std::mutex> l(m); }
  p.reset();
  EXPECT_EQ(guard.allocations() + guard.frees() + guard.locks(), 0);
  EXPECT_EQ(guard.report(), "");
}

// ThreadSanitizer owns the pthread locks: there the guard counts none (counts_locks()), and this
// test is not built; the normal and the ASan+UBSan builds run it.
#if !defined(__SANITIZE_THREAD__)
TEST(RealtimeGuard, SeesALockTakenInASection) {
  ASSERT_TRUE(RealtimeGuard::counts_locks());
  std::mutex m;
  RealtimeGuard guard;
  {
    RealtimeSection s("test loop");
    std::lock_guard<std::mutex> l(m);
  }
  EXPECT_EQ(guard.locks(), 1);
  EXPECT_EQ(guard.allocations(), 0);
  EXPECT_NE(guard.report().find("pthread_mutex_lock"), std::string::npos) << guard.report();
}
#endif

TEST(RealtimeGuard, SeesSectionsOnAnyThreadAndNamesTheOutermost) {
  RealtimeGuard guard;
  std::thread loop([] {
    pthread_setname_np(pthread_self(), "test rt");
    int* volatile p = nullptr;  // volatile: the compiler may not elide the pair
    {
      RealtimeSection outer("outer cycle");
      RealtimeSection inner("inner step");
      p = new int[3];
    }
    delete[] p;  // outside: not counted
  });
  loop.join();
  EXPECT_EQ(guard.allocations(), 1);
  EXPECT_EQ(guard.frees(), 0);
  EXPECT_NE(guard.report().find("'outer cycle' on thread 'test rt'"), std::string::npos)
      << guard.report();
  EXPECT_EQ(hubot::current_realtime_section(), nullptr);
}

}  // namespace
