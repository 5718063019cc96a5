// The mailbox that hands slow work to a control loop: the newest value wins, nothing is lost
// or freed twice, and values go back to be freed by the producer — with both sides at once.
#include "hubot/core/mailbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace {

std::atomic<int> g_alive{0};

struct Tracked {
  explicit Tracked(int v) : value(v) { ++g_alive; }
  ~Tracked() { --g_alive; }
  int value;
};

TEST(Mailbox, TheConsumerTakesTheNewestValueOnce) {
  hubot::Mailbox<Tracked> box;
  EXPECT_EQ(box.take(), nullptr);
  box.put(std::make_unique<Tracked>(1));
  box.put(std::make_unique<Tracked>(2));  // 1 was never taken: dropped
  EXPECT_EQ(g_alive, 1);
  auto v = box.take();
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->value, 2);
  EXPECT_EQ(box.take(), nullptr);
}

TEST(Mailbox, RetiredValuesAreFreedByTheProducer) {
  {
    hubot::Mailbox<Tracked> box;
    box.put(std::make_unique<Tracked>(1));
    auto v = box.take();
    box.retire(std::move(v));
    EXPECT_EQ(g_alive, 1) << "not freed by the consumer";
    box.put(std::make_unique<Tracked>(2));
    EXPECT_EQ(g_alive, 1) << "freed by the producer's next put";
  }
  EXPECT_EQ(g_alive, 0) << "the mailbox frees what it holds";
}

TEST(Mailbox, BothSidesAtOnceLoseNothingAndFreeEverythingOnce) {
  constexpr int kValues = 20000;
  std::atomic<int> last_seen{0};
  bool in_order = true;
  {
    hubot::Mailbox<Tracked> box;
    std::thread producer([&] {
      for (int i = 1; i <= kValues; ++i) box.put(std::make_unique<Tracked>(i));
    });
    std::unique_ptr<Tracked> current;
    while (last_seen < kValues) {
      if (auto v = box.take()) {
        if (v->value <= last_seen) in_order = false;
        last_seen = v->value;
        if (current) box.retire(std::move(current));
        current = std::move(v);
      }
    }
    producer.join();
    box.retire(std::move(current));
  }
  EXPECT_TRUE(in_order) << "a value older than one already taken came out";
  EXPECT_EQ(last_seen, kValues) << "the newest value reached the consumer";
  EXPECT_EQ(g_alive, 0) << "every value freed exactly once";
}

}  // namespace
