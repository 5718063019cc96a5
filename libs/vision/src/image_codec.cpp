#include "hubot/vision/image_codec.hpp"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

bool is_image_file(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return false;
  const std::string e = path.substr(dot);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" || e == ".ppm";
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

void encode_jpeg(const cv::Mat& bgr, int quality, std::vector<std::uint8_t>& out) {
  if (bgr.type() != CV_8UC3) throw VisionError("JPEG: the image is not 8-bit BGR");
  std::vector<int> params{cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)};
  if (!cv::imencode(".jpg", bgr, out, params)) throw VisionError("JPEG: the image could not be encoded");
}

void decode_image(const std::string& encoding, std::uint32_t width, std::uint32_t height, std::uint32_t step,
                  std::span<const std::uint8_t> data, const std::string& what, cv::Mat& out) {
  if (width == 0 || height == 0 || width > 16384 || height > 16384)
    throw VisionError(what + ": an image of " + std::to_string(width) + "x" + std::to_string(height) + " px");
  if (encoding == "bgr8") {
    const std::size_t row = static_cast<std::size_t>(width) * 3;
    if (step < row || data.size() < static_cast<std::size_t>(step) * (height - 1) + row)
      throw VisionError(what + ": bgr8 " + std::to_string(width) + "x" + std::to_string(height) + " with step " +
                        std::to_string(step) + " needs more than the " + std::to_string(data.size()) + " bytes it holds");
    out.create(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
    for (std::uint32_t y = 0; y < height; ++y)
      std::copy_n(data.data() + static_cast<std::size_t>(step) * y, row, out.ptr<std::uint8_t>(static_cast<int>(y)));
    return;
  }
  if (encoding == "jpeg") {
    const cv::Mat buffer(1, static_cast<int>(data.size()), CV_8U, const_cast<std::uint8_t*>(data.data()));
    cv::imdecode(buffer, cv::IMREAD_COLOR, &out);
    if (out.empty()) throw VisionError(what + ": the JPEG data does not decode");
    if (out.cols != static_cast<int>(width) || out.rows != static_cast<int>(height))
      throw VisionError(what + ": the JPEG is " + std::to_string(out.cols) + "x" + std::to_string(out.rows) +
                        " px, the message says " + std::to_string(width) + "x" + std::to_string(height));
    return;
  }
  throw VisionError(what + ": encoding '" + encoding + "' (Hubot's images are bgr8 or jpeg)");
}

}  // namespace hubot::vision
