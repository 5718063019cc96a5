// Images as they travel: raw BGR ("bgr8": rows of `step` bytes) or JPEG ("jpeg": the file's
// bytes). The conversions to and from an image message are templates over the message class
// (anything with width(), height(), encoding(), step() and data() as fastddsgen makes them),
// so that this library stays free of the message types.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hubot::vision {

/// Whether a file's name says it is an image OpenCV reads (.png, .jpg, .jpeg, .bmp, .tif,
/// .tiff, .ppm): what a folder of camera images or chessboard views holds.
bool is_image_file(const std::string& path);

/// The largest image Hubot decodes: 16384 px a side and 32 Mpx in all (96 MB of BGR; a 4K
/// endoscope frame is 8.3 Mpx). A file or message declaring more is refused before decoding.
inline constexpr std::uint32_t kMaxImageSide = 16384;
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{32} << 20;

struct ImageSize {
  std::uint32_t width = 0, height = 0;
};

/// The size an encoded image's header declares (PNG, JPEG, BMP, PPM, TIFF), read from the
/// header alone, without decoding; none if the bytes are no such image or say no size.
std::optional<ImageSize> declared_image_size(std::span<const std::uint8_t> bytes);

/// Why an image of `size` is not decoded (empty if it may be): beyond kMaxImageSide or
/// kMaxImagePixels.
std::string refuse_image_size(ImageSize size);

/// Reads the image file at `path` as 8-bit BGR: a regular file of at most 256 MiB whose header
/// declares a size within the bounds above, checked before any pixel is decoded. Throws
/// VisionError naming the file and what is wrong.
cv::Mat read_image_file(const std::string& path);

/// The bytes an image of `width` × `height` takes on the wire: 3 per pixel raw (`jpeg_quality`
/// 0), else a JPEG's typical size at that quality, interpolated from the bits per pixel measured
/// on the simulated endoscope's frames (0.26 at 50, 0.53 at 80, 1.53 at 95; docs/deployment.md).
/// Real tissue is busier than the simulator's: an estimate for planning a link, not a bound.
double image_bytes(int width, int height, int jpeg_quality);

/// Encodes `bgr` (8-bit, 3 channels) as JPEG of `quality` (1–100) into `out`.
void encode_jpeg(const cv::Mat& bgr, int quality, std::vector<std::uint8_t>& out);

/// Decodes an image of `encoding` into `out` (8-bit BGR; its memory reused when it has the
/// size); throws VisionError naming `what` for an unknown encoding, a size that disagrees with
/// the bytes, or a JPEG that does not decode.
void decode_image(const std::string& encoding, std::uint32_t width, std::uint32_t height,
                  std::uint32_t step, std::span<const std::uint8_t> data, const std::string& what,
                  cv::Mat& out);

/// Fills an image message from `bgr`: raw when `jpeg_quality` is 0, else JPEG.
template <class ImageMsg>
void to_image_msg(const cv::Mat& bgr, int jpeg_quality, ImageMsg& m) {
  m.width(static_cast<std::uint32_t>(bgr.cols));
  m.height(static_cast<std::uint32_t>(bgr.rows));
  if (jpeg_quality > 0) {
    m.encoding("jpeg");
    m.step(0);
    encode_jpeg(bgr, jpeg_quality, m.data());
    return;
  }
  m.encoding("bgr8");
  const std::size_t row = static_cast<std::size_t>(bgr.cols) * 3;
  m.step(static_cast<std::uint32_t>(row));
  m.data().resize(row * static_cast<std::size_t>(bgr.rows));
  for (int y = 0; y < bgr.rows; ++y)
    std::copy_n(bgr.ptr<std::uint8_t>(y), row, m.data().data() + row * static_cast<std::size_t>(y));
}

template <class ImageMsg>
void from_image_msg(const ImageMsg& m, const std::string& what, cv::Mat& out) {
  decode_image(m.encoding(), m.width(), m.height(), m.step(), m.data(), what, out);
}

}  // namespace hubot::vision
