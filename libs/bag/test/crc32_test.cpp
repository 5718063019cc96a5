// The CRC-32 of the recordings, folded with carry-less multiplication where the processor has
// it (512-bit and 128-bit lanes, each), against zlib's: the check value, every length from 0 to 300
// bytes at every alignment, large buffers, and a CRC continued across calls.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <random>
#include <vector>

#include "../src/mcap_format.hpp"

namespace {

using hubot::bag::format::crc32;
using hubot::bag::format::crc32_narrow;

std::uint32_t zlib_crc(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint32_t>(::crc32(crc, p, static_cast<uInt>(n)));
}

std::vector<std::uint8_t> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

TEST(Crc32, TheCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32(0, reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
  std::vector<std::uint8_t> many(64 * 9);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = static_cast<std::uint8_t>(text[i % 9]);
  EXPECT_EQ(crc32(0, many.data(), many.size()), zlib_crc(0, many.data(), many.size()));
}

TEST(Crc32, EveryLengthAndAlignmentAgreesWithZlib) {
  const auto bytes = random_bytes(300 + 16, 1);
  for (std::size_t offset = 0; offset < 16; ++offset)
    for (std::size_t n = 0; n <= 300; ++n) {
      const std::uint8_t* p = bytes.data() + offset;
      ASSERT_EQ(crc32(0, p, n), zlib_crc(0, p, n)) << "offset " << offset << ", " << n << " bytes";
      ASSERT_EQ(crc32(0x12345678, p, n), zlib_crc(0x12345678, p, n)) << "from a running CRC";
      ASSERT_EQ(crc32_narrow(0x12345678, p, n), zlib_crc(0x12345678, p, n)) << "128-bit fold";
    }
}

TEST(Crc32, LargeBuffersAndACrcContinuedAcrossCallsAgreeWithZlib) {
  const auto bytes = random_bytes((1 << 20) + 77, 2);
  EXPECT_EQ(crc32(0, bytes.data(), bytes.size()), zlib_crc(0, bytes.data(), bytes.size()));
  EXPECT_EQ(crc32_narrow(0, bytes.data(), bytes.size()), zlib_crc(0, bytes.data(), bytes.size()));
  std::uint32_t c = 0;
  for (std::size_t at = 0, step = 1; at < bytes.size(); at += step, step = step * 3 + 1)
    c = crc32(c, bytes.data() + at, std::min(step, bytes.size() - at));
  EXPECT_EQ(c, zlib_crc(0, bytes.data(), bytes.size()));
  const std::vector<std::uint8_t> zeros(4096, 0), ones(4096, 0xFF);
  EXPECT_EQ(crc32(0, zeros.data(), zeros.size()), zlib_crc(0, zeros.data(), zeros.size()));
  EXPECT_EQ(crc32(0, ones.data(), ones.size()), zlib_crc(0, ones.data(), ones.size()));
}

}  // namespace
