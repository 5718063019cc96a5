#include "hubot/vision/image_codec.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "hubot/core/files.hpp"
#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

bool is_image_file(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return false;
  const std::string e = path.substr(dot);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" ||
         e == ".ppm";
}

double image_bytes(int width, int height, int jpeg_quality) {
  const double pixels = static_cast<double>(width) * height;
  if (jpeg_quality <= 0) return 3.0 * pixels;
  // Bits per pixel of JPEG at each quality, the simulated endoscope's 640x480 frames.
  static constexpr std::pair<double, double> kBitsPerPixel[] = {
      {1, 0.10}, {50, 0.26}, {70, 0.39}, {80, 0.53}, {90, 0.91}, {95, 1.53}, {100, 3.0}};
  const double q = std::clamp(static_cast<double>(jpeg_quality), 1.0, 100.0);
  for (std::size_t i = 1; i < std::size(kBitsPerPixel); ++i) {
    const auto [q0, b0] = kBitsPerPixel[i - 1];
    const auto [q1, b1] = kBitsPerPixel[i];
    if (q <= q1) return pixels * (b0 + (b1 - b0) * (q - q0) / (q1 - q0)) / 8.0;
  }
  return pixels * 3.0 / 8.0;
}

namespace {

std::uint32_t big_endian(const std::uint8_t* p, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
std::uint32_t little_endian(const std::uint8_t* p, int n) {
  std::uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

/// JPEG: the first start-of-frame marker (SOF0..SOF15 but DHT, JPG and DAC) holds the size.
std::optional<ImageSize> jpeg_size(std::span<const std::uint8_t> b) {
  std::size_t at = 2;
  while (at + 4 <= b.size()) {
    if (b[at] != 0xFF) return std::nullopt;
    const std::uint8_t marker = b[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    const std::uint32_t length = big_endian(&b[at + 2], 2);
    if (length < 2) return std::nullopt;
    const bool frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (at + 9 > b.size() || length < 7) return std::nullopt;
      return ImageSize{big_endian(&b[at + 7], 2), big_endian(&b[at + 5], 2)};
    }
    if (marker == 0xDA || marker == 0xD9)
      return std::nullopt;  // scan data or the end before any frame
    at += 2 + length;
  }
  return std::nullopt;
}

/// TIFF: the first image file directory's ImageWidth (256) and ImageLength (257).
std::optional<ImageSize> tiff_size(std::span<const std::uint8_t> b) {
  const bool little = b[0] == 'I';
  auto u = [&](std::size_t at, int n) -> std::uint32_t {
    return little ? little_endian(&b[at], n) : big_endian(&b[at], n);
  };
  const std::uint32_t ifd = u(4, 4);
  if (static_cast<std::uint64_t>(ifd) + 2 > b.size()) return std::nullopt;
  const std::uint32_t entries = u(ifd, 2);
  ImageSize s;
  for (std::uint32_t i = 0; i < entries; ++i) {
    const std::size_t e = ifd + 2 + static_cast<std::size_t>(i) * 12;
    if (e + 12 > b.size()) return std::nullopt;
    const std::uint32_t tag = u(e, 2), type = u(e + 2, 2);
    const std::uint32_t value = type == 3 ? u(e + 8, 2) : type == 4 ? u(e + 8, 4) : 0;
    if (tag == 256) s.width = value;
    if (tag == 257) s.height = value;
  }
  if (s.width == 0 || s.height == 0) return std::nullopt;
  return s;
}

/// PPM/PGM (binary or text): "P6 width height maxval", with # comments between.
std::optional<ImageSize> netpbm_size(std::span<const std::uint8_t> b) {
  std::size_t at = 2;
  std::uint64_t v[2] = {0, 0};
  for (auto& x : v) {
    while (at < b.size() && (std::isspace(b[at]) || b[at] == '#')) {
      if (b[at] == '#')
        while (at < b.size() && b[at] != '\n') ++at;
      else
        ++at;
    }
    if (at >= b.size() || !std::isdigit(b[at])) return std::nullopt;
    for (; at < b.size() && std::isdigit(b[at]); ++at)
      x = std::min<std::uint64_t>(x * 10 + (b[at] - '0'), ~std::uint32_t{0});
  }
  return ImageSize{static_cast<std::uint32_t>(v[0]), static_cast<std::uint32_t>(v[1])};
}

}  // namespace

std::optional<ImageSize> declared_image_size(std::span<const std::uint8_t> b) {
  static constexpr std::uint8_t kPng[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() >= 24 && std::memcmp(b.data(), kPng, 8) == 0 && std::memcmp(&b[12], "IHDR", 4) == 0)
    return ImageSize{big_endian(&b[16], 4), big_endian(&b[20], 4)};
  if (b.size() >= 4 && b[0] == 0xFF && b[1] == 0xD8) return jpeg_size(b);
  if (b.size() >= 26 && b[0] == 'B' && b[1] == 'M') {
    const auto w = static_cast<std::int32_t>(little_endian(&b[18], 4)),
               h = static_cast<std::int32_t>(little_endian(&b[22], 4));
    if (w <= 0 || h == 0 || h == INT32_MIN) return std::nullopt;
    return ImageSize{static_cast<std::uint32_t>(w),
                     static_cast<std::uint32_t>(h < 0 ? -h : h)};  // negative: top-down rows
  }
  if (b.size() >= 8 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                        (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42)))
    return tiff_size(b);
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return netpbm_size(b);
  return std::nullopt;
}

std::string refuse_image_size(ImageSize s) {
  const std::string size = std::to_string(s.width) + "x" + std::to_string(s.height) + " px";
  if (s.width == 0 || s.height == 0) return "an image of " + size;
  if (s.width > kMaxImageSide || s.height > kMaxImageSide)
    return "an image of " + size + ", more than " + std::to_string(kMaxImageSide) + " px a side";
  if (static_cast<std::uint64_t>(s.width) * s.height > kMaxImagePixels)
    return "an image of " + size + ", more than " + std::to_string(kMaxImagePixels >> 20) + " Mpx";
  return {};
}

cv::Mat read_image_file(const std::string& path) {
  std::string bytes;
  try {
    bytes = files::read_text(path, 256u << 20);
  } catch (const std::runtime_error& e) {
    throw VisionError(e.what());
  }
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                        bytes.size());
  const auto size = declared_image_size(b);
  if (!size)
    throw VisionError(path +
                      ": not a PNG, JPEG, BMP, PPM or TIFF image whose header gives its size");
  if (const std::string why = refuse_image_size(*size); !why.empty())
    throw VisionError(path + ": " + why + ", not decoded");
  cv::Mat out;
  try {
    out = cv::imdecode(
        cv::Mat(1, static_cast<int>(b.size()), CV_8U, const_cast<std::uint8_t*>(b.data())),
        cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw VisionError(path + ": the image does not decode (" + e.msg + ")");
  }
  if (out.empty()) throw VisionError(path + ": the image does not decode");
  return out;
}

void encode_jpeg(const cv::Mat& bgr, int quality, std::vector<std::uint8_t>& out) {
  if (bgr.type() != CV_8UC3) throw VisionError("JPEG: the image is not 8-bit BGR");
  std::vector<int> params{cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)};
  if (!cv::imencode(".jpg", bgr, out, params))
    throw VisionError("JPEG: the image could not be encoded");
}

