// Chunk compression: zstd frames and LZ4 frames, the two codecs MCAP readers know (the CRC-32:
// crc32.cpp).
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include "mcap_format.hpp"

namespace hubot::bag {

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

std::optional<Compression> parse_compression(std::string_view name) {
  if (name.empty() || name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  return std::nullopt;
}

namespace format {

void compress(Compression c, int zstd_level, std::span<const std::uint8_t> in,
              std::vector<std::uint8_t>& out) {
  switch (c) {
    case Compression::kNone:
      out.assign(in.begin(), in.end());
      return;
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), zstd_level);
      if (ZSTD_isError(n)) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n =
          LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw McapError(std::string("lz4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return;
    }
  }
}

void decompress(std::string_view compression, std::span<const std::uint8_t> in,
                std::uint64_t uncompressed_size, std::vector<std::uint8_t>& out) {
  out.resize(uncompressed_size);
  if (compression.empty()) {
    if (in.size() != uncompressed_size)
      throw std::runtime_error("uncompressed chunk holds " + std::to_string(in.size()) +
                               " bytes, its header says " + std::to_string(uncompressed_size));
    std::memcpy(out.data(), in.data(), in.size());
    return;
  }
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != uncompressed_size)
      throw std::runtime_error("zstd chunk decompresses to " + std::to_string(n) +
                               " bytes, its header says " + std::to_string(uncompressed_size));
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw std::runtime_error("lz4: cannot create a decompression context");
    std::size_t in_pos = 0, out_pos = 0, hint = 1;
    while (in_pos < in.size() && hint != 0) {
      std::size_t src = in.size() - in_pos, dst = out.size() - out_pos;
      hint = LZ4F_decompress(ctx, out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
      if (LZ4F_isError(hint)) {
        const std::string what = LZ4F_getErrorName(hint);
        LZ4F_freeDecompressionContext(ctx);
        throw std::runtime_error("lz4: " + what);
      }
      in_pos += src;
      out_pos += dst;
      if (src == 0 && dst == 0) break;  // no progress: truncated frame
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0 || out_pos != uncompressed_size)
      throw std::runtime_error("lz4 chunk decompresses to " + std::to_string(out_pos) +
                               " bytes, its header says " + std::to_string(uncompressed_size));
    return;
  }
  throw std::runtime_error("unknown compression '" + std::string(compression) + "'");
}

}  // namespace format
}  // namespace hubot::bag
