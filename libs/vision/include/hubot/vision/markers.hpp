// Coloured markers in one image: each pixel classified by a colour model (HSV ranges, one
// look-up table over quantised BGR, built once), the pixels gathered into blobs on a coarse
// grid, and each blob's sub-pixel centre taken from its filled row spans — a specular highlight
// (white, so unclassified) inside a marker does not move the centre, and shading does not
// either as long as the dark side keeps its hue. Partly hidden markers are found too; their
// roundness (filled area over the disc their extent spans) says how much is missing, and their
// centre is that of a circle fitted to the part of their outline that meets the background.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace hubot::vision {

/// A range of colours in OpenCV's HSV (H 0–179, S and V 0–255), bounds included. A range with
/// h_min > h_max wraps through 0 (reds).
struct HsvRange {
  int h_min = 0, h_max = 179, s_min = 0, s_max = 255, v_min = 0, v_max = 255;
  bool contains(int h, int s, int v) const {
    const bool hue = h_min <= h_max ? (h >= h_min && h <= h_max) : (h >= h_min || h <= h_max);
    return hue && s >= s_min && s <= s_max && v >= v_min && v <= v_max;
  }
};

/// The colour model of one marker.
struct MarkerColour {
  int id = 0;
  std::string name;
  std::vector<HsvRange> ranges;  ///< a pixel in any range is the marker's
};

/// The defaults: id 0 green (left tool), 1 yellow (right tool), 2 red and 3 blue (the sites).
std::vector<MarkerColour> default_marker_colours();

/// Throws VisionError naming `what` for an id out of 0–3, an id twice, an empty or inverted
/// range, or values outside OpenCV's HSV.
void check_marker_colours(const std::vector<MarkerColour>& colours, const std::string& what);

struct DetectOptions {
  int cell = 8;            ///< grid cell [px]
  int cell_pixels = 6;     ///< a cell with fewer of a colour's pixels is not part of a blob
  double min_area = 20;    ///< smallest blob [px²]
  int max_candidates = 3;  ///< blobs kept per colour, largest first
};

/// One blob of a marker's colour.
struct Blob {
  Eigen::Vector2d centre;  ///< [px], pixel centres at integer coordinates (OpenCV's convention)
  double area = 0;         ///< filled area [px²]
  double radius = 0;       ///< half the larger extent [px]
  double roundness = 0;    ///< area over the disc of that radius: 1 whole, lower when partly hidden
  double visible_edge = 1;  ///< part of its outline that meets the background (not another marker,
                            ///< not the image's edge)
};

class MarkerDetector {
 public:
  explicit MarkerDetector(std::vector<MarkerColour> colours, DetectOptions options = {});

  const std::vector<MarkerColour>& colours() const { return colours_; }

  /// The blobs of each colour (in the order of colours()), largest first. `bgr` is 8-bit,
  /// 3 channels; the scratch buffers are reused (one detector per thread).
  const std::vector<std::vector<Blob>>& detect(const cv::Mat& bgr);

 private:
  void blobs_of(int colour, const cv::Mat& bgr);
  void refine(std::uint8_t label, const cv::Mat& bgr, int min_x, int max_x, int min_y, int max_y,
              Blob& b);
  void fit_visible_edge(std::uint8_t label, const cv::Rect& box, Blob& b);
  /// Row `y` of the colour labels (one per pixel).
  std::uint8_t* labels_row(int y) {
    return labels_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
  }

  std::vector<MarkerColour> colours_;
  DetectOptions o_;
  std::vector<std::uint8_t> lut_;  // 32768 entries over 5-bit B, G, R: colour index + 1, or 0
  std::vector<std::uint8_t> labels_;
  std::vector<std::vector<std::uint16_t>> counts_;  // per colour, per cell
  std::vector<std::int32_t> component_;             // per cell: component number, -1 none
  std::vector<int> stack_;
  int width_ = 0, height_ = 0, cells_x_ = 0, cells_y_ = 0;
  std::vector<std::vector<Blob>> blobs_;
  cv::Mat filled_, inner_, outer_, ring_;  // refine()'s scratch
};

}  // namespace hubot::vision
