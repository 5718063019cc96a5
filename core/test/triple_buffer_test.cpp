// The triple buffer between a device's servo thread and a control loop: the newest value, never
// a torn one, both sides without waiting.
#include "hubot/core/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace {

struct Sample {
  long a = 0, b = 0, c = 0;  // written equal: a torn read would show them different
};

TEST(TripleBuffer, TheReaderGetsTheNewestValueAndSaysWhetherItIsNew) {
  hubot::TripleBuffer<Sample> t(Sample{7, 7, 7});
  bool fresh = true;
  EXPECT_EQ(t.read(&fresh).a, 7);
  EXPECT_FALSE(fresh) << "nothing written yet";
  t.write({1, 1, 1});
  t.write({2, 2, 2});
  EXPECT_EQ(t.read(&fresh).a, 2) << "the newest, the older one dropped";
  EXPECT_TRUE(fresh);
  EXPECT_EQ(t.read(&fresh).a, 2) << "read again: the same";
  EXPECT_FALSE(fresh);
  t.write({3, 3, 3});
  EXPECT_EQ(t.read().a, 3);
}

TEST(TripleBuffer, AcrossThreadsNoValueIsTornAndNoneGoesBackInTime) {
  hubot::TripleBuffer<Sample> t;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= 200000; ++i) t.write({i, i, i});
    done = true;
  });
  long last = 0, reads = 0;
  while (!done || last < 200000) {
    const Sample s = t.read();
    ASSERT_EQ(s.a, s.b);
    ASSERT_EQ(s.b, s.c);
    ASSERT_GE(s.a, last);
    last = s.a;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(last, 200000) << "the last value written is read";
  EXPECT_GT(reads, 0);
}

}  // namespace
