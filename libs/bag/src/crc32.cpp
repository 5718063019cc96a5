// CRC-32 (IEEE 802.3, reflected; zlib's and MCAP's). On x86-64 processors with carry-less
// multiplication (PCLMULQDQ), the bulk of a buffer is folded 64 bytes a step in four 128-bit
// lanes, then into one lane, and reduced to 32 bits (Barrett), as Intel describes in "Fast CRC
// Computation for Generic Polynomials Using PCLMULQDQ Instruction" (2009); with 512-bit
// carry-less multiplication (VPCLMULQDQ, AVX-512) 256 bytes a step in four 512-bit lanes first.
// zlib takes what is left (under 16 bytes), and everything elsewhere. A folding constant for a
// distance of D bits is x^(D+32) mod P (low) and x^(D−32) mod P (high), bit-reflected, shifted
// left by one.
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__x86_64__)
#include <immintrin.h>
// The 512-bit helpers pass vectors by value between functions of this file only (inlined,
// internal linkage): the ABI note GCC gives for them does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
// GCC 12's AVX-512 headers start some vectors from an undefined value on purpose
// (_mm512_undefined_epi32) and then warn of it.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "mcap_format.hpp"

namespace hubot::bag::format {

namespace {

#if defined(__x86_64__)

// The folding constants for the reflected polynomial 0x04C11DB7: x^(4·128+32) and x^(4·128−32)
// mod P (four lanes forward), x^(128+32) and x^(128−32) mod P (one lane), x^64 mod P (128 → 64
// bits), and P itself with μ = floor(x^64 / P) for the Barrett reduction, each bit-reflected.
constexpr long long kFourLanes[2] = {0x0154442bd4, 0x01c6e41596};
constexpr long long kOneLane[2] = {0x01751997d0, 0x00ccaa009e};
constexpr long long kTo64 = 0x0163cd6124;
constexpr long long kBarrett[2] = {0x01db710641, 0x01f7011641};
constexpr long long kFourWideLanes[2] = {0x011542778a, 0x01322d1430};  // D = 4 · 512

/// `a` folded forward over the next 128 bits by `k`, plus `next`.
__attribute__((target("pclmul,sse4.1"))) inline __m128i fold_in(__m128i a, __m128i k,
                                                                __m128i next) {
  const __m128i low = _mm_clmulepi64_si128(a, k, 0x00), high = _mm_clmulepi64_si128(a, k, 0x11);
  return _mm_xor_si128(_mm_xor_si128(low, high), next);
}

__attribute__((target("pclmul,sse4.1"))) inline __m128i load(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

/// The 128-bit fold's state reduced to the 32-bit CRC state.
__attribute__((target("pclmul,sse4.1"))) inline std::uint32_t reduced(__m128i x) {
  const __m128i one = _mm_set_epi64x(kOneLane[1], kOneLane[0]);
  // 128 bits to 64: the low half carried over the high, then the top 32 bits over the rest.
  const __m128i low32 = _mm_setr_epi32(-1, 0, -1, 0);
  x = _mm_xor_si128(_mm_srli_si128(x, 8), _mm_clmulepi64_si128(x, one, 0x10));
  const __m128i rest = _mm_srli_si128(x, 4);
  x = _mm_xor_si128(_mm_clmulepi64_si128(_mm_and_si128(x, low32), _mm_set_epi64x(0, kTo64), 0x00),
                    rest);
  // Barrett: the 64-bit remainder to 32 bits.
  const __m128i barrett = _mm_set_epi64x(kBarrett[1], kBarrett[0]);
  __m128i t = _mm_clmulepi64_si128(_mm_and_si128(x, low32), barrett, 0x10);
  t = _mm_clmulepi64_si128(_mm_and_si128(t, low32), barrett, 0x00);
  return static_cast<std::uint32_t>(_mm_extract_epi32(_mm_xor_si128(x, t), 1));
}

/// The CRC state (inverted, as the register holds it) after `n` more bytes at `p`; `n` is at
/// least 64 and a multiple of 16.
__attribute__((target("pclmul,sse4.1"))) std::uint32_t folded(std::uint32_t state,
                                                              const std::uint8_t* p,
                                                              std::size_t n) {
  __m128i lane[4] = {load(p), load(p + 16), load(p + 32), load(p + 48)};
  lane[0] = _mm_xor_si128(lane[0], _mm_cvtsi32_si128(static_cast<int>(state)));
  p += 64;
  n -= 64;
  const __m128i four = _mm_set_epi64x(kFourLanes[1], kFourLanes[0]);
  for (; n >= 64; p += 64, n -= 64)
    for (int i = 0; i < 4; ++i) lane[i] = fold_in(lane[i], four, load(p + 16 * i));
  const __m128i one = _mm_set_epi64x(kOneLane[1], kOneLane[0]);
  __m128i x = lane[0];
  for (int i = 1; i < 4; ++i) x = fold_in(x, one, lane[i]);
  for (; n >= 16; p += 16, n -= 16) x = fold_in(x, one, load(p));
  return reduced(x);
}

/// The four 128-bit parts of `v`, each folded into the next (the one-lane constants): the
/// 128-bit state the narrow fold continues from.
__attribute__((target("avx512f,avx512vl,vpclmulqdq,pclmul,sse4.1"))) inline __m128i narrowed(
    __m512i v) {
  const __m128i one = _mm_set_epi64x(kOneLane[1], kOneLane[0]);
  __m128i x = _mm512_extracti32x4_epi32(v, 0);
  x = fold_in(x, one, _mm512_extracti32x4_epi32(v, 1));
  x = fold_in(x, one, _mm512_extracti32x4_epi32(v, 2));
  return fold_in(x, one, _mm512_extracti32x4_epi32(v, 3));
}

__attribute__((target("avx512f"))) inline __m512i wide(const std::uint8_t* p) {
  return _mm512_loadu_si512(p);
}

__attribute__((target("avx512f,avx512vl,vpclmulqdq"))) inline __m512i wide_fold_in(__m512i a,
                                                                                   __m512i k,
                                                                                   __m512i next) {
  const __m512i low = _mm512_clmulepi64_epi128(a, k, 0x00);
  const __m512i high = _mm512_clmulepi64_epi128(a, k, 0x11);
  return _mm512_ternarylogic_epi64(low, high, next, 0x96);  // low ^ high ^ next
}

/// As folded(), 256 bytes a step in four 512-bit lanes while at least 256 are left; `n` is at
/// least 256 and a multiple of 16. The rest goes through the 128-bit fold's tail.
__attribute__((target("avx512f,avx512vl,vpclmulqdq,pclmul,sse4.1"))) std::uint32_t folded_wide(
    std::uint32_t state, const std::uint8_t* p, std::size_t n) {
  __m512i lane[4] = {wide(p), wide(p + 64), wide(p + 128), wide(p + 192)};
  lane[0] =
      _mm512_xor_si512(lane[0], _mm512_castsi128_si512(_mm_cvtsi32_si128(static_cast<int>(state))));
  p += 256;
  n -= 256;
  const __m512i four = _mm512_broadcast_i32x4(_mm_set_epi64x(kFourWideLanes[1], kFourWideLanes[0]));
  for (; n >= 256; p += 256, n -= 256)
    for (int i = 0; i < 4; ++i) lane[i] = wide_fold_in(lane[i], four, wide(p + 64 * i));
  // Four 512-bit lanes into one (a distance of 512 bits: the four-lane constants), then its
  // four 128-bit parts into one, then what is left 16 bytes at a time.
  const __m512i next = _mm512_broadcast_i32x4(_mm_set_epi64x(kFourLanes[1], kFourLanes[0]));
  __m512i v = lane[0];
  for (int i = 1; i < 4; ++i) v = wide_fold_in(v, next, lane[i]);
  __m128i x = narrowed(v);
  const __m128i one = _mm_set_epi64x(kOneLane[1], kOneLane[0]);
  for (; n >= 16; p += 16, n -= 16) x = fold_in(x, one, load(p));
  return reduced(x);
}

bool has_wide_pclmul() {
  static const bool yes = __builtin_cpu_supports("vpclmulqdq") &&
                          __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
  return yes;
}

bool has_pclmul() {
  static const bool yes = __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.1");
  return yes;
}

#endif

std::uint32_t by_zlib(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  // zlib takes at most 4 GiB per call.
  while (n > 0) {
    const auto step = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<std::uint32_t>(::crc32(crc, p, step));
    p += step;
    n -= step;
  }
  return crc;
}

}  // namespace

std::uint32_t crc32(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
#if defined(__x86_64__)
  if (n >= 256 && has_wide_pclmul()) {
    const std::size_t bulk = n & ~std::size_t{15};
    crc = ~folded_wide(~crc, p, bulk);
    p += bulk;
    n -= bulk;
  }
#endif
  return crc32_narrow(crc, p, n);  // under 16 bytes left after the wide fold: zlib's
}

std::uint32_t crc32_narrow(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
#if defined(__x86_64__)
  if (n >= 64 && has_pclmul()) {
    const std::size_t bulk = n & ~std::size_t{15};
    crc = ~folded(~crc, p, bulk);
    p += bulk;
    n -= bulk;
  }
#endif
  return by_zlib(crc, p, n);
}

std::uint32_t crc32_combine(std::uint32_t a, std::uint32_t b, std::size_t b_length) {
  return static_cast<std::uint32_t>(::crc32_combine(a, b, static_cast<z_off_t>(b_length)));
}

}  // namespace hubot::bag::format