void decode_image(const std::string& encoding, std::uint32_t width, std::uint32_t height,
                  std::uint32_t step, std::span<const std::uint8_t> data, const std::string& what,
                  cv::Mat& out) {
  if (const std::string why = refuse_image_size({width, height}); !why.empty())
    throw VisionError(what + ": " + why);
  if (encoding == "bgr8") {
    const std::size_t row = static_cast<std::size_t>(width) * 3;
    if (step < row || data.size() < static_cast<std::size_t>(step) * (height - 1) + row)
      throw VisionError(what + ": bgr8 " + std::to_string(width) + "x" + std::to_string(height) +
                        " with step " + std::to_string(step) + " needs more than the " +
                        std::to_string(data.size()) + " bytes it holds");
    out.create(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
    for (std::uint32_t y = 0; y < height; ++y)
      std::copy_n(data.data() + static_cast<std::size_t>(step) * y, row,
                  out.ptr<std::uint8_t>(static_cast<int>(y)));
    return;
  }
  if (encoding == "jpeg") {
    // The JPEG's own header is read first: a few bytes may declare 20000x20000 px.
    const auto size = declared_image_size(data);
    if (!size || data.size() < 2 || data[0] != 0xFF || data[1] != 0xD8)
      throw VisionError(what + ": the JPEG data has no frame header");
    if (size->width != width || size->height != height)
      throw VisionError(what + ": the JPEG is " + std::to_string(size->width) + "x" +
                        std::to_string(size->height) + " px, the message says " +
                        std::to_string(width) + "x" + std::to_string(height));
    if (const std::string why = refuse_image_size(*size); !why.empty())
      throw VisionError(what + ": " + why);
    const cv::Mat buffer(1, static_cast<int>(data.size()), CV_8U,
                         const_cast<std::uint8_t*>(data.data()));
    try {
      cv::imdecode(buffer, cv::IMREAD_COLOR, &out);
    } catch (const cv::Exception& e) {
      throw VisionError(what + ": the JPEG data does not decode (" + e.msg + ")");
    }
    if (out.empty()) throw VisionError(what + ": the JPEG data does not decode");
    if (out.cols != static_cast<int>(width) || out.rows != static_cast<int>(height))
      throw VisionError(what + ": the JPEG is " + std::to_string(out.cols) + "x" +
                        std::to_string(out.rows) + " px, the message says " +
                        std::to_string(width) + "x" + std::to_string(height));
    return;
  }
  throw VisionError(what + ": encoding '" + encoding + "' (Hubot's images are bgr8 or jpeg)");
}

}  // namespace hubot::vision
