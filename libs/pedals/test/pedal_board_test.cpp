// The pedal board: debounce, autorepeat, the keys held as a device opens, pedals on more than
// one device, and the safe state while any device is missing.
#include <gtest/gtest.h>
#include <linux/input.h>

#include "hubot/pedals/board.hpp"

using hubot::pedals::PedalBoard;
namespace pedals = hubot::pedals;

namespace {

constexpr std::int64_t ms = 1'000'000;
const std::array<int, pedals::kPedalCount> kKeys = {KEY_A, KEY_B, KEY_C, KEY_D};

TEST(PedalBoard, APressCountsOnceItHasHeldForTheDebounceAndABounceNever) {
  PedalBoard b(kKeys, 1, 20 * ms);
  b.opened(0, {});
  EXPECT_TRUE(b.state().present);
  EXPECT_FALSE(b.state().takeover());
  // A bounce: down and up within 5 ms.
  EXPECT_TRUE(b.key(0, KEY_A, 1, 0));
  EXPECT_FALSE(b.settle(3 * ms));
  b.key(0, KEY_A, 0, 5 * ms);
  EXPECT_FALSE(b.settle(40 * ms));
  EXPECT_FALSE(b.state().takeover());
  // A press: down, held 20 ms.
  b.key(0, KEY_B, 1, 100 * ms);
  EXPECT_FALSE(b.settle(119 * ms));
  EXPECT_TRUE(b.settle(120 * ms));
  EXPECT_TRUE(b.state().down[pedals::kCollaborate]);
  // Autorepeat is no release; a key that is no pedal is not one.
  b.key(0, KEY_B, 2, 130 * ms);
  EXPECT_FALSE(b.key(0, KEY_Z, 1, 130 * ms));
  EXPECT_FALSE(b.settle(200 * ms));
  EXPECT_EQ(b.describe(), "collaborate");
}

TEST(PedalBoard, TheKeysHeldAsADeviceOpensCountAtOnce) {
  // Before, a takeover pedal held while the device was plugged in read as up until it moved.
  PedalBoard b(kKeys, 1, 20 * ms);
  b.opened(0, {KEY_A, KEY_D, KEY_LEFTSHIFT});
  EXPECT_TRUE(b.state().takeover());
  EXPECT_TRUE(b.state().engaged());
  EXPECT_EQ(b.describe(), "takeover, engage");
  b.key(0, KEY_A, 0, 0);
  EXPECT_TRUE(b.settle(20 * ms));
  EXPECT_FALSE(b.state().takeover());
}

TEST(PedalBoard, PedalsOnTwoDevicesAndTheSafeStateWhileEitherIsMissing) {
  // The three-pedal unit (device 0) and the Raven's engage pedal (device 1).
  PedalBoard b(kKeys, 2, 0);
  EXPECT_FALSE(b.state().present);
  EXPECT_TRUE(b.state().takeover()) << "nothing open: takeover";
  b.opened(0, {KEY_B});
  EXPECT_FALSE(b.state().present) << "the engage pedal's device is not there yet";
  EXPECT_TRUE(b.state().takeover());
  EXPECT_FALSE(b.state().down[pedals::kCollaborate]) << "the safe state says nothing else";
  b.opened(1, {});
  EXPECT_TRUE(b.state().present);
  EXPECT_TRUE(b.state().down[pedals::kCollaborate]);
  b.key(1, KEY_D, 1, 10 * ms);
  b.settle(10 * ms);
  EXPECT_TRUE(b.state().engaged());
  // The same key down on both devices: up only when up on both.
  b.key(0, KEY_D, 1, 20 * ms);
  b.key(1, KEY_D, 0, 21 * ms);
  b.settle(21 * ms);
  EXPECT_TRUE(b.state().engaged());
  b.key(0, KEY_D, 0, 22 * ms);
  b.settle(22 * ms);
  EXPECT_FALSE(b.state().engaged());
  // The engage pedal unplugged: takeover, disengaged, though the unit says collaborate.
  b.key(1, KEY_D, 1, 30 * ms);
  b.settle(30 * ms);
  b.lost(1);
  EXPECT_TRUE(b.state().takeover());
  EXPECT_FALSE(b.state().engaged());
  // Back, with nothing held: the unit's collaborate pedal again, not the engage it had.
  b.opened(1, {});
  EXPECT_FALSE(b.state().takeover());
  EXPECT_FALSE(b.state().engaged());
  EXPECT_TRUE(b.state().down[pedals::kCollaborate]);
}

TEST(PedalBoard, TwoPedalsOnOneKeyOrNoDeviceIsRefusedByName) {
  try {
    PedalBoard b({KEY_A, KEY_A, KEY_C, KEY_D}, 1, 0);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "two pedals on key 30: takeover and collaborate");
  }
  EXPECT_THROW(PedalBoard(kKeys, 0, 0), std::invalid_argument);
}

}  // namespace
