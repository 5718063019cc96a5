// The MCAP byte layout shared by the writer and the reader: opcodes, little-endian
// primitives, CRC-32 and chunk compression.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "hubot/bag/mcap.hpp"

namespace hubot::bag::format {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// Appends little-endian fields to a byte buffer.
struct Out {
  std::vector<std::uint8_t>& b;
  template <class T>
  void put(T v) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // x86-64 and aarch64 are little-endian
    b.insert(b.end(), raw, raw + sizeof(T));
  }
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  }
  void str(std::string_view s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void map(const KeyValues& m) {
    std::uint32_t len = 0;
    for (const auto& [k, v] : m) len += static_cast<std::uint32_t>(8 + k.size() + v.size());
    put(len);
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
  }
  /// Starts a record; returns where its length goes (patched by end_record).
  std::size_t begin_record(Opcode op) {
    put<std::uint8_t>(op);
    const std::size_t at = b.size();
    put<std::uint64_t>(0);
    return at;
  }
  void end_record(std::size_t at) {
    const std::uint64_t len = b.size() - at - 8;
    std::memcpy(b.data() + at, &len, 8);
  }
};

std::uint32_t crc32(std::uint32_t crc, const std::uint8_t* p, std::size_t n);
/// The same through the 128-bit fold alone (zlib's where the processor lacks PCLMULQDQ): what
/// processors without AVX-512 run, for the tests.
std::uint32_t crc32_narrow(std::uint32_t crc, const std::uint8_t* p, std::size_t n);
/// The CRC of A followed by B, from CRC(A), CRC(B) and B's length.
std::uint32_t crc32_combine(std::uint32_t a, std::uint32_t b, std::size_t b_length);

/// Compresses `in` into `out` (replacing its contents) with MCAP's framing for `c`.
void compress(Compression c, int zstd_level, std::span<const std::uint8_t> in,
              std::vector<std::uint8_t>& out);
/// Decompresses a chunk's records; throws std::runtime_error with the codec's message.
void decompress(std::string_view compression, std::span<const std::uint8_t> in,
                std::uint64_t uncompressed_size, std::vector<std::uint8_t>& out);

}  // namespace hubot::bag::format
